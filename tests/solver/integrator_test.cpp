// The integrator registry (solver/integrate/integrator.h) and the engine's handling of scheme
// memory: names and kinds in step with the variant, validation of the scene field, and compaction of
// the per-particle state when a particle passes mid-run.
#include "solver/integrate/integrator.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"
#include "tests/verification/integrator_typed.h"

namespace sievebench::solver {
namespace {

TEST(SolverIntegrator, NamesAreUniqueAndRoundTrip) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kIntegratorCount; ++i) {
    const auto kind = static_cast<IntegratorKind>(i);
    const std::string name(integrator_name(kind));
    EXPECT_TRUE(names.insert(name).second) << name;
    EXPECT_EQ(integrator_from_name(name), kind);
    EXPECT_EQ(make_integrator(kind).index(), i);
    EXPECT_NE(integrator_name_list().find(name), std::string::npos);
  }
  EXPECT_FALSE(integrator_from_name("leapfrog").has_value());
  EXPECT_FALSE(integrator_from_name("").has_value());
  EXPECT_EQ(RunControl{}.integrator, IntegratorKind::velocity_verlet);
  EXPECT_EQ(integrator_name(IntegratorKind::velocity_verlet), "velocity_verlet");
}

TEST(SolverIntegrator, ValidateRejectsAnOutOfRangeKind) {
  Scene s = testing::base_scene();
  EXPECT_TRUE(validate(s).empty());
  s.run.integrator = static_cast<IntegratorKind>(kIntegratorCount);
  const auto problems = validate(s);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].pointer, "/run/integrator");
  EXPECT_NE(problems[0].message.find("gear5"), std::string::npos) << problems[0].message;
}

template <class S>
class SolverIntegratorCompaction : public ::testing::Test {};
TYPED_TEST_SUITE(SolverIntegratorCompaction, testing::Schemes, testing::SchemeName);

// A sphere bouncing on the bar crossing at the plate centre (in contact: Gear's higher derivatives
// and the Verlet variants' saved velocities are non-trivial) while another sphere, listed first,
// falls through a hole and is removed mid-run (index 1 -> 0 for the bouncing one). The bouncing
// sphere never interacts with the other, so its trajectory must be bitwise that of a run without
// it; a scheme whose memory were not compacted with the state would feed it the removed sphere's
// derivatives or half-step velocity.
TYPED_TEST(SolverIntegratorCompaction, RemovalKeepsTheSurvivorsStateAligned) {
  auto make = [](bool with_faller) {
    Scene s = testing::base_scene();
    s.run.integrator = testing::kind_of<TypeParam>();
    s.run.time_step = ContactTimeFraction{1.0 / 20};
    std::vector<PlacedParticle> placed;
    if (with_faller) placed.push_back({1, 0, 3e-3, 9e-3, 9e-3, 3e-3});
    placed.push_back({2, 0, 3e-3, 0.0, 0.0, 1.5e-3 + 0.01e-3});
    testing::use_packing(s, placed);
    return s;
  };
  const Scene both = make(true), alone = make(false);
  Engine a(both, initial_particles(both)), b(alone, initial_particles(alone));
  a.state().v[0] = Vec3(0.0, 0.0, -1.0);
  a.prepare();
  b.prepare();
  bool removed = false;
  for (int k = 0; k < 2000; ++k) {
    a.step();
    b.step();
    removed = removed || !a.removed_last_step().empty();
  }
  ASSERT_TRUE(removed);
  ASSERT_EQ(a.state().size(), 1);
  EXPECT_EQ(a.state().id[0], 2);
  EXPECT_EQ(a.state().x[0], b.state().x[0]);
  EXPECT_EQ(a.state().v[0], b.state().v[0]);
  EXPECT_EQ(a.state().omega[0], b.state().omega[0]);
  EXPECT_LT(b.state().x[0].z(), 1.5e-3);  // still resting on the bars (in contact) at the end
}

}  // namespace
}  // namespace sievebench::solver
