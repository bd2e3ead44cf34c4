// Engine: resting contact, passage and removal, deck-contact onsets, stability detection.
#include "solver/engine.h"

#include <gtest/gtest.h>

#include <cmath>

#include "solver/insertion.h"
#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

// A sphere placed on the top face over a bar junction comes to rest with overlap m g / k
// (static equilibrium of the linear spring; the dashpot removes the initial oscillation: after
// 0.05 s ~ 260 contact times at e = 0.5 the residual is far below 1e-3 of the overlap).
TEST(SolverEngine, RestingOverlapIsWeightOverStiffness) {
  Scene s = testing::base_scene();
  testing::use_packing(s, {{1, 0, 3e-3, 0.0, 0.0, 1.5e-3}});
  Engine e(s, initial_particles(s));
  e.prepare();
  for (int k = 0; k < 10000; ++k) e.step();
  const double m = e.state().mass[0];
  EXPECT_NEAR(1.5e-3 - e.state().x[0].z(), m * 9.81 / 1.0e4, 1e-3 * m * 9.81 / 1.0e4);
  EXPECT_FALSE(e.instability());
  EXPECT_EQ(e.state().deck_onsets[0], 1);
}

// Centred above a hole a 3 mm sphere falls through without touching; it is removed once its
// centre is below z_pass = -t - A_z, and reported with zero deck contacts.
TEST(SolverEngine, PassesThroughHoleAndIsRemoved) {
  Scene s = testing::base_scene();
  testing::use_packing(s, {{7, 0, 3e-3, 3.0e-3, 3.0e-3, 2.0e-3}, {8, 0, 3e-3, 0.0, 0.0, 1.6e-3}});
  Engine e(s, initial_particles(s));
  e.prepare();
  bool removed = false;
  for (int k = 0; k < 10000 && !removed; ++k) {
    e.step();
    for (const auto& r : e.removed_last_step()) {
      EXPECT_EQ(r.particle_id, 7);
      EXPECT_EQ(r.deck_contacts, 0);
      // Free fall from z = 2 mm to z_pass = -1 mm: t = sqrt(2 * 3e-3 / 9.81), within one step.
      EXPECT_NEAR(r.t_s, std::sqrt(2.0 * 3.0e-3 / 9.81), 2.0 * e.dt());
      removed = true;
    }
  }
  ASSERT_TRUE(removed);
  ASSERT_EQ(e.state().size(), 1);
  EXPECT_EQ(e.state().id[0], 8);
  EXPECT_DOUBLE_EQ(e.pass_plane_z(), -1.0e-3);
}

// A sphere dropped onto the plate from 5 mm bounces a few times: every landing after a flight is
// one deck-contact onset, so the count is > 1, and a contact that persists is not recounted.
TEST(SolverEngine, CountsDeckContactOnsets) {
  Scene s = testing::base_scene();
  s.material.particle_wall.restitution = 0.9;
  testing::use_packing(s, {{1, 0, 3e-3, 0.0, 0.0, 5.0e-3}});
  Engine e(s, initial_particles(s));
  e.prepare();
  int previous = 0, landings = 0;
  bool was_on = false;
  for (int k = 0; k < 40000; ++k) {
    e.step();
    const bool on = e.state().on_deck[0] != 0;
    if (on && !was_on) ++landings;
    was_on = on;
    EXPECT_GE(e.state().deck_onsets[0], previous);
    previous = e.state().deck_onsets[0];
  }
  EXPECT_GT(landings, 3);
  EXPECT_EQ(e.state().deck_onsets[0], landings);
}

// dt = 20 t_c (allowed explicitly): the run must end unstable with a cause, results finite.
TEST(SolverEngine, HugeTimeStepEndsUnstable) {
  Scene s = testing::base_scene();
  s.particles.classes[0].count = 200;
  s.run.time_step = FixedTimeStep{20.0 * 1.3524e-4};
  s.run.allow_unsafe_time_step = true;
  s.run.simulated_time_s = 2.0;
  s.run.output_interval_s = 0.01;
  std::get<RandomPacking>(s.particles.packing).z_max_m = 0.01;
  const RunResult r = run(s);
  ASSERT_EQ(r.stop_reason, StopReason::unstable);
  ASSERT_TRUE(r.instability);
  EXPECT_FALSE(r.instability->cause.empty());
  EXPECT_GE(r.instability->particle_id, 1);
  EXPECT_TRUE(std::isfinite(r.instability->t_s));
  EXPECT_LT(r.instability->t_s, 2.0);
  for (const auto& smp : r.samples) {
    EXPECT_TRUE(std::isfinite(smp.kinetic_energy_j));
    for (const double m : smp.mass_kg) EXPECT_TRUE(std::isfinite(m));
  }
}

// The speed bound: 10 (V_peak + sqrt(2 g H) + v_0,max).
TEST(SolverEngine, SpeedLimitFromScene) {
  Scene s = testing::base_scene();
  std::get<LinearMotion>(s.motion).amplitude_m = 2e-3;
  testing::use_packing(s, {{1, 0, 3e-3, 0.0, 0.0, 0.01}});
  Engine e(s, initial_particles(s));
  e.state().v[0] = Vec3(0.0, 3.0, 4.0);
  e.prepare();
  const double h = 0.01 + 0.04 + 1e-3;
  EXPECT_NEAR(e.speed_limit(), 10.0 * (2e-3 * 2 * M_PI * 25.0 + std::sqrt(2 * 9.81 * h) + 5.0), 1e-12);
}

}  // namespace
}  // namespace sievebench::solver
