// validate(): every problem reported with the JSON Pointer of its field.
#include <gtest/gtest.h>

#include <algorithm>

#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

bool has(const std::vector<Problem>& ps, const std::string& path, const std::string& fragment = "") {
  return std::any_of(ps.begin(), ps.end(), [&](const Problem& p) {
    return p.path == path && p.message.find(fragment) != std::string::npos;
  });
}

std::string dump(const std::vector<Problem>& ps) {
  std::string s;
  for (const auto& p : ps) s += p.path + ": " + p.message + "\n";
  return s;
}

TEST(SolverValidate, BaseSceneIsValid) {
  const auto ps = validate(testing::base_scene());
  EXPECT_TRUE(ps.empty()) << dump(ps);
}

TEST(SolverValidate, ReportsEveryProblemWithItsPath) {
  Scene s = testing::base_scene();
  s.particles.classes[0].diameter_m = -1.0;
  s.particles.density_kg_m3 = 0.0;
  s.material.particle_particle.restitution = 1.5;
  s.material.particle_wall.friction = -0.1;
  std::get<PunchedPlate>(s.deck.surface).aperture_m = 0.0;
  std::get<LinearMotion>(s.motion).frequency_hz = 0.0;
  s.run.output_interval_s = -1.0;
  s.gravity_m_s2 = -9.81;
  const auto ps = validate(s);
  EXPECT_TRUE(has(ps, "/particles/classes/0/diameter_m", "> 0")) << dump(ps);
  EXPECT_TRUE(has(ps, "/particles/density_kg_m3")) << dump(ps);
  EXPECT_TRUE(has(ps, "/material/particle_particle/restitution", "(0, 1]")) << dump(ps);
  EXPECT_TRUE(has(ps, "/material/particle_wall/friction")) << dump(ps);
  EXPECT_TRUE(has(ps, "/deck/surface/aperture_m")) << dump(ps);
  EXPECT_TRUE(has(ps, "/motion/frequency_hz")) << dump(ps);
  EXPECT_TRUE(has(ps, "/run/output_interval_s")) << dump(ps);
  EXPECT_TRUE(has(ps, "/gravity_m_s2")) << dump(ps);
}

// dt above the smallest contact time (1.3524e-4 s for 3 mm pairs) is refused unless allowed.
TEST(SolverValidate, UnsafeTimeStep) {
  Scene s = testing::base_scene();
  s.run.time_step = FixedTimeStep{2.0e-4};
  auto ps = validate(s);
  EXPECT_TRUE(has(ps, "/run/time_step", "exceeds the smallest contact time")) << dump(ps);
  s.run.allow_unsafe_time_step = true;
  ps = validate(s);
  EXPECT_TRUE(ps.empty()) << dump(ps);
  s.run.time_step = FixedTimeStep{0.0};
  EXPECT_TRUE(has(validate(s), "/run/time_step"));
  s.run.time_step = ContactTimeFraction{1.5};
  s.run.allow_unsafe_time_step = false;
  EXPECT_TRUE(has(validate(s), "/run/time_step", "exceeds"));
}

TEST(SolverValidate, OutputIntervalAtLeastOneStep) {
  Scene s = testing::base_scene();
  s.run.time_step = FixedTimeStep{5e-6};
  s.run.output_interval_s = 1e-6;
  EXPECT_TRUE(has(validate(s), "/run/output_interval_s", "shorter than one time step"));
}

TEST(SolverValidate, CountOrMassFraction) {
  Scene s = testing::base_scene();
  s.particles.classes[0].mass_fraction = 1.0;
  EXPECT_TRUE(has(validate(s), "/particles/classes/0/count", "exactly one"));
  s.particles.classes[0].count.reset();
  EXPECT_TRUE(has(validate(s), "/particles/total_mass_kg", "required"));
  s.particles.total_mass_kg = 0.01;
  EXPECT_TRUE(validate(s).empty()) << dump(validate(s));
  s.particles.classes[0].mass_fraction = 0.5;
  EXPECT_TRUE(has(validate(s), "/particles/classes", "sum to 1"));
}

TEST(SolverValidate, StiffnessOrCollisionTime) {
  Scene s = testing::base_scene();
  s.material.particle_wall.collision_time_s = 1e-4;
  EXPECT_TRUE(has(validate(s), "/material/particle_wall/normal_stiffness_n_per_m", "exactly one"));
  s.material.particle_wall.normal_stiffness_n_per_m.reset();
  EXPECT_TRUE(validate(s).empty());
  s.material.particle_wall.collision_time_s = -1.0;
  EXPECT_TRUE(has(validate(s), "/material/particle_wall/collision_time_s"));
}

TEST(SolverValidate, ImportedPackingChecks) {
  Scene s = testing::base_scene();
  testing::use_packing(s, {{1, 0, 3e-3, 0.0, 0.0, 0.01}, {2, 0, 3e-3, 0.0295, 0.0, 0.01}});
  EXPECT_TRUE(has(validate(s), "/particles/packing/particles/1/x_m", "side walls")) << dump(validate(s));
  testing::use_packing(s, {{1, 1, 3e-3, 0.0, 0.0, 0.01}});
  s.particles.classes[0].count = 1;
  EXPECT_TRUE(has(validate(s), "/particles/packing/particles/0/size_class", "out of range"));
  testing::use_packing(s, {{1, 0, 4e-3, 0.0, 0.0, 0.01}});
  EXPECT_TRUE(has(validate(s), "/particles/packing/particles/0/diameter_m", "class diameter"));
  testing::use_packing(s, {{1, 0, 3e-3, 0.0, 0.0, 0.01}});
  s.particles.classes[0].count = 5;
  EXPECT_TRUE(has(validate(s), "/particles/classes/0/count", "imported packing has 1"));
}

TEST(SolverValidate, DeckChecks) {
  Scene s = testing::base_scene();
  s.deck.inclination_rad = 2.0;
  s.deck.surface = PunchedPlate{5e-3, 1e-3, HoleShape::slotted, 2e-3};
  const auto ps = validate(s);
  EXPECT_TRUE(has(ps, "/deck/inclination_deg", "deg")) << dump(ps);
  EXPECT_TRUE(has(ps, "/deck/surface/slot_length_m")) << dump(ps);
  s = testing::base_scene();
  s.deck.surface = WovenWire{5e-3, 0.0};
  EXPECT_TRUE(has(validate(s), "/deck/surface/wire_diameter_m"));
}

TEST(SolverValidate, RunThrowsSceneErrorWithAllProblems) {
  Scene s = testing::base_scene();
  s.particles.density_kg_m3 = -1.0;
  s.run.simulated_time_s = 0.0;
  try {
    run(s);
    FAIL() << "run() accepted an invalid scene";
  } catch (const SceneError& e) {
    EXPECT_TRUE(has(e.problems(), "/particles/density_kg_m3"));
    EXPECT_TRUE(has(e.problems(), "/run/simulated_time_s"));
    EXPECT_NE(std::string(e.what()).find("/run/simulated_time_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace sievebench::solver
