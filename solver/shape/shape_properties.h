// ShapeProperties: one particle of a size class in SI units — member spheres in the principal
// (body) frame, mass, principal inertia and the two size measures.
//
// Scaling: the raw template (shape_library.h) is scaled uniformly by s = diameter_m / D_sieve,raw so
// that the particle's sieve diameter equals the class diameter (spheres: s = diameter_m, the member
// diameter being 1). Lengths scale with s, volume with s^3, inertia with rho s^5.
// Mass properties (mass_properties.h) and the sieve diameter (sieve_size.h) of the raw template are
// computed once per distinct shape and cached (thread-safe); scaling is exact.
// Spheres: mass = rho pi d^3 / 6 exactly as solver/material.h, inertia m d^2 / 10.
#pragma once

#include <vector>

#include "solver/scene.h"
#include "solver/shape/rotor_symmetry.h"
#include "solver/types.h"

namespace sievebench::solver {

struct ShapeProperties {
  bool sphere = true;                  // SphereShape: simulated by the sphere path, not as a body
  std::vector<Vec3> offset_m;          // member centres in the body frame (origin = centre of mass)
  std::vector<double> radius_m;        // member radii
  double volume_m3 = 0.0;
  double mass_kg = 0.0;
  Vec3 principal_inertia_kg_m2 = Vec3::Zero();  // ascending; body axes = principal axes
  // Symmetry of the principal moments (rotor_symmetry.h; equal moments symmetrised); spheres: spherical.
  RotorSymmetry rotor = RotorSymmetry::spherical;
  double sieve_diameter_m = 0.0;       // = class diameter_m by construction
  double volume_equivalent_diameter_m = 0.0;    // (6 V / pi)^(1/3)
  double bounding_radius_m = 0.0;      // max |offset| + radius
  double min_member_mass_kg = 0.0;     // rho pi d_min^3 / 6 of the smallest member (time step)
  double min_member_diameter_m = 0.0;
  double mass_relative_error = 0.0;    // estimated error of the union integration (0 = exact)
};

// Requires shape_problems(shape) empty and diameter_m, density > 0.
ShapeProperties shape_properties(const ShapeSpec& shape, double diameter_m, double density_kg_m3);

// Mass of one particle of the class [kg] (spheres: exactly sphere_mass()).
double particle_mass(const SizeClass& c, double density_kg_m3);

}  // namespace sievebench::solver
