// Rolling-resistance laws: pure functions -> torque on particle i (the partner gets the opposite).
#pragma once

#include <variant>

#include "solver/types.h"

namespace sievebench::solver {

struct NoRolling {};

inline Vec3 rolling_torque(const NoRolling&, const Vec3&, const Vec3&, double, double) { return Vec3::Zero(); }

// Constant directional torque (CDT; Ai, Chen, Rotter & Ooi, Powder Technol. 206 (2011) 269; LIGGGHTS
// `rolling_friction cdt`): M_r = -mu_r R* |F_n,elastic| w_hat, w = omega_i - omega_j with its
// component along n removed (torsion excluded). Only the spring part k_n delta enters, as in LIGGGHTS.
// Known to chatter as |w| -> 0 (constant magnitude); zero torque when w vanishes exactly.
struct ConstantTorque {
  double mu_r = 0.0;  // dimensionless
};

inline Vec3 rolling_torque(const ConstantTorque& law, const Vec3& n, const Vec3& omega_rel, double r_eff,
                           double fn_elastic) {
  const Vec3 w = omega_rel - omega_rel.dot(n) * n;
  const double wn = w.norm();
  if (!(wn > 0.0)) return Vec3::Zero();
  return (-law.mu_r * r_eff * std::abs(fn_elastic) / wn) * w;
}

using RollingLaw = std::variant<NoRolling, ConstantTorque>;

}  // namespace sievebench::solver
