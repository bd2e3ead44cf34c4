// Engine: resting contact, passage and removal, deck-contact onsets, stability detection.
#include "solver/engine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "solver/insertion.h"
#include "solver/simulation.h"
#include "tests/solver/state_compare.h"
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

// The work counters of the benchmark: the neighbour list holds the pairs within r_i + r_j + skin
// (here the touching pair and one at half a skin's gap), the contact count only the pair that
// overlaps (1e-5 m of 3 mm spheres: after one step of ~1e-5 s from rest they still overlap); a
// sphere 10 mm away is in neither.
TEST(SolverEngine, PairAndContactCountsOfTheNeighbourList) {
  Scene s = testing::base_scene();
  s.run.neighbor_skin_m = 0.4e-3;
  const double d = 3.0e-3, z = 0.02;
  testing::use_packing(s, {{1, 0, d, 0.0, 0.0, z},
                           {2, 0, d, d - 1.0e-5, 0.0, z},
                           {3, 0, d, 2.0 * d - 1.0e-5 + 0.2e-3, 0.0, z},
                           {4, 0, d, 0.0, 0.015, z}});
  Engine e(s, initial_particles(s));
  e.prepare();
  e.step();
  EXPECT_EQ(e.pair_count(), 2);
  EXPECT_EQ(e.touching_pairs(), 1);
}

// Rebuild criterion of velocity Verlet: the list is rebuilt once the two largest displacements
// from the build positions sum to more than the skin. Three spheres in free space (no gravity, far
// from the deck and walls), skin 0.4 mm, drift at 1 m/s: one sphere alone may travel up to the whole
// skin before a rebuild, two together up to half the skin each.
TEST(SolverEngine, RebuildsWhenTheTwoLargestDisplacementsExceedTheSkin) {
  auto rebuilds_after = [](bool two_moving, double travel_m) {
    Scene s = testing::base_scene();
    s.gravity_m_s2 = 0.0;
    s.run.neighbor_skin_m = 0.4e-3;
    testing::use_packing(s, {{1, 0, 3e-3, -0.01, 0.0, 0.02}, {2, 0, 3e-3, 0.0, 0.0, 0.02}, {3, 0, 3e-3, 0.01, 0.0, 0.02}});
    Engine e(s, initial_particles(s));
    e.state().v[0] = Vec3(0.0, 1.0, 0.0);
    if (two_moving) e.state().v[2] = Vec3(0.0, -1.0, 0.0);
    e.prepare();
    const std::int64_t before = e.neighbor_rebuilds();
    // Steps of travel_m at 1 m/s, rounded down: the displacement stays below travel_m.
    const auto steps = static_cast<int>(std::floor(travel_m / e.dt()));
    for (int k = 0; k < steps; ++k) e.step();
    return e.neighbor_rebuilds() - before;
  };
  EXPECT_EQ(rebuilds_after(false, 0.9 * 0.4e-3), 0);   // 0.9 skin: beyond skin/2, no rebuild
  EXPECT_EQ(rebuilds_after(false, 1.1 * 0.4e-3), 1);
  EXPECT_EQ(rebuilds_after(true, 0.45 * 0.4e-3), 0);   // 0.9 skin together
  EXPECT_EQ(rebuilds_after(true, 0.55 * 0.4e-3), 1);
}

// The criterion never misses a contact: two spheres approaching head on, starting 1.05 skins
// beyond contact (outside the list), run bitwise as with a skin so large that they are always in
// the list (pairs apart contribute nothing, so the lists differ only in pairs that do not touch).
TEST(SolverEngine, ApproachFromOutsideTheListRunsAsWithAWideSkin) {
  auto run = [](double skin_m) {
    Scene s = testing::base_scene();
    s.gravity_m_s2 = 0.0;
    s.run.neighbor_skin_m = skin_m;
    const double d = 3e-3, gap = 1.05 * 0.4e-3;
    testing::use_packing(s, {{1, 0, d, -0.5 * (d + gap), 0.0, 0.02}, {2, 0, d, 0.5 * (d + gap), 0.0, 0.02}});
    auto e = std::make_unique<Engine>(s, initial_particles(s));
    e->state().v[0] = Vec3(0.5, 0.0, 0.0);
    e->state().v[1] = Vec3(-0.5, 0.0, 0.0);
    e->prepare();
    int touching_steps = 0;
    for (int k = 0; k < 4000; ++k) {
      e->step();
      touching_steps += e->touching_pairs() > 0;
    }
    return std::make_pair(std::move(e), touching_steps);
  };
  const auto [narrow, narrow_touching] = run(0.4e-3);
  const auto [wide, wide_touching] = run(10e-3);
  EXPECT_GT(narrow_touching, 0);  // they collide (and separate: 4000 steps is many contact times)
  EXPECT_EQ(narrow_touching, wide_touching);
  EXPECT_GT(narrow->neighbor_rebuilds(), 1);
  testing::expect_bitwise_same_state(*narrow, *wide);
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
  // Buried until the next neighbour build (Engine::remove_passed): the counts leave it out, and
  // every read of the arrays that may not compact them refuses, naming the call.
  EXPECT_EQ(e.particle_count(), 1);
  EXPECT_EQ(e.sphere_count(), 1);
  EXPECT_EQ(e.free_spheres(), 1);
  const Engine& view = e;
  std::vector<double> mass;
  std::vector<int> count;
  EXPECT_THROW((void)view.state(), std::logic_error);
  EXPECT_THROW((void)view.kinetic_energy(), std::logic_error);
  EXPECT_THROW((void)view.save_state(SavedPhase::vibrate, 1), std::logic_error);
  try {
    view.inventory(mass, count);
    ADD_FAILURE() << "inventory read the arrays with a buried sphere";
  } catch (const std::logic_error& err) {
    EXPECT_NE(std::string(err.what()).find("inventory"), std::string::npos) << err.what();
  }
  e.flush_removals();
  ASSERT_EQ(view.state().size(), 1);
  EXPECT_EQ(view.state().id[0], 8);
  view.inventory(mass, count);
  EXPECT_EQ(count[0], 1);
  EXPECT_DOUBLE_EQ(e.pass_plane_z(), -1.0e-3);
}

// Under velocity Verlet a passed sphere is buried in the arrays until the next neighbour build
// (Engine::remove_passed). The same bed stepped once with the burial and once with
// flush_removals() after every step (a removal at once) must give bitwise the same run: the same
// passages in the same steps, then the same state of every remaining sphere and clump. The bed has
// clumps too, whose passage compacts at once with the buried spheres; 2 threads on one side.
TEST(SolverEngine, BuriedPassagesGiveBitwiseTheRunOfAnImmediateRemoval) {
  Scene s = testing::mixed_bed(80, 16, 20, 8, 0.012);
  s.deck.width_m = 0.03;
  s.motion = LinearMotion{25.0, 2.0e-3, std::numbers::pi / 4.0};
  const std::vector<PlacedParticle> placed = initial_particles(s);
  struct Run {
    std::unique_ptr<Engine> engine;
    std::vector<std::vector<std::pair<int, double>>> passed;  // (id, t) per step
    int steps_with_buried = 0;
    int clumps_passed = 0;  // classes 2 and 3 are the dumbbells and tetrahedra
  };
  auto stepped = [&](bool flush_every_step, int threads) {
    Run r{std::make_unique<Engine>(s, placed), {}, 0, 0};
    Engine& e = *r.engine;
    e.set_threads(threads);
    e.set_blanking_plate(true);
    for (auto& v : e.state().v) v = Vec3(0.0, 0.0, -0.3);
    for (auto& v : e.bodies().v) v = Vec3(0.0, 0.0, -0.3);
    e.prepare();
    for (int k = 0; k < 15000; ++k) {
      if (k == 1000) {
        e.set_blanking_plate(false);
        e.set_deck_moving(true, e.time());
      }
      e.step();
      std::vector<std::pair<int, double>> step_passed;
      for (const auto& p : e.removed_last_step()) {
        step_passed.emplace_back(p.particle_id, p.t_s);
        r.clumps_passed += p.size_class >= 2 ? 1 : 0;
      }
      r.passed.push_back(step_passed);
      if (flush_every_step) e.flush_removals();
      // Spheres still buried: the const view refuses to show them (and the counts leave them out).
      bool buried = false;
      try {
        (void)std::as_const(e).state();
      } catch (const std::logic_error&) {
        buried = true;
      }
      r.steps_with_buried += buried ? 1 : 0;
    }
    return r;
  };
  const Run buried = stepped(false, 1), at_once = stepped(true, 1), buried2 = stepped(false, 2);
  ASSERT_FALSE(buried.engine->instability());
  EXPECT_GT(buried.steps_with_buried, 0);  // the burial was exercised ...
  EXPECT_EQ(at_once.steps_with_buried, 0);  // ... and the reference never buries
  size_t passages = 0;
  for (const auto& step : buried.passed) passages += step.size();
  ASSERT_GT(passages, 10u);
  EXPECT_GT(buried.clumps_passed, 0);
  for (const Run* other : {&at_once, &buried2}) {
    EXPECT_EQ(other->passed, buried.passed);
    Engine& a = *buried.engine;
    Engine& b = *other->engine;
    EXPECT_EQ(a.particle_count(), b.particle_count());
    testing::expect_bitwise_same_state(a, b);
    EXPECT_EQ(a.kinetic_energy(), b.kinetic_energy());
    EXPECT_EQ(a.neighbor_rebuilds(), b.neighbor_rebuilds());
  }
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
