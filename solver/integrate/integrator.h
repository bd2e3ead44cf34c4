// Integrator: the closed set of time-integration schemes. Each alternative provides the kernels the
// engine calls around the force evaluation (engine.cpp, through std::visit):
//   double first_half(S&, ParticleState&, int n_free, double dt)        -> max squared displacement
//   double first_half(S&, BodyState&, ParticleState&, double dt)
//   int second_half(S&, ParticleState&, int n_free, double dt, double speed2_limit) -> bad index or -1
//   int second_half(S&, BodyState&, ParticleState&, double dt, double speed2_limit)
// Contract of the kernels: after first_half the state shows the positions AND velocities the force
// evaluation must see (velocity Verlet: half-step velocity; verlet_corrected: corrected estimate;
// gear5: predicted values; the Euler schemes: the new state); after second_half it holds the state
// at t + dt. Schemes with memory (higher derivatives, saved half-step velocities) keep it in the
// alternative and provide
//   void start(S&, const ParticleState&, int n_free, const BodyState&, double dt)  (Engine::prepare)
//   void compact(S&, const Removal&)                       (Engine::remove_passed)
// stateless schemes use the no-op templates below.
// Adding a scheme: a header with the struct and its kernels, a value in IntegratorKind (scene.h) and
// an IntegratorTraits row; the variant order equals the enum order (static_assert below) and the
// typed tests take their list from the variant.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "solver/integrate/forward_euler.h"
#include "solver/integrate/gear5.h"
#include "solver/integrate/scheme_support.h"
#include "solver/integrate/symplectic_euler.h"
#include "solver/integrate/velocity_verlet.h"
#include "solver/integrate/verlet_corrected.h"
#include "solver/integrate/verlet_extrapolated.h"
#include "solver/scene.h"

namespace sievebench::solver {

using Integrator =
    std::variant<VelocityVerlet, ForwardEuler, SymplecticEuler, VerletCorrected, VerletExtrapolated, Gear5>;

// Name (JSON `/run/integrator`), kind and accuracy order of each scheme. Orders are global orders
// of the velocity error: contact_order with a damped (velocity-dependent) linear contact, as DEM
// contacts are, smooth_order for smooth position-only forces (each scheme's header derives both;
// BENCHMARKS.md "integrators" measures the pair restitution at dt = t_c/20). A study's default
// reference is the scheme with the highest (contact_order, smooth_order), compared in that order.
template <class S>
struct IntegratorTraits;
template <>
struct IntegratorTraits<VelocityVerlet> {
  static constexpr IntegratorKind kind = IntegratorKind::velocity_verlet;
  static constexpr std::string_view name = "velocity_verlet";
  static constexpr int contact_order = 1, smooth_order = 2;
};
template <>
struct IntegratorTraits<ForwardEuler> {
  static constexpr IntegratorKind kind = IntegratorKind::forward_euler;
  static constexpr std::string_view name = "forward_euler";
  static constexpr int contact_order = 1, smooth_order = 1;
};
template <>
struct IntegratorTraits<SymplecticEuler> {
  static constexpr IntegratorKind kind = IntegratorKind::symplectic_euler;
  static constexpr std::string_view name = "symplectic_euler";
  static constexpr int contact_order = 1, smooth_order = 1;
};
template <>
struct IntegratorTraits<VerletCorrected> {
  static constexpr IntegratorKind kind = IntegratorKind::verlet_corrected;
  static constexpr std::string_view name = "verlet_corrected";
  static constexpr int contact_order = 2, smooth_order = 2;
};
template <>
struct IntegratorTraits<VerletExtrapolated> {
  static constexpr IntegratorKind kind = IntegratorKind::verlet_extrapolated;
  static constexpr std::string_view name = "verlet_extrapolated";
  static constexpr int contact_order = 2, smooth_order = 2;
};
template <>
struct IntegratorTraits<Gear5> {
  static constexpr IntegratorKind kind = IntegratorKind::gear5;
  static constexpr std::string_view name = "gear5";
  static constexpr int contact_order = 1, smooth_order = 5;
};

inline constexpr std::size_t kIntegratorCount = std::variant_size_v<Integrator>;

namespace integrator_detail {
template <std::size_t... I>
constexpr bool kinds_in_order(std::index_sequence<I...>) {
  return ((static_cast<std::size_t>(IntegratorTraits<std::variant_alternative_t<I, Integrator>>::kind) == I) && ...);
}
template <std::size_t... I>
constexpr std::array<std::string_view, kIntegratorCount> names(std::index_sequence<I...>) {
  return {IntegratorTraits<std::variant_alternative_t<I, Integrator>>::name...};
}
template <std::size_t... I>
Integrator make(std::size_t index, std::index_sequence<I...>) {
  Integrator out;
  ((index == I ? (out.template emplace<I>(), true) : false) || ...);
  return out;
}
}  // namespace integrator_detail

static_assert(integrator_detail::kinds_in_order(std::make_index_sequence<kIntegratorCount>{}),
              "Integrator alternatives must follow the IntegratorKind order");

// Names in IntegratorKind order.
inline constexpr std::array<std::string_view, kIntegratorCount> kIntegratorNames =
    integrator_detail::names(std::make_index_sequence<kIntegratorCount>{});

namespace integrator_detail {
template <std::size_t... I>
constexpr std::array<std::pair<int, int>, kIntegratorCount> orders(std::index_sequence<I...>) {
  return {std::pair<int, int>{IntegratorTraits<std::variant_alternative_t<I, Integrator>>::contact_order,
                              IntegratorTraits<std::variant_alternative_t<I, Integrator>>::smooth_order}...};
}
}  // namespace integrator_detail

// (contact_order, smooth_order) in IntegratorKind order (see IntegratorTraits).
inline constexpr std::array<std::pair<int, int>, kIntegratorCount> kIntegratorOrders =
    integrator_detail::orders(std::make_index_sequence<kIntegratorCount>{});

inline bool is_valid(IntegratorKind kind) { return static_cast<std::size_t>(kind) < kIntegratorCount; }

// `kind` must be valid.
inline std::string_view integrator_name(IntegratorKind kind) { return kIntegratorNames[static_cast<std::size_t>(kind)]; }

inline std::optional<IntegratorKind> integrator_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kIntegratorCount; ++i)
    if (kIntegratorNames[i] == name) return static_cast<IntegratorKind>(i);
  return std::nullopt;
}

// "velocity_verlet, forward_euler, ..." for error messages.
inline std::string integrator_name_list() {
  std::string out;
  for (const auto n : kIntegratorNames) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// A fresh scheme of `kind` (must be valid).
inline Integrator make_integrator(IntegratorKind kind) {
  return integrator_detail::make(static_cast<std::size_t>(kind), std::make_index_sequence<kIntegratorCount>{});
}

template <class S>
void start(S&, const ParticleState&, int, const BodyState&, double) {}
template <class S>
void compact(S&, const Removal&) {}

}  // namespace sievebench::solver
