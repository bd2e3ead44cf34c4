// Normal contact laws: the registry of every law (one alternative of NormalLawParams, solver/scene.h,
// and one header each) and the variants the engine dispatches on.
//
// A law header defines, for its parameter struct P (docs/hertz-mindlin.md §1):
//   LawOf<P>::Coefficients                       per-pair coefficients (coeffs_to_local)
//   Coefficients derive_coefficients(const P&, const ContactParams&, const PairScale& lightest, const PairScale& pair)
//   double contact_time(const Coefficients&, const PairScale&)   time the step must resolve [s]
//   LawOf<P>::Normal normal_law(const Coefficients&, bool clip_attractive)
//   LawOf<P>::Tangential tangential_law(const Coefficients&, double mu)
//   NormalForce normal_force(const Normal&, const ContactGeometry&)
//   Vec3 tangential_force(const Tangential&, const ContactGeometry&, double dt, double fn_abs, Vec3& xi)
#pragma once

#include <type_traits>
#include <variant>

#include "solver/contact/hertz_law.h"
#include "solver/contact/linear_law.h"
#include "solver/scene.h"

namespace sievebench::solver {

struct NoFriction;

template <class V>
struct LawsOf;
template <class... P>
struct LawsOf<std::variant<P...>> {
  using Coefficients = std::variant<typename LawOf<P>::Coefficients...>;
  using Normal = std::variant<typename LawOf<P>::Normal...>;
  using Tangential = std::variant<typename LawOf<P>::Tangential..., NoFriction>;
  // True when normal law N and tangential law T belong to one law (or T is frictionless).
  template <class N, class T>
  static constexpr bool same_law = ((std::is_same_v<N, typename LawOf<P>::Normal> &&
                                     std::is_same_v<T, typename LawOf<P>::Tangential>) || ...);
};

using PairCoefficients = LawsOf<NormalLawParams>::Coefficients;
using NormalLaw = LawsOf<NormalLawParams>::Normal;

// Run-time dispatch: pair kinds of a scene that use different laws (engine law tables, contact_law.h).
inline NormalForce normal_force(const NormalLaw& law, const ContactGeometry& g) {
  return std::visit([&](const auto& l) { return normal_force(l, g); }, law);
}

}  // namespace sievebench::solver
