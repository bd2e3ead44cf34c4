// Whole runs: bitwise determinism, mass bookkeeping (remaining + passed = loaded), sample times.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

// 150 fines + 30 near-size spheres on the G1 plate, G1 motion, short settle and vibration.
Scene small_screen() {
  Scene s = testing::base_scene();
  s.particles.classes[0].count = 150;
  SizeClass near;
  near.name = "near";
  near.diameter_m = 4.5e-3;
  near.count = 30;
  s.particles.classes.push_back(near);
  std::get<RandomPacking>(s.particles.packing).z_max_m = 0.02;
  s.motion = LinearMotion{25.0, 2.0e-3, std::numbers::pi / 4.0};
  s.run.settle_time_s = 0.06;
  s.run.simulated_time_s = 0.15;
  s.run.output_interval_s = 0.01;
  s.run.seed = 3;
  return s;
}

TEST(VerificationRun, DeterministicBitwise) {
  const Scene s = small_screen();
  const RunResult a = run(s);
  const RunResult b = run(s);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t k = 0; k < a.samples.size(); ++k) {
    EXPECT_EQ(a.samples[k].count, b.samples[k].count);
    EXPECT_EQ(0, std::memcmp(a.samples[k].mass_kg.data(), b.samples[k].mass_kg.data(),
                             sizeof(double) * a.samples[k].mass_kg.size()));
    EXPECT_EQ(0, std::memcmp(&a.samples[k].kinetic_energy_j, &b.samples[k].kinetic_energy_j, sizeof(double)));
  }
  ASSERT_EQ(a.passages.size(), b.passages.size());
  for (size_t k = 0; k < a.passages.size(); ++k) {
    EXPECT_EQ(a.passages[k].particle_id, b.passages[k].particle_id);
    EXPECT_EQ(a.passages[k].t_s, b.passages[k].t_s);
    EXPECT_EQ(a.passages[k].deck_contacts, b.passages[k].deck_contacts);
  }
  EXPECT_EQ(a.diagnostics.neighbor_rebuilds, b.diagnostics.neighbor_rebuilds);
  EXPECT_GT(a.passages.size(), 0u);  // the scene screens: the comparison covers passages
}

TEST(VerificationRun, MassBookkeeping) {
  const Scene s = small_screen();
  const RunResult r = run(s);
  ASSERT_EQ(r.stop_reason, StopReason::completed);
  // Samples at t = 0 and every 0.01 s up to 0.15 s (16 samples), t on whole steps.
  ASSERT_EQ(r.samples.size(), 16u);
  EXPECT_EQ(r.samples[0].t_s, 0.0);
  for (size_t k = 0; k < r.samples.size(); ++k) EXPECT_NEAR(r.samples[k].t_s, 0.01 * k, r.diagnostics.dt_s);
  // The blanking plate keeps everything on the screen during settling.
  EXPECT_EQ(r.classes[0].initial_count, 150);
  EXPECT_EQ(r.classes[1].initial_count, 30);
  for (const auto& smp : r.samples) {
    for (size_t c = 0; c < r.classes.size(); ++c) {
      int passed = 0;
      for (const auto& e : r.passages)
        if (e.size_class == static_cast<int>(c) && e.t_s <= smp.t_s) ++passed;
      EXPECT_EQ(smp.count[c] + passed, r.classes[c].initial_count) << "t = " << smp.t_s;
      // Mass: count times the particle mass, to rounding of the per-particle sum.
      EXPECT_NEAR(smp.mass_kg[c] + passed * r.classes[c].particle_mass_kg, r.classes[c].initial_mass_kg,
                  1e-12 * r.classes[c].initial_mass_kg);
    }
    EXPECT_TRUE(std::isfinite(smp.kinetic_energy_j));
  }
  for (size_t k = 1; k < r.passages.size(); ++k) EXPECT_GE(r.passages[k].t_s, r.passages[k - 1].t_s);
  EXPECT_NEAR(r.diagnostics.pass_plane_z_m, -1.0e-3 - 2.0e-3 * std::sin(std::numbers::pi / 4.0), 1e-15);
  EXPECT_LT(r.diagnostics.max_overlap_ratio, 0.05);
}

}  // namespace
}  // namespace sievebench::solver
