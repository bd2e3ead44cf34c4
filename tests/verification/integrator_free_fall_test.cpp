// Free fall under constant gravity for every integration scheme against the scheme's exact discrete
// solution (docs/screening-models.md §6.1.6). From rest at z_0, after n steps (t = n dt) every scheme here
// gives v_n = -g t exactly (the velocity update is a sum of n equal kicks) and
//   z_n = z_0 - g t^2/2 + c g t dt
// with c = 0 for velocity Verlet and its corrected variants (exact for constant acceleration) and for
// Gear (the predictor's Taylor polynomial carries the parabola, the corrector sees Delta = 0),
// c = +1/2 for forward Euler (x uses v_n before the kick: z_n = z_0 - g dt^2 n(n-1)/2) and
// c = -1/2 for symplectic Euler (x uses v_{n+1}: z_n = z_0 - g dt^2 n(n+1)/2).
#include <gtest/gtest.h>

#include "tests/verification/contact_rig.h"
#include "tests/verification/integrator_typed.h"

namespace sievebench::solver {
namespace {

template <class S>
constexpr double kPositionLag = 0.0;
template <>
constexpr double kPositionLag<ForwardEuler> = 0.5;
template <>
constexpr double kPositionLag<SymplecticEuler> = -0.5;

template <class S>
class VerificationIntegratorFreeFall : public ::testing::Test {};
TYPED_TEST_SUITE(VerificationIntegratorFreeFall, testing::Schemes, testing::SchemeName);

// Tolerance: rounding only, ~n eps |z0| = 3000 * 1.1e-16 * 0.05 m ~ 2e-14 m: 1e-12 m on z (against a
// drop of 2 mm and a scheme offset g t dt/2 ~ 1e-7 m, so the offset term is resolved 1e5 times
// over), 1e-12 relative on v. Horizontal motion and spin stay exactly zero.
TYPED_TEST(VerificationIntegratorFreeFall, MatchesTheSchemesDiscreteSolution) {
  Scene s = testing::blank_deck_scene(0.5, 0.5, 9.81);
  s.run.integrator = testing::kind_of<TypeParam>();
  testing::use_packing(s, {{1, 0, 3e-3, 0.01, -0.02, 0.05}});
  Engine e(s, initial_particles(s));
  e.prepare();
  const int n = 3000;
  for (int k = 0; k < n; ++k) e.step();
  const double t = n * e.dt(), g = 9.81;
  const double expected_z = 0.05 - 0.5 * g * t * t + kPositionLag<TypeParam> * g * t * e.dt();
  EXPECT_NEAR(e.state().x[0].z(), expected_z, 1e-12);
  EXPECT_NEAR(e.state().v[0].z() / (-g * t), 1.0, 1e-12);
  EXPECT_EQ(e.state().x[0].x(), 0.01);
  EXPECT_EQ(e.state().v[0].x(), 0.0);
  EXPECT_EQ(e.state().omega[0], Vec3::Zero());
  EXPECT_FALSE(e.instability());
}

}  // namespace
}  // namespace sievebench::solver
