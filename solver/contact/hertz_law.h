// Hertz-Mindlin law (normal_law "hertz"): Hertz normal spring, no-slip Mindlin tangential spring,
// damping after Tsuji, Tanaka & Ishida, Powder Technol. 71 (1992) 239 in the form of LIGGGHTS-PUBLIC
// 3.8 `model hertz tangential history` (normal_model_hertz.h); Coulomb limit. docs/hertz-mindlin.md.
//
// With delta the overlap, R* and m* the reduced radius and mass of the pair (a wall: r_i, m_i):
//   E* = E / (2 (1 - nu^2)),  G* = E / (4 (2 - nu)(1 + nu))      (both bodies of the kind alike)
//   S_n = 2 E* sqrt(R* delta),  S_t = 8 G* sqrt(R* delta)           [N/m]
//   beta = -ln e / sqrt(ln^2 e + pi^2)  (= damping_ratio(e))
//   F_n = 4/3 E* sqrt(R*) delta^(3/2) - 2 sqrt(5/6) beta sqrt(S_n m*) v_n       (v_n < 0 approaching)
//   F_t = -S_t xi - 2 sqrt(5/6) beta sqrt(S_t m*) v_t  while |S_t xi| <= mu |F_n|;
//         else F_t = -mu |F_n| xi/|xi| and xi truncated to |S_t xi| = mu |F_n| (no dashpot while sliding)
// The dashpot grows like delta^(1/4), so the restitution is the same at every impact speed but is a
// function of beta that differs from e (docs/hertz-mindlin.md §3 gives the curve).
// Time step: the law's characteristic time is the smaller of the undamped Hertz contact time at the
// reference impact speed v_ref = 1 m/s,
//   t_c = 2.8683 (m*^2 / (R* E*^2 v))^(1/5)
// and the Rayleigh time of the smaller sphere, T_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766),
// G = E / (2 (1 + nu)) (Johnson, Contact Mechanics (1985) §11; Li, Xu & Thornton, Powder Technol. 160
// (2005) 219).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "solver/contact/contact_geometry.h"
#include "solver/contact/linear_law.h"
#include "solver/scene.h"

namespace sievebench::solver {

// Impact speed at which the Hertz contact time enters the time step [m/s].
inline constexpr double kHertzReferenceSpeed_m_s = 1.0;
// 2 sqrt(pi) Gamma(7/5) / Gamma(9/10): t_c = kHertzContactTimeFactor delta_max / v (undamped).
inline constexpr double kHertzContactTimeFactor = 2.943275184324706;

inline double hertz_effective_modulus(double youngs_pa, double poisson) { return youngs_pa / (2.0 * (1.0 - poisson * poisson)); }
inline double hertz_effective_shear_modulus(double youngs_pa, double poisson) {
  return youngs_pa / (4.0 * (2.0 - poisson) * (1.0 + poisson));
}

// Maximum overlap of an undamped Hertz impact at normal speed v [m]:
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
inline double hertz_max_overlap(double m_eff_kg, double r_eff_m, double e_star_pa, double v_m_s) {
  return std::pow(15.0 * m_eff_kg * v_m_s * v_m_s / (16.0 * e_star_pa * std::sqrt(r_eff_m)), 0.4);
}

// Undamped Hertz contact time at normal speed v [s]: kHertzContactTimeFactor delta_max / v
// (= 2.8683 (m*^2/(R* E*^2 v))^(1/5)).
inline double hertz_contact_time(double m_eff_kg, double r_eff_m, double e_star_pa, double v_m_s) {
  return kHertzContactTimeFactor * hertz_max_overlap(m_eff_kg, r_eff_m, e_star_pa, v_m_s) / v_m_s;
}

// Rayleigh time of a sphere of radius r [s].
inline double rayleigh_time(double radius_m, double density_kg_m3, double youngs_pa, double poisson) {
  const double g = youngs_pa / (2.0 * (1.0 + poisson));
  return std::numbers::pi * radius_m * std::sqrt(density_kg_m3 / g) / (0.1631 * poisson + 0.8766);
}

// ---- forces ----------------------------------------------------------------------------------

struct HertzDashpot {
  double e_star_pa = 0.0;        // E* [Pa]
  double damping_factor = 0.0;   // 2 sqrt(5/6) beta [-]
  bool clip_attractive = false;
};

[[gnu::always_inline]] inline NormalForce normal_force(const HertzDashpot& law, const ContactGeometry& g) {
  const double s_n = 2.0 * law.e_star_pa * std::sqrt(g.r_eff * g.overlap);
  const double elastic = (2.0 / 3.0) * s_n * g.overlap;
  double total = elastic - law.damping_factor * std::sqrt(s_n * g.m_eff) * g.normal_speed();
  if (law.clip_attractive && total < 0.0) total = 0.0;
  return {total, elastic};
}

struct MindlinSpring {
  double g_star_pa = 0.0;        // G* [Pa]
  double damping_factor = 0.0;   // 2 sqrt(5/6) beta [-]
  double mu = 0.0;               // Coulomb coefficient, >= 0
};

[[gnu::always_inline]] inline Vec3 tangential_force(const MindlinSpring& law, const ContactGeometry& g, double dt,
                                                    double fn_abs, Vec3& xi) {
  const Vec3 v_t = g.tangential_velocity();
  xi += dt * v_t;
  xi -= xi.dot(g.normal) * g.normal;
  const double k_t = 8.0 * law.g_star_pa * std::sqrt(g.r_eff * g.overlap);
  Vec3 ft = -k_t * xi;
  const double limit = law.mu * fn_abs;
  const double f2 = ft.squaredNorm();
  if (f2 > limit * limit) {
    ft *= limit / std::sqrt(f2);
    xi = ft * (-1.0 / k_t);
  } else {
    ft -= law.damping_factor * std::sqrt(k_t * g.m_eff) * v_t;
  }
  return ft;
}

// ---- the law's parameter derivation (coeffs_to_local) and contact time ----------------------

struct HertzCoefficients {
  double e_star_pa = 0.0;
  double g_star_pa = 0.0;
  double damping_factor = 0.0;  // 2 sqrt(5/6) beta
  double youngs_pa = 0.0;       // E, nu of the bodies (Rayleigh time)
  double poisson = 0.0;
  bool operator==(const HertzCoefficients&) const = default;
};

inline HertzCoefficients derive_coefficients(const HertzMindlinParams& law, const ContactParams& c, const PairScale&,
                                             const PairScale&) {
  HertzCoefficients k;
  k.e_star_pa = hertz_effective_modulus(law.youngs_modulus_pa, law.poisson_ratio);
  k.g_star_pa = hertz_effective_shear_modulus(law.youngs_modulus_pa, law.poisson_ratio);
  k.damping_factor = 2.0 * std::sqrt(5.0 / 6.0) * damping_ratio(c.restitution);
  k.youngs_pa = law.youngs_modulus_pa;
  k.poisson = law.poisson_ratio;
  return k;
}

// The time the step must resolve: min(undamped t_c at v_ref, Rayleigh time of the smaller sphere).
inline double contact_time(const HertzCoefficients& k, const PairScale& pair) {
  return std::min(hertz_contact_time(pair.m_eff_kg, pair.r_eff_m, k.e_star_pa, kHertzReferenceSpeed_m_s),
                  rayleigh_time(pair.r_min_m, pair.density_kg_m3, k.youngs_pa, k.poisson));
}

inline HertzDashpot normal_law(const HertzCoefficients& k, bool clip_attractive) {
  return {k.e_star_pa, k.damping_factor, clip_attractive};
}
inline MindlinSpring tangential_law(const HertzCoefficients& k, double mu) { return {k.g_star_pa, k.damping_factor, mu}; }

template <>
struct LawOf<HertzMindlinParams> {
  using Coefficients = HertzCoefficients;
  using Normal = HertzDashpot;
  using Tangential = MindlinSpring;
};

}  // namespace sievebench::solver
