// Material table of a scene: class masses and, per pair kind, the coefficients each pair's contact
// law derives itself (solver/contact/*_law.h: derive_coefficients, contact_time; chosen by the
// normal-law alternative of ContactParams). The linear law's closed forms (damping_ratio,
// normal_damping, contact_time, stiffness_for_contact_time) are in solver/contact/linear_law.h.
#pragma once

#include <vector>

#include "solver/contact/normal_laws.h"
#include "solver/scene.h"

namespace sievebench::solver {

// Mass of a solid sphere [kg]: rho pi d^3 / 6.
double sphere_mass(double diameter_m, double density_kg_m3);

// Reduced mass of two bodies [kg]; m_j = +infinity (a wall) gives m_i.
double effective_mass(double m_i, double m_j);

// Parameters of one concrete pair (class i with class j, or class i with a wall).
struct PairParams {
  PairCoefficients law;   // the pair kind's law and its per-pair coefficients
  double mu = 0.0;        // Coulomb coefficient
  double mu_r = 0.0;      // rolling (CDT) coefficient
  double m_eff = 0.0;     // [kg]
  double contact_time = 0.0;  // time the step must resolve (the law's contact_time) [s]
};

// All pair parameters of a scene. Class masses from shape, diameter and density. Contact damping
// gamma_n uses m_eff of the particle masses — for clumps the whole body, as a clump's contact
// decelerates the whole body (LIGGGHTS multisphere does the same); only the time step is judged on
// the member spheres.
struct MaterialTable {
  int n_classes = 0;
  // mass of one particle (clump: the whole body); polydisperse classes: at the reference diameter_m,
  // whose pair coefficients every particle of the class uses
  std::vector<double> class_mass_kg;
  // clumps: mass of the smallest member sphere alone; spheres: = class mass; polydisperse classes:
  // of the smallest particle (min_m), so that min_contact_time_s covers it
  std::vector<double> member_mass_kg;
  std::vector<double> contact_radius_m;  // radius of the spheres that touch: d/2, clumps: smallest member
  std::vector<PairParams> particle_particle;  // [ci * n_classes + cj], symmetric
  std::vector<PairParams> particle_wall;      // [ci]
  // Over every pair kind the scene can form and, for clumps, over pairs of their smallest member
  // spheres taken as free spheres (m_eff from member masses; conservative, docs/screening-models.md §4.4).
  double min_contact_time_s = 0.0;
  double min_contact_time_pp_s = 0.0;  // the same over particle-particle pairs only
  double min_contact_time_pw_s = 0.0;  // over particle-wall pairs only

  const PairParams& pp(int ci, int cj) const { return particle_particle[ci * n_classes + cj]; }
  const PairParams& pw(int ci) const { return particle_wall[ci]; }
};

// Requires a scene whose particle classes and contact parameters passed validate()'s checks
// (positive diameters and density, e in (0, 1], the law's own parameter checks).
MaterialTable derive_material(const Scene& scene);

}  // namespace sievebench::solver
