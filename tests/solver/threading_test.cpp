// Threads within one run (solver/engine.h, docs/threading.md): every thread count gives bitwise the
// same run as one thread -- residual curve, passages, diagnostics and the full final state. Kept
// short: threaded runs on a machine with fewer free cores than threads wait at every barrier.
#include <gtest/gtest.h>

#include <numbers>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/simulation.h"
#include "tests/solver/state_compare.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

// A G1-like bed with every force path exercised: free spheres of two sizes, dumbbell and tetrahedron
// clumps (member-member, member-sphere and member-wall contacts), friction and rolling friction,
// the blanking plate while settling, the moving deck with passages afterwards.
Scene mixed_scene() {
  Scene s = testing::mixed_bed(80, 16, 20, 8, 0.012);
  s.material.particle_particle.rolling_friction = 0.05;
  s.material.particle_wall.rolling_friction = 0.05;
  s.deck.width_m = 0.03;
  s.motion = LinearMotion{25.0, 2.0e-3, std::numbers::pi / 4.0};
  s.run.settle_time_s = 0.02;
  s.run.simulated_time_s = 0.03;
  s.run.output_interval_s = 0.005;
  s.run.seed = 7;
  return s;
}

RunResult run_with(Scene s, int threads) {
  s.run.threads = threads;
  return run(s);
}

TEST(SolverThreading, ResidualCurveAndPassagesAreBitwiseTheSameForEveryThreadCount) {
  const Scene s = mixed_scene();
  const RunResult one = run_with(s, 1);
  ASSERT_EQ(one.stop_reason, StopReason::completed);
  // The scene must really exercise contacts and passages, or the comparison says little.
  ASSERT_GT(one.passages.size(), 5u);
  ASSERT_GT(one.diagnostics.max_overlap_ratio, 0.0);
  ASSERT_GT(one.diagnostics.pair_steps, 0);
  ASSERT_GT(one.diagnostics.mean_coordination, 0.0);
  for (const int threads : {2}) {  // 3 (an uneven split) in the engine test below
    SCOPED_TRACE(threads);
    const RunResult r = run_with(s, threads);
    ASSERT_EQ(r.samples.size(), one.samples.size());
    for (size_t k = 0; k < r.samples.size(); ++k) {
      EXPECT_EQ(r.samples[k].mass_kg, one.samples[k].mass_kg);
      EXPECT_EQ(r.samples[k].count, one.samples[k].count);
      EXPECT_EQ(r.samples[k].kinetic_energy_j, one.samples[k].kinetic_energy_j);  // exact, not near
    }
    ASSERT_EQ(r.passages.size(), one.passages.size());
    for (size_t k = 0; k < r.passages.size(); ++k) {
      EXPECT_EQ(r.passages[k].particle_id, one.passages[k].particle_id);
      EXPECT_EQ(r.passages[k].t_s, one.passages[k].t_s);
      EXPECT_EQ(r.passages[k].deck_contacts, one.passages[k].deck_contacts);
    }
    EXPECT_EQ(r.diagnostics.max_overlap_ratio, one.diagnostics.max_overlap_ratio);
    EXPECT_EQ(r.diagnostics.neighbor_rebuilds, one.diagnostics.neighbor_rebuilds);
    EXPECT_EQ(r.diagnostics.pair_steps, one.diagnostics.pair_steps);
    EXPECT_EQ(r.diagnostics.mean_coordination, one.diagnostics.mean_coordination);
  }
}

// The full state (positions, velocities, spins, forces, wall histories, body poses) after stepping
// the engine directly, compared bit for bit.
TEST(SolverThreading, EngineStateIsBitwiseTheSameForEveryThreadCount) {
  const Scene s = mixed_scene();
  const std::vector<PlacedParticle> placed = initial_particles(s);
  auto stepped = [&](int threads) {
    auto e = std::make_unique<Engine>(s, placed);
    e->set_threads(threads);
    e->set_blanking_plate(true);
    for (auto& v : e->state().v) v = Vec3(0.0, 0.0, -0.3);  // the lowest land within 1000 steps
    for (auto& v : e->bodies().v) v = Vec3(0.0, 0.0, -0.3);
    e->prepare();
    for (int k = 0; k < 1000; ++k) e->step();
    e->set_blanking_plate(false);
    e->set_deck_moving(true, e->time());
    for (int k = 0; k < 1000; ++k) e->step();
    return e;
  };
  const auto one = stepped(1);
  const auto two = stepped(3);
  ASSERT_FALSE(one->instability());
  int on_walls = 0;  // part of the bed has landed: deck contacts (with histories) are compared too
  for (int i = 0; i < one->state().size(); ++i) on_walls += one->state().walls[i].n > 0;
  ASSERT_GT(on_walls, 0);
  ASSERT_GT(one->bodies().size(), 0);
  testing::expect_bitwise_same_state(*one, *two);
}

}  // namespace
}  // namespace sievebench::solver
