// Small scene builders shared by the solver unit and verification tests.
#pragma once

#include <cstdlib>
#include <numbers>
#include <vector>

#include "solver/scene.h"

namespace sievebench::solver::testing {

// Threads of the test scenes: SIEVEBENCH_TEST_THREADS when set (the *.threads2 ctest variants of the
// verification suites), else 1. Every count gives the same results (docs/threading.md).
inline int test_threads() {
  const char* v = std::getenv("SIEVEBENCH_TEST_THREADS");
  const int n = v != nullptr ? std::atoi(v) : 1;
  return n >= 1 && n <= kMaxThreads ? n : 1;
}

// One size class of 3 mm spheres (rho 2500), G1 contact law (k_n = 1e4 N/m, e = 0.5, mu = 0.5,
// k_t/k_n = 2/7) for both pair kinds, 60 x 60 mm punched plate (5 mm holes, 1 mm bars, 1 mm thick),
// motionless linear drive (amplitude 0), no settling, dt = t_c,min/20; test_threads() threads.
inline Scene base_scene() {
  Scene s;
  s.run.threads = test_threads();
  SizeClass c;
  c.name = "fines";
  c.diameter_m = 3.0e-3;
  c.count = 1;
  s.particles.classes = {c};
  s.particles.density_kg_m3 = 2500.0;
  ContactParams p;
  p.restitution = 0.5;
  p.friction = 0.5;
  p.law = LinearSpringParams{1.0e4, std::nullopt, 2.0 / 7.0};
  s.material.particle_particle = p;
  s.material.particle_wall = p;
  s.deck.length_m = 0.06;
  s.deck.width_m = 0.06;
  s.deck.thickness_m = 1.0e-3;
  s.deck.side_wall_height_m = 0.04;
  s.deck.surface = PunchedPlate{5.0e-3, 1.0e-3, HoleShape::square, 0.0};
  s.motion = LinearMotion{25.0, 0.0, std::numbers::pi / 4.0};
  s.run.settle_time_s = 0.0;
  s.run.simulated_time_s = 0.01;
  s.run.output_interval_s = 0.001;
  s.run.time_step = ContactTimeFraction{0.05};
  return s;
}

// base_scene() with a random bed of four classes: `fines` 3 mm spheres, `near` 4.5 mm spheres,
// `dumbbells` (two 3 mm spheres, spacing ratio 0.5) and `tetrahedra` (sieve diameter 4.5 mm; count 0:
// class left out), filled between 0.5 mm and z_max_m above the deck, one thread.
inline Scene mixed_bed(int fines, int near, int dumbbells, int tetrahedra, double z_max_m) {
  Scene s = base_scene();
  s.run.threads = 1;
  auto& c = s.particles.classes;
  c[0].count = fines;
  SizeClass k = c[0];
  k.name = "near";
  k.diameter_m = 4.5e-3;
  k.count = near;
  c.push_back(k);
  k = c[0];
  k.name = "dumbbells";
  k.shape = DumbbellShape{0.5};
  k.count = dumbbells;
  c.push_back(k);
  if (tetrahedra > 0) {
    k = c[0];
    k.name = "tetrahedra";
    k.diameter_m = 4.5e-3;
    k.shape = TetrahedronShape{1.0};
    k.count = tetrahedra;
    c.push_back(k);
  }
  s.particles.packing = RandomPacking{0.5e-3, z_max_m, 0.05e-3, 100000};
  return s;
}

inline ImportedPacking packing_of(const std::vector<PlacedParticle>& particles) {
  ImportedPacking p;
  p.particles = particles;
  p.source = "test";
  return p;
}

// Sets the class counts of `s` to match an imported packing.
inline void use_packing(Scene& s, const std::vector<PlacedParticle>& particles) {
  std::vector<int> n(s.particles.classes.size(), 0);
  for (const auto& p : particles)
    if (p.size_class >= 0 && p.size_class < static_cast<int>(n.size())) ++n[p.size_class];
  for (size_t k = 0; k < n.size(); ++k) {
    s.particles.classes[k].count = n[k];
    s.particles.classes[k].mass_fraction.reset();
  }
  s.particles.packing = packing_of(particles);
}

}  // namespace sievebench::solver::testing
