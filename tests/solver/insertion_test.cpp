// Random sequential addition: inside the fill box, no overlaps, seeded, counts from mass fractions.
#include "solver/insertion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "solver/material.h"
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
    EXPECT_EQ(e.problems()[0].path, "/particles/packing");
    EXPECT_NE(e.problems()[0].message.find("class 'big'"), std::string::npos);
  }
}

}  // namespace
}  // namespace sievebench::solver
