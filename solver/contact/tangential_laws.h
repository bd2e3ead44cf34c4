// Tangential contact laws: pure functions of (parameters, geometry, history) -> tangential force.
// The spring laws live with their normal law (linear_law.h: CoulombSpring; hertz_law.h: MindlinSpring).
#pragma once

#include <variant>

#include "solver/contact/normal_laws.h"
#include "solver/types.h"

namespace sievebench::solver {

// Frictionless contact: no tangential force, history unused.
struct NoFriction {};

inline Vec3 tangential_force(const NoFriction&, const Vec3&, const Vec3&, double, double, Vec3&) {
  return Vec3::Zero();
}
inline Vec3 tangential_force(const NoFriction&, const ContactGeometry&, double, double, Vec3&) { return Vec3::Zero(); }

using TangentialLaw = LawsOf<NormalLawParams>::Tangential;

// Normal law N and tangential law T can act together in one contact loop.
template <class N, class T>
inline constexpr bool laws_compatible =
    std::is_same_v<T, NoFriction> || LawsOf<NormalLawParams>::same_law<N, T> ||
    (std::is_same_v<N, NormalLaw> && std::is_same_v<T, TangentialLaw>);

inline Vec3 tangential_force(const TangentialLaw& law, const ContactGeometry& g, double dt, double fn_abs, Vec3& xi) {
  return std::visit([&](const auto& l) { return tangential_force(l, g, dt, fn_abs, xi); }, law);
}

}  // namespace sievebench::solver
