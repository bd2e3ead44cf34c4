// Free fall: velocity Verlet integrates constant acceleration exactly (docs/screening-models.md §6.1.6).
#include <gtest/gtest.h>

#include "tests/verification/contact_rig.h"

namespace sievebench::solver {
namespace {

// z(t) = z0 - g t^2/2, v(t) = -g t after n steps of size dt (t = n dt). The scheme is exact, so the
// only error is rounding: ~n eps |z0| = 3000 * 1.1e-16 * 0.05 m ~ 2e-14 m on z, ~n eps |v| on v.
// Tolerances: 1e-12 m on z (vs a drop of 2 mm) and 1e-12 relative on v.
TEST(VerificationFreeFall, VelocityVerletIsExactForConstantGravity) {
  Scene s = testing::blank_deck_scene(0.5, 0.5, 9.81);
  testing::use_packing(s, {{1, 0, 3e-3, 0.01, -0.02, 0.05}});
  Engine e(s, initial_particles(s));
  e.prepare();
  const int n = 3000;
  for (int k = 0; k < n; ++k) e.step();
  const double t = n * e.dt();
  EXPECT_NEAR(e.state().x[0].z(), 0.05 - 0.5 * 9.81 * t * t, 1e-12);
  EXPECT_NEAR(e.state().v[0].z() / (-9.81 * t), 1.0, 1e-12);
  EXPECT_EQ(e.state().x[0].x(), 0.01);
  EXPECT_EQ(e.state().v[0].x(), 0.0);
  EXPECT_EQ(e.state().omega[0], Vec3::Zero());
}

// Inclined deck frame: gravity (g sin a, 0, -g cos a) in deck coordinates, |g| unchanged.
TEST(VerificationFreeFall, GravityRotatedIntoTiltedDeckFrame) {
  Scene s = testing::blank_deck_scene(0.5, 0.5, 9.81);
  s.deck.inclination_rad = 0.3;
  testing::use_packing(s, {{1, 0, 3e-3, 0.0, 0.0, 0.05}});
  Engine e(s, initial_particles(s));
  EXPECT_NEAR(e.gravity().x(), 9.81 * std::sin(0.3), 1e-15);
  EXPECT_NEAR(e.gravity().z(), -9.81 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(e.gravity().norm(), 9.81, 1e-14);
}

}  // namespace
}  // namespace sievebench::solver
