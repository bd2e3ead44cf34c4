// Single-contact rigs for the verification tests: an Engine with one or two spheres, gravity off
// unless asked, over a blank deck (a punched plate whose cell block is empty, i.e. a solid plane)
// or the G1 plate.
#pragma once

#include <cmath>
#include <vector>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver::testing {

// Deck of 1 x 1 m with no hole cell (pitch > deck): the top face is a plane z = 0 everywhere.
inline Scene blank_deck_scene(double restitution, double friction, double gravity) {
  Scene s = base_scene();
  s.deck.length_m = 1.0;
  s.deck.width_m = 1.0;
  s.deck.surface = PunchedPlate{1.0e-6, 2.0, HoleShape::square, 0.0};
  s.material.particle_particle.restitution = restitution;
  s.material.particle_wall.restitution = restitution;
  s.material.particle_particle.friction = friction;
  s.material.particle_wall.friction = friction;
  s.gravity_m_s2 = gravity;
  return s;
}

inline void set_time_step(Scene& s, double fraction_of_tc) {
  s.run.time_step = ContactTimeFraction{fraction_of_tc};
  s.run.output_interval_s = 1.0;  // only sets the rounding of dt (output interval / whole steps)
}

}  // namespace sievebench::solver::testing
