// validate(): every problem reported with the JSON Pointer of its field.
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

bool has(const std::vector<Problem>& ps, const std::string& path, const std::string& fragment = "") {
  return std::any_of(ps.begin(), ps.end(), [&](const Problem& p) {
    return p.pointer == path && p.message.find(fragment) != std::string::npos;
  });
}

std::string dump(const std::vector<Problem>& ps) {
  std::string s;
  for (const auto& p : ps) s += p.pointer + ": " + p.message + "\n";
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
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).collision_time_s = 1e-4;
  EXPECT_TRUE(has(validate(s), "/material/particle_wall/normal_stiffness_n_per_m", "exactly one"));
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).normal_stiffness_n_per_m.reset();
  EXPECT_TRUE(validate(s).empty());
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).collision_time_s = -1.0;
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

// ---- numerical and physical ranges: scenes that used to run to "completed" with wrong results ----

// f = 1e308 Hz: peak speed and acceleration overflow and the period is 1e-308 s.
TEST(SolverValidate, AbsurdFrequencyIsRefused) {
  Scene s = testing::base_scene();
  s.motion = LinearMotion{1e308, 2e-3, std::numbers::pi / 4.0};
  auto ps = validate(s);
  EXPECT_TRUE(has(ps, "/motion/frequency_hz", "must be finite")) << dump(ps);
  // Finite but unresolved: 10 kHz (no amplitude, so no throw) spans 15 steps of dt = 6.76e-6 s.
  s.motion = LinearMotion{1e4, 0.0, std::numbers::pi / 4.0};
  ps = validate(s);
  ASSERT_EQ(ps.size(), 1u) << dump(ps);
  EXPECT_TRUE(has(ps, "/motion/frequency_hz", "spans only")) << dump(ps);
  // 1 kHz spans ~150 steps: accepted.
  s.motion = LinearMotion{1e3, 0.0, std::numbers::pi / 4.0};
  EXPECT_TRUE(validate(s).empty()) << dump(validate(s));
}

// simulated_time_s = 1e308 ended after one step (llround of an overflowing step count).
TEST(SolverValidate, TimesMustGiveCountableStepsAndSamples) {
  Scene s = testing::base_scene();
  s.run.simulated_time_s = 1e308;
  EXPECT_TRUE(has(validate(s), "/run/simulated_time_s", "more than the 2^53")) << dump(validate(s));
  s = testing::base_scene();
  s.run.settle_time_s = 1e300;
  EXPECT_TRUE(has(validate(s), "/run/settle_time_s", "more than the 2^53")) << dump(validate(s));
  // 100 s at 1e-5 s per sample: 1e7 samples (steps 1.5e7 are fine).
  s = testing::base_scene();
  s.run.simulated_time_s = 100.0;
  s.run.output_interval_s = 1e-5;
  auto ps = validate(s);
  ASSERT_EQ(ps.size(), 1u) << dump(ps);
  EXPECT_TRUE(has(ps, "/run/output_interval_s", "residual samples")) << dump(ps);
  // 1e6 particles x ~1.5e13 steps: more particle-steps than an int64 counts.
  s = testing::base_scene();
  s.particles.classes[0].count = 1000000;
  s.run.simulated_time_s = 1e8;
  s.run.output_interval_s = 1000.0;
  EXPECT_TRUE(has(validate(s), "/run/simulated_time_s", "particle-steps")) << dump(validate(s));
}

// A pitch (aperture + bar) beyond the deck left no hole: the run behaved as a solid plate.
TEST(SolverValidate, AperturesMustFitTheDeck) {
  Scene s = testing::base_scene();  // 60 x 60 mm deck
  s.deck.surface = PunchedPlate{0.07, 1e-3, HoleShape::square, 0.0};
  auto ps = validate(s);
  EXPECT_TRUE(has(ps, "/deck/surface/aperture_m", "exceeds the deck length")) << dump(ps);
  EXPECT_TRUE(has(ps, "/deck/surface/aperture_m", "exceeds the deck width")) << dump(ps);
  // Exactly one cell per direction (pitch = 60 mm) is a deck with one hole: accepted.
  s.deck.surface = PunchedPlate{0.059, 1e-3, HoleShape::square, 0.0};
  EXPECT_FALSE(has(validate(s), "/deck/surface/aperture_m")) << dump(validate(s));
  // Slots: the slot length (+ bar) sets the pitch along the deck length.
  s.deck.surface = PunchedPlate{5e-3, 1e-3, HoleShape::slotted, 0.065};
  ps = validate(s);
  EXPECT_TRUE(has(ps, "/deck/surface/slot_length_m", "exceeds the deck length")) << dump(ps);
  EXPECT_FALSE(has(ps, "/deck/surface/aperture_m")) << dump(ps);
  s.deck.surface = WovenWire{0.06, 1e-3};
  EXPECT_TRUE(has(validate(s), "/deck/surface/aperture_m", "exceeds the deck length")) << dump(validate(s));
  // Holes numbered past the contact feature range (aperture typed in m instead of mm the other way).
  s.deck.surface = PunchedPlate{5e-6, 1e-6, HoleShape::square, 0.0};
  EXPECT_TRUE(has(validate(s), "/deck/surface/aperture_m", "hole cells")) << dump(validate(s));
}

// k_n = 1e308 between particles overflowed k/m to inf, so t_c was inf and the time step was judged on
// the wall contact alone.
TEST(SolverValidate, EveryPairKindNeedsAFiniteContactTime) {
  Scene s = testing::base_scene();
  std::get<solver::LinearSpringParams>(s.material.particle_particle.law).normal_stiffness_n_per_m = 1e308;
  auto ps = validate(s);
  EXPECT_TRUE(has(ps, "/material/particle_particle/normal_stiffness_n_per_m", "no finite contact time")) << dump(ps);
  s = testing::base_scene();
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).normal_stiffness_n_per_m.reset();
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).collision_time_s = 1e-300;  // k_n = m pi^2 / t_c^2 overflows
  ps = validate(s);
  EXPECT_TRUE(has(ps, "/material/particle_wall/collision_time_s", "no finite contact time")) << dump(ps);
  // A stiff but finite particle-particle law sets the time step through its own contact time: with
  // a fixed dt between the two contact times it is refused.
  s = testing::base_scene();
  std::get<solver::LinearSpringParams>(s.material.particle_particle.law).normal_stiffness_n_per_m = 1e8;  // t_c ~ 1.4e-6 s, wall t_c ~ 1.9e-4 s
  s.run.time_step = FixedTimeStep{1e-5};
  EXPECT_TRUE(has(validate(s), "/run/time_step", "exceeds the smallest contact time")) << dump(validate(s));
}

TEST(SolverValidate, ParticleMassMustBeFinite) {
  Scene s = testing::base_scene();
  s.particles.density_kg_m3 = 1e307;
  s.particles.classes[0].diameter_m = 1e3;
  EXPECT_TRUE(has(validate(s), "/particles/classes/0/diameter_m", "particle mass")) << dump(validate(s));
}

// "amplitude_m": 2 meant in mm: 67 x the deck length is refused, and so is the throw number 3560.
TEST(SolverValidate, AmplitudeAndThrowNumberMustBePlausible) {
  Scene s = testing::base_scene();
  s.motion = LinearMotion{25.0, 2.0, std::numbers::pi / 4.0};
  auto ps = validate(s);
  EXPECT_TRUE(has(ps, "/motion/amplitude_m", "half the deck length")) << dump(ps);
  EXPECT_TRUE(has(ps, "/motion", "throw number 3")) << dump(ps);
  // Throw number alone: 5 mm at 100 Hz, beta = 90 deg: Gamma = 0.005 (2 pi 100)^2 / 9.81 = 201.
  s.motion = LinearMotion{100.0, 5e-3, std::numbers::pi / 2.0};
  ps = validate(s);
  ASSERT_EQ(ps.size(), 1u) << dump(ps);
  EXPECT_TRUE(has(ps, "/motion", "throw number 201.2")) << dump(ps);
  // G1-like drive (2 mm, 25 Hz, 45 deg: Gamma = 3.6) and a strong one (Gamma = 50) are accepted.
  s.motion = LinearMotion{25.0, 2e-3, std::numbers::pi / 4.0};
  EXPECT_TRUE(validate(s).empty()) << dump(validate(s));
  s.motion = CircularMotion{50.0, 4.97e-3};  // r (2 pi f)^2 / g = 50.0
  EXPECT_TRUE(validate(s).empty()) << dump(validate(s));
  s.motion = EllipticalMotion{25.0, 0.02, 0.035, 0.0};  // minor axis normal: 35 mm >= 30 mm = L / 2
  EXPECT_TRUE(has(validate(s), "/motion/minor_amplitude_m", "half the deck length")) << dump(validate(s));
  // Without gravity there is no throw number to judge.
  s.motion = LinearMotion{100.0, 5e-3, std::numbers::pi / 2.0};
  s.gravity_m_s2 = 0.0;
  EXPECT_TRUE(validate(s).empty()) << dump(validate(s));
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
