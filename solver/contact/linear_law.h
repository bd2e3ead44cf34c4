// Linear spring-dashpot law (normal_law "linear"): normal and tangential forces, and the law's own
// parameter derivation and contact time (docs/hertz-mindlin.md §1 for the law interface).
//
//   zeta    = -ln e / sqrt(pi^2 + ln^2 e)              damping ratio, e in (0, 1]
//   gamma_n = 2 zeta sqrt(k_n m_eff)                  normal dashpot [N s/m]
//   t_c     = pi / sqrt(k_n/m_eff - (gamma_n/(2 m_eff))^2)   contact time [s] (force not clipped)
//   k_n     = m_eff (pi^2/t_c^2 + (ln e/t_c)^2)       stiffness giving contact time t_c
//   k_t     = (k_t/k_n) k_n                           tangential spring [N/m]
//   m_eff   = m_i m_j/(m_i + m_j) for two particles, m_i against a wall.
// References: Cundall & Strack, Geotechnique 29 (1979) 47; Schwager & Poeschel, Granular Matter 9
// (2007) 465 (clipping).
#pragma once

#include <cmath>
#include <limits>
#include <numbers>

#include "solver/contact/contact_geometry.h"
#include "solver/scene.h"

namespace sievebench::solver {

// ---- closed forms ----------------------------------------------------------------------------

// Damping ratio zeta(e) (dimensionless, in [0, 1)); e = 1 gives 0.
inline double damping_ratio(double restitution) {
  const double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

// gamma_n = 2 zeta sqrt(k m_eff).
inline double normal_damping(double stiffness_n_per_m, double m_eff_kg, double restitution) {
  return 2.0 * damping_ratio(restitution) * std::sqrt(stiffness_n_per_m * m_eff_kg);
}

// Contact time of the unclipped linear spring-dashpot; +infinity if overdamped.
inline double contact_time(double stiffness_n_per_m, double damping_n_s_per_m, double m_eff_kg) {
  const double beta = damping_n_s_per_m / (2.0 * m_eff_kg);
  const double w2 = stiffness_n_per_m / m_eff_kg - beta * beta;
  if (!(w2 > 0.0)) return std::numeric_limits<double>::infinity();
  return std::numbers::pi / std::sqrt(w2);
}

// k_n for which a pair of reduced mass m_eff has contact time t_c at restitution e.
inline double stiffness_for_contact_time(double contact_time_s, double m_eff_kg, double restitution) {
  const double l = std::log(restitution) / contact_time_s;
  const double w = std::numbers::pi / contact_time_s;
  return m_eff_kg * (w * w + l * l);
}

// ---- forces ----------------------------------------------------------------------------------

// Linear spring-dashpot (Cundall & Strack 1979):
//   F_n = k_n delta - gamma_n v_n,  v_n = v_rel . n (< 0 while approaching).
// With e = exp(-pi zeta/sqrt(1 - zeta^2)) for a contact that ends at delta = 0. Unclipped (default,
// as the G1 reference) a small attractive force appears at the end of a contact; with
// `clip_attractive` F_n = max(0, F_n), the contact then ends early and the realised restitution
// exceeds e at low e (Schwager & Poeschel 2007).
// Valid for delta small against the radii (the solver flags delta > 0.25 r as unstable).
struct LinearSpringDashpot {
  double k_n = 0.0;       // [N/m]
  double gamma_n = 0.0;   // [N s/m]
  bool clip_attractive = false;
};

inline NormalForce normal_force(const LinearSpringDashpot& law, double overlap, double v_n) {
  const double elastic = law.k_n * overlap;
  double total = elastic - law.gamma_n * v_n;
  if (law.clip_attractive && total < 0.0) total = 0.0;
  return {total, elastic};
}

inline NormalForce normal_force(const LinearSpringDashpot& law, const ContactGeometry& g) {
  return normal_force(law, g.overlap, g.normal_speed());
}

// Linear spring with Coulomb limit (LSCL, Cundall & Strack 1979), as LIGGGHTS `tangential history`
// without tangential damping. Per step, with v_t the tangential relative velocity of the contact
// points (rotation included) and history xi [m]:
//   xi += v_t dt;  xi -= (xi . n) n            (projected into the current tangent plane)
//   F_t = -k_t xi;  if |F_t| > mu |F_n|: F_t *= mu |F_n| / |F_t|, xi = -F_t / k_t  (truncated)
// |F_n| is the full normal force (damping included). Units: k_t [N/m], F [N].
struct CoulombSpring {
  double k_t = 0.0;  // [N/m]
  double mu = 0.0;   // Coulomb coefficient, >= 0
};

// Always inlined into contact_force (contact_law.h): GCC's unit-growth limit otherwise leaves it a
// call per touching contact in the engine's contact loops.
[[gnu::always_inline]] inline Vec3 tangential_force(const CoulombSpring& law, const Vec3& n, const Vec3& v_t, double dt,
                                                    double fn_abs, Vec3& xi) {
  xi += dt * v_t;
  xi -= xi.dot(n) * n;
  Vec3 ft = -law.k_t * xi;
  const double limit = law.mu * fn_abs;
  const double f2 = ft.squaredNorm();
  if (f2 > limit * limit) {
    ft *= limit / std::sqrt(f2);
    xi = ft * (-1.0 / law.k_t);
  }
  return ft;
}

[[gnu::always_inline]] inline Vec3 tangential_force(const CoulombSpring& law, const ContactGeometry& g, double dt,
                                                    double fn_abs, Vec3& xi) {
  return tangential_force(law, g.normal, g.tangential_velocity(), dt, fn_abs, xi);
}

// ---- the law's parameter derivation (coeffs_to_local) and contact time ----------------------

// Per-pair coefficients of the linear law.
struct LinearCoefficients {
  double k_n = 0.0;       // [N/m]
  double gamma_n = 0.0;   // [N s/m]
  double k_t = 0.0;       // [N/m]
  bool operator==(const LinearCoefficients&) const = default;
};

// k_n of the pair kind is one value: the explicit stiffness, or the one giving `collision_time_s` to
// the lightest pair of the kind. gamma_n and k_t then follow per pair.
inline LinearCoefficients derive_coefficients(const LinearSpringParams& law, const ContactParams& c,
                                              const PairScale& lightest, const PairScale& pair) {
  LinearCoefficients k;
  k.k_n = law.normal_stiffness_n_per_m
              ? *law.normal_stiffness_n_per_m
              : stiffness_for_contact_time(*law.collision_time_s, lightest.m_eff_kg, c.restitution);
  k.gamma_n = normal_damping(k.k_n, pair.m_eff_kg, c.restitution);
  k.k_t = law.tangential_stiffness_ratio * k.k_n;
  return k;
}

// Exact contact time of the pair (independent of the impact speed).
inline double contact_time(const LinearCoefficients& k, const PairScale& pair) {
  return contact_time(k.k_n, k.gamma_n, pair.m_eff_kg);
}

inline LinearSpringDashpot normal_law(const LinearCoefficients& k, bool clip_attractive) {
  return {k.k_n, k.gamma_n, clip_attractive};
}
inline CoulombSpring tangential_law(const LinearCoefficients& k, double mu) { return {k.k_t, mu}; }

template <>
struct LawOf<LinearSpringParams> {
  using Coefficients = LinearCoefficients;
  using Normal = LinearSpringDashpot;
  using Tangential = CoulombSpring;
};

}  // namespace sievebench::solver
