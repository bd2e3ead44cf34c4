// Normal contact laws: pure functions of (parameters, overlap, normal speed) -> force along n.
#pragma once

#include <variant>

namespace sievebench::solver {

// Scalar normal force on particle i along the contact normal n (> 0 repulsive).
struct NormalForce {
  double total = 0.0;    // includes damping [N]
  double elastic = 0.0;  // spring part only (used by rolling resistance) [N]
};

// Linear spring-dashpot (Cundall & Strack 1979; docs/screening-models.md §4.1):
//   F_n = k_n delta - gamma_n v_n,  v_n = v_rel . n (< 0 while approaching).
// With e = exp(-pi zeta/sqrt(1 - zeta^2)) for a contact that ends at delta = 0. Unclipped (default,
// as the G1 reference) a small attractive force appears at the end of a contact; with
// `clip_attractive` F_n = max(0, F_n), the contact then ends early and the realised restitution
// exceeds e at low e (Schwager & Poeschel, Granular Matter 9 (2007) 465).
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

using NormalLaw = std::variant<LinearSpringDashpot>;

}  // namespace sievebench::solver
