// Random sequential addition: inside the fill box, no overlaps, seeded, counts from mass fractions.
#include "solver/insertion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "solver/engine.h"
#include "solver/material.h"
#include "solver/shape/shape_properties.h"
#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

Scene two_class_scene() {
  Scene s = testing::base_scene();
  s.particles.classes[0].count = 300;
  SizeClass big;
  big.name = "big";
  big.diameter_m = 7.0e-3;
  big.count = 20;
  s.particles.classes.push_back(big);
  return s;
}

TEST(SolverInsertion, RandomPackingRespectsBoxAndGap) {
  const Scene s = two_class_scene();
  const auto& rp = std::get<RandomPacking>(s.particles.packing);
  const auto ps = initial_particles(s);
  ASSERT_EQ(ps.size(), 320u);
  // Largest first, ids in placement order.
  EXPECT_EQ(ps.front().size_class, 1);
  EXPECT_EQ(ps.back().size_class, 0);
  for (size_t k = 0; k < ps.size(); ++k) {
    const auto& p = ps[k];
    EXPECT_EQ(p.id, static_cast<int>(k) + 1);
    const double r = 0.5 * p.diameter_m;
    EXPECT_LE(std::abs(p.x_m), 0.03 - r - rp.min_gap_m);
    EXPECT_LE(std::abs(p.y_m), 0.03 - r - rp.min_gap_m);
    EXPECT_GE(p.z_m, rp.z_min_m + r);
    EXPECT_LE(p.z_m, s.deck.side_wall_height_m - r);
    for (size_t j = 0; j < k; ++j) {
      const auto& q = ps[j];
      const double d = std::sqrt((p.x_m - q.x_m) * (p.x_m - q.x_m) + (p.y_m - q.y_m) * (p.y_m - q.y_m) +
                                 (p.z_m - q.z_m) * (p.z_m - q.z_m));
      EXPECT_GE(d, 0.5 * (p.diameter_m + q.diameter_m) + rp.min_gap_m);
    }
  }
}

TEST(SolverInsertion, SeededAndDeterministic) {
  Scene s = two_class_scene();
  const auto a = initial_particles(s);
  const auto b = initial_particles(s);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].x_m, b[k].x_m);
  s.run.seed = 2;
  EXPECT_NE(initial_particles(s)[0].x_m, a[0].x_m);
}

// 0.6 of 10 g in 3 mm spheres of 3.534e-5 kg -> round(169.77) = 170.
TEST(SolverInsertion, CountsFromMassFraction) {
  Scene s = two_class_scene();
  s.particles.total_mass_kg = 0.01;
  s.particles.classes[0].count.reset();
  s.particles.classes[0].mass_fraction = 0.6;
  s.particles.classes[1].count.reset();
  s.particles.classes[1].mass_fraction = 0.4;
  const auto n = class_counts(s);
  EXPECT_EQ(n[0], 170);
  EXPECT_EQ(n[1], static_cast<int>(std::llround(0.004 / sphere_mass(7e-3, 2500.0))));
}

TEST(SolverInsertion, OverfullBoxFailsWithPath) {
  Scene s = two_class_scene();
  s.particles.classes[1].count = 5000;
  auto& rp = std::get<RandomPacking>(s.particles.packing);
  rp.max_attempts_per_particle = 200;
  try {
    initial_particles(s);
    FAIL() << "overfull packing accepted";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].pointer, "/particles/packing");
    EXPECT_NE(e.problems()[0].message.find("class 'big'"), std::string::npos);
  }
}


// Mixed scene (spheres, dumbbells, tetrahedra; mass fractions): random sequential addition with
// random orientations places every member sphere inside the box (walls + gap, z >= z_min) and no two
// spheres of different particles closer than r_i + r_j + gap (brute force over all member spheres
// from the engine's state); same seed, same placement including orientations; counts from the clump
// particle masses.
TEST(SolverInsertion, ClumpsPackedWithOrientationsAndNoOverlap) {
  Scene s = testing::base_scene();
  SizeClass dumb = s.particles.classes[0], tet = s.particles.classes[0];
  dumb.name = "dumbbells";
  dumb.shape = DumbbellShape{0.5};
  tet.name = "tetra";
  tet.diameter_m = 4.5e-3;
  tet.shape = TetrahedronShape{1.0};
  s.particles.classes.push_back(dumb);
  s.particles.classes.push_back(tet);
  for (auto& c : s.particles.classes) {
    c.count.reset();
    c.mass_fraction = 1.0 / 3.0;
  }
  s.particles.total_mass_kg = 0.01;
  const auto counts = class_counts(s);
  EXPECT_EQ(counts[1], static_cast<int>(std::llround(0.01 / 3.0 / particle_mass(dumb, 2500.0))));
  const auto a = initial_particles(s), b = initial_particles(s);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].x_m, b[k].x_m);
    EXPECT_EQ(a[k].qx, b[k].qx);
  }
  Engine e(s, a);
  const auto& p = e.state();
  const auto& rp = std::get<RandomPacking>(s.particles.packing);
  const double gap = rp.min_gap_m;
  for (int i = 0; i < p.size(); ++i) {
    EXPECT_LE(std::abs(p.x[i].x()), 0.03 - p.radius[i] - gap + 1e-12);
    EXPECT_LE(std::abs(p.x[i].y()), 0.03 - p.radius[i] - gap + 1e-12);
    EXPECT_GE(p.x[i].z(), rp.z_min_m + p.radius[i] - 1e-12);
    for (int j = i + 1; j < p.size(); ++j) {
      if (p.id[i] == p.id[j]) continue;
      EXPECT_GE((p.x[i] - p.x[j]).norm(), p.radius[i] + p.radius[j] + gap - 1e-12);
    }
  }
  EXPECT_EQ(e.bodies().size(), counts[1] + counts[2]);
  EXPECT_EQ(e.free_spheres(), counts[0]);
}

}  // namespace
}  // namespace sievebench::solver
