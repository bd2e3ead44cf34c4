// Gauge scenes as data (jobs/documents/gauge_scene.h): the embedded documents parse, and G2 and G3
// are G1 with exactly the documented changes (so that a slip in one JSON file cannot go unnoticed).
#include "jobs/documents/gauge_scene.h"

#include <stdexcept>

#include <gtest/gtest.h>

#include "solver/insertion.h"

namespace sievebench::jobs {
namespace {

TEST(GaugeScenes, G1IsTheReferenceSceneWithItsImportedPacking) {
  const solver::Scene g1 = gauge_scene("g1");
  EXPECT_EQ(g1.name, "G1");
  const auto& packing = std::get<solver::ImportedPacking>(g1.particles.packing);
  EXPECT_EQ(packing.particles.size(), 1310u);
  EXPECT_EQ(solver::class_counts(g1), (std::vector<int>{953, 282, 75}));
  EXPECT_EQ(std::get<solver::FixedTimeStep>(g1.run.time_step).dt_s, 6.76133e-6);
  EXPECT_EQ(g1.run.threads, 1);
}

TEST(GaugeScenes, G2IsG1WithClumpsEqualMassesAndRandomFill) {
  const solver::Scene g1 = gauge_scene("g1");
  solver::Scene g2 = gauge_scene("g2");
  EXPECT_TRUE(std::holds_alternative<solver::DumbbellShape>(g2.particles.classes[0].shape));
  EXPECT_EQ(std::get<solver::DumbbellShape>(g2.particles.classes[0].shape).spacing_ratio, 0.5);
  EXPECT_TRUE(std::holds_alternative<solver::TetrahedronShape>(g2.particles.classes[1].shape));
  EXPECT_TRUE(std::holds_alternative<solver::SphereShape>(g2.particles.classes[2].shape));
  for (const auto& c : g2.particles.classes) EXPECT_EQ(c.mass_fraction, 1.0 / 3.0);
  EXPECT_EQ(g2.particles.total_mass_kg, 0.10099);
  EXPECT_EQ(std::get<solver::ContactTimeFraction>(g2.run.time_step).fraction, 0.05);
  // Undo the documented changes: what remains is G1.
  g2.name = g1.name;
  g2.particles = g1.particles;
  g2.run.time_step = g1.run.time_step;
  EXPECT_TRUE(g2 == g1);
}

TEST(GaugeScenes, G3IsG1On16TimesTheAreaWith16TimesTheInventory) {
  const solver::Scene g1 = gauge_scene("g1");
  solver::Scene g3 = gauge_scene("g3");
  EXPECT_EQ(solver::class_counts(g3), (std::vector<int>{16 * 953, 16 * 282, 16 * 75}));
  EXPECT_EQ(g3.deck.length_m * g3.deck.width_m, 16.0 * g1.deck.length_m * g1.deck.width_m);
  const auto& fill = std::get<solver::RandomPacking>(g3.particles.packing);
  EXPECT_EQ(fill.z_max_m, 0.04);  // G1's fill height: the same bed depth
  EXPECT_EQ(g3.run.simulated_time_s, 0.5);
  g3.name = g1.name;
  g3.particles = g1.particles;
  g3.deck.length_m = g1.deck.length_m;
  g3.deck.width_m = g1.deck.width_m;
  g3.run.simulated_time_s = g1.run.simulated_time_s;
  EXPECT_TRUE(g3 == g1);  // material, plate, motion, step, settle time, seed
}

TEST(GaugeScenes, UnknownNameIsRefused) {
  EXPECT_THROW(gauge_scene("g4"), std::invalid_argument);
  EXPECT_EQ(gauge_scene_names(), (std::vector<std::string>{"g1", "g2", "g3"}));
}

}  // namespace
}  // namespace sievebench::jobs
