// Pure derivations of linear spring-dashpot contact parameters (docs/screening-models.md §4.1).
//
//   zeta    = -ln e / sqrt(pi^2 + ln^2 e)              damping ratio, e in (0, 1]
//   gamma_n = 2 zeta sqrt(k_n m_eff)                  normal dashpot [N s/m]
//   t_c     = pi / sqrt(k_n/m_eff - (gamma_n/(2 m_eff))^2)   contact time [s] (force not clipped)
//   k_n     = m_eff (pi^2/t_c^2 + (ln e/t_c)^2)       stiffness giving contact time t_c
//   m_eff   = m_i m_j/(m_i + m_j) for two particles, m_i against a wall.
#pragma once

#include <vector>

#include "solver/scene.h"

namespace sievebench::solver {

// Mass of a solid sphere [kg]: rho pi d^3 / 6.
double sphere_mass(double diameter_m, double density_kg_m3);

// Reduced mass of two bodies [kg]; m_j = +infinity (a wall) gives m_i.
double effective_mass(double m_i, double m_j);

// Damping ratio zeta(e) (dimensionless, in [0, 1)); e = 1 gives 0.
double damping_ratio(double restitution);

// gamma_n = 2 zeta sqrt(k m_eff).
double normal_damping(double stiffness_n_per_m, double m_eff_kg, double restitution);

// Contact time of the undamped-clipping linear spring-dashpot; +infinity if overdamped.
double contact_time(double stiffness_n_per_m, double damping_n_s_per_m, double m_eff_kg);

// k_n for which a pair of reduced mass m_eff has contact time t_c at restitution e.
double stiffness_for_contact_time(double contact_time_s, double m_eff_kg, double restitution);

// Normal stiffness of one pair kind: the explicit value, or the one giving `collision_time_s` to the
// lightest pair of that kind (m_eff_lightest). Requires exactly one of the two to be set.
double derive_stiffness(const ContactParams& params, double m_eff_lightest_kg);

// Parameters of one concrete pair (class i with class j, or class i with a wall).
struct PairParams {
  double k_n = 0.0;       // normal stiffness [N/m]
  double gamma_n = 0.0;   // normal damping [N s/m]
  double k_t = 0.0;       // tangential stiffness [N/m]
  double mu = 0.0;        // Coulomb coefficient
  double mu_r = 0.0;      // rolling (CDT) coefficient
  double m_eff = 0.0;     // [kg]
  double contact_time = 0.0;  // [s]
};

// All pair parameters of a scene. Class masses from shape, diameter and density. Contact damping
// gamma_n uses m_eff of the particle masses — for clumps the whole body, as a clump's contact
// decelerates the whole body (LIGGGHTS multisphere does the same); only the time step is judged on
// the member spheres.
struct MaterialTable {
  int n_classes = 0;
  // mass of one particle (clump: the whole body); polydisperse classes: at the reference diameter_m,
  // whose pair parameters (k_n, gamma_n) every particle of the class uses
  std::vector<double> class_mass_kg;
  // clumps: mass of the smallest member sphere alone; spheres: = class mass; polydisperse classes:
  // of the smallest particle (min_m), so that min_contact_time_s covers it
  std::vector<double> member_mass_kg;
  std::vector<PairParams> particle_particle;  // [ci * n_classes + cj], symmetric
  std::vector<PairParams> particle_wall;      // [ci]
  // Over every pair kind the scene can form and, for clumps, over pairs of their smallest member
  // spheres taken as free spheres (m_eff from member masses; conservative, docs/screening-models.md §4.4).
  double min_contact_time_s = 0.0;

  const PairParams& pp(int ci, int cj) const { return particle_particle[ci * n_classes + cj]; }
  const PairParams& pw(int ci) const { return particle_wall[ci]; }
};

// Requires a scene whose particle classes and contact parameters passed validate()'s checks
// (positive diameters and density, e in (0, 1], exactly one of stiffness / collision time).
MaterialTable derive_material(const Scene& scene);

}  // namespace sievebench::solver
