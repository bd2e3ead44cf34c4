// Single-contact experiment: one binary collision of two spheres (or a sphere against a flat wall)
// with a scene's own material, contact law, integrator and time step, as DEM users calibrate a
// material before a study (`sievebench contact`).
//
// Set-up: gravity off, a blank deck (flat top face z = 0) for the wall case, the pair far above it
// otherwise; no initial spin. The relative velocity of i against j (or the wall) has normal component
// -V (approach) and tangential component V tan(A), A the impact angle from the normal in [0, 90) deg.
// Pair: centre-of-mass frame (v_i = V m_j/(m_i + m_j) along the approach, v_j opposite).
// Results, from the moment the surfaces touch to the moment they separate:
//   restitution              e_n = -v_n,after / v_n,before (relative normal velocity of the centres)
//   contact_time_s           from the interpolated onset to the interpolated end of the overlap
//   max_overlap_m            largest overlap at a step
//   tangential_restitution   e_t = -u_t,after / u_t,before of the contact-point tangential velocity
//                            (centres plus spin; Foerster et al., Phys. Fluids 6 (1994) 1108);
//                            absent at A = 0 (no tangential motion)
#pragma once

#include <optional>
#include <string>

#include "solver/scene.h"

namespace sievebench::solver {

// One partner of the experiment: class i with class j, or class i with a wall (j empty).
struct ImpactPair {
  int class_i = 0;
  std::optional<int> class_j;
  bool operator==(const ImpactPair&) const = default;
};

// "CLASS:CLASS" or "CLASS:wall" with the scene's class names; std::invalid_argument naming the
// unknown class (or the malformed text) otherwise. Only sphere classes.
ImpactPair parse_impact_pair(const Scene& scene, const std::string& text);

struct ImpactOutcome {
  double restitution = 0.0;
  double contact_time_s = 0.0;
  double max_overlap_m = 0.0;
  std::optional<double> tangential_restitution;
  double dt_s = 0.0;  // the scene's time step used
};

// Requires a valid scene (validate()); speed_m_s > 0, 0 <= angle_rad < pi/2. Throws
// std::invalid_argument for bad arguments, std::runtime_error when the contact does not end within
// 10^6 steps or the engine flags an instability.
ImpactOutcome simulate_impact(const Scene& scene, const ImpactPair& pair, double speed_m_s, double angle_rad = 0.0);

}  // namespace sievebench::solver
