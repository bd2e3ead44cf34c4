// Mass properties of unions of spheres against analytic values (docs/screening-models.md §4.5).
#include "solver/shape/mass_properties.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace sievebench::solver {
namespace {

constexpr double kPi = std::numbers::pi;

// Single sphere: no overlap, so the result is the analytic one (error estimate 0): V = 4/3 pi r^3,
// centroid = centre, I/rho = 2/5 V r^2 on every axis. Round-off tolerance 1e-14 relative.
TEST(SolverMassProperties, SingleSphereIsExact) {
  const MassProperties mp = union_mass_properties({{Vec3(1.0, -2.0, 0.5), 0.7}});
  const double v = 4.0 / 3.0 * kPi * std::pow(0.7, 3);
  EXPECT_NEAR(mp.volume, v, 1e-14 * v);
  EXPECT_NEAR((mp.centroid - Vec3(1.0, -2.0, 0.5)).norm(), 0.0, 1e-14);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.principal_moments[k], 0.4 * v * 0.49, 1e-13 * v);
  EXPECT_EQ(mp.relative_error, 0.0);
  EXPECT_EQ(mp.grid, 0);
}

// Two equal touching spheres (radius r, mass m each; §4.5): axial (4/5) m r^2, transverse about the
// centre of mass (14/5) m r^2; touching is not overlapping, so exact to round-off.
TEST(SolverMassProperties, TouchingPairMatchesAnalyticInertia) {
  const double r = 0.5;
  const MassProperties mp = union_mass_properties({{Vec3(-r, 0, 0), r}, {Vec3(r, 0, 0), r}});
  const double m = 4.0 / 3.0 * kPi * r * r * r;  // per unit density
  EXPECT_NEAR(mp.volume, 2.0 * m, 1e-14);
  EXPECT_NEAR(mp.principal_moments[0], 0.8 * m * r * r, 1e-14);
  EXPECT_NEAR(mp.principal_moments[1], 2.8 * m * r * r, 1e-14);
  EXPECT_NEAR(mp.principal_moments[2], 2.8 * m * r * r, 1e-14);
  // The smallest moment's axis is the pair axis x.
  EXPECT_NEAR(std::abs(mp.principal_axes.col(0).x()), 1.0, 1e-12);
  EXPECT_NEAR(mp.principal_axes.determinant(), 1.0, 1e-12);
}

// Two disjoint spheres of different size: parallel-axis theorem, exact.
TEST(SolverMassProperties, DisjointSpheresParallelAxis) {
  const double r1 = 0.3, r2 = 0.6, d = 2.0;
  const MassProperties mp = union_mass_properties({{Vec3(0, 0, 0), r1}, {Vec3(0, 0, d), r2}});
  const double v1 = 4.0 / 3.0 * kPi * r1 * r1 * r1, v2 = 4.0 / 3.0 * kPi * r2 * r2 * r2;
  const double zc = v2 * d / (v1 + v2);
  EXPECT_NEAR(mp.centroid.z(), zc, 1e-14);
  const double transverse = 0.4 * v1 * r1 * r1 + 0.4 * v2 * r2 * r2 + v1 * zc * zc + v2 * (d - zc) * (d - zc);
  EXPECT_NEAR(mp.principal_moments[0], 0.4 * (v1 * r1 * r1 + v2 * r2 * r2), 1e-13);
  EXPECT_NEAR(mp.principal_moments[2], transverse, 1e-13);
}

// Union of two equal spheres radius r, centres at +-s/2 on z (s < 2r) is the solid of revolution
// with disc radius rho^2(z) = r^2 - (|z| - s/2)^2 for |z| <= s/2 + r. Reference values by composite
// Simpson quadrature of V = int pi rho^2, I_z = int pi rho^4 / 2, I_x = int (pi rho^4/4 + pi rho^2 z^2)
// (polynomials of degree <= 4 in z; 20000 panels: error < 1e-15 relative). The volume equals
// 2 V_sphere - V_lens with V_lens = 2 pi h^2 (3r - h)/3, h = r - s/2 (checked too).
struct Lens {
  double v, iz, ix;
};
Lens lens_reference(double r, double s) {
  const double top = 0.5 * s + r;
  const int n = 20000;
  const double h = top / n;
  Lens out{0, 0, 0};
  for (int k = 0; k <= n; ++k) {
    const double z = k * h;
    const double rho2 = std::max(0.0, r * r - (z - 0.5 * s) * (z - 0.5 * s));
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    out.v += w * kPi * rho2;
    out.iz += w * kPi * rho2 * rho2 / 2.0;
    out.ix += w * (kPi * rho2 * rho2 / 4.0 + kPi * rho2 * z * z);
  }
  const double f = 2.0 * h / 3.0;  // both halves
  return {out.v * f, out.iz * f, out.ix * f};
}

class SolverMassPropertiesLens : public ::testing::TestWithParam<double> {};

// Overlapping pair: the actual error must be within the STATED accuracy (relative_error, itself
// below the default target kMassTolerance = 1e-6), volume relative to the volume, moments relative
// to the trace of the inertia, centroid relative to the cube root of the volume.
TEST_P(SolverMassPropertiesLens, OverlapCountedOnce) {
  const double r = 0.5, s = GetParam();
  const MassProperties mp = union_mass_properties({{Vec3(0, 0, -0.5 * s), r}, {Vec3(0, 0, 0.5 * s), r}});
  const Lens ref = lens_reference(r, s);
  const double h = r - 0.5 * s;
  const double lens = 2.0 * kPi * h * h * (3.0 * r - h) / 3.0;
  EXPECT_NEAR(ref.v, 2.0 * 4.0 / 3.0 * kPi * r * r * r - lens, 1e-12);
  ASSERT_LT(mp.relative_error, kMassTolerance);
  const double tol = mp.relative_error + 1e-12;
  EXPECT_NEAR(mp.volume, ref.v, tol * ref.v);
  EXPECT_NEAR(mp.principal_moments[0], ref.iz, tol * (ref.iz + 2.0 * ref.ix));
  EXPECT_NEAR(mp.principal_moments[1], ref.ix, tol * (ref.iz + 2.0 * ref.ix));
  EXPECT_NEAR(mp.principal_moments[2], ref.ix, tol * (ref.iz + 2.0 * ref.ix));
  EXPECT_NEAR(mp.centroid.norm(), 0.0, tol * std::cbrt(ref.v));
  EXPECT_GT(mp.grid, 0);
}

INSTANTIATE_TEST_SUITE_P(CentreDistances, SolverMassPropertiesLens, ::testing::Values(0.1, 0.25, 0.5, 0.9));

}  // namespace
}  // namespace sievebench::solver
