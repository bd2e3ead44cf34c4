// A ClassSummary of spheres for tests and benches that build RunResults by hand (sieve and
// volume-equivalent diameter = diameter, one member sphere).
#pragma once

#include <string>

#include "solver/result.h"

namespace sievebench::testing {

inline solver::ClassSummary sphere_class(const std::string& name, double diameter_m, double particle_mass_kg,
                                         int initial_count, double initial_mass_kg) {
  solver::ClassSummary c;
  c.name = name;
  c.diameter_m = c.sieve_diameter_m = c.volume_equivalent_diameter_m = diameter_m;
  c.particle_mass_kg = particle_mass_kg;
  c.initial_count = initial_count;
  c.initial_mass_kg = initial_mass_kg;
  return c;
}

}  // namespace sievebench::testing
