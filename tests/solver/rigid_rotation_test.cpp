// Free-rotation kernels (solver/integrate/rigid_rotation.h): the small-angle series, the exact flow
// of symmetric and spherical tops against the closed-form motion, and its agreement with the
// splitting used for asymmetric bodies.
#include "solver/integrate/rigid_rotation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sievebench::solver {
namespace {

// cos a and sin(a)/a against the library functions on both sides of both series thresholds
// (a = 0.005, 0.05) and beyond: the series truncation is below 1e-16, so agreement to 4e-16
// (a few ulp of a value near 1) is the round-off of either side.
TEST(SolverRigidRotation, CosSincSeriesMatchesLibrary) {
  for (const double a : {0.0, 1e-8, 1e-4, 0.0049, 0.0051, 0.02, 0.0499, 0.0501, 0.3, 1.7, 3.0}) {
    double c = 0.0, sinc = 0.0;
    cos_sinc_sq(a * a, c, sinc);
    EXPECT_NEAR(c, std::cos(a), 4e-16) << a;
    EXPECT_NEAR(sinc, a == 0.0 ? 1.0 : std::sin(a) / a, 4e-16) << a;
  }
}

// Closed-form torque-free motion of a top (rigid_rotation.h): Q(t) = R_L(s_p |L| t) Q0 R_u((s_u - s_p) pi_u t).
Eigen::Quaterniond closed_form(const Eigen::Quaterniond& q0, const Vec3& L, const Vec3& s, int u, double t) {
  const int pair = u == 0 ? 1 : 0;
  const double pi_u = (q0 * Vec3::Unit(u)).dot(L);
  const Eigen::Quaterniond world(Eigen::AngleAxisd(s[pair] * L.norm() * t, L.normalized()));
  const Eigen::Quaterniond body(Eigen::AngleAxisd((s[u] - s[pair]) * pi_u * t, Vec3::Unit(u)));
  return world * q0 * body;
}

// Orientation distance: the rotation angle of q1^-1 q2 [rad].
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b); }

struct TopCase {
  RotorSymmetry symmetry;
  Vec3 inv_inertia;
};

// N steps of the exact flow reproduce the closed form at t = N dt up to round-off: 1e-12 rad after
// 2000 steps (each step is a product of unit quaternions, error ~1e-16 per step, renormalised), at a
// large step (|w| dt = 0.05 and 0.5 rad: exact, so the step size does not matter).
TEST(SolverRigidRotation, TopFlowIsTheClosedFormMotion) {
  const Vec3 L(0.3, -0.7, 1.1);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.9, Vec3(1.0, 2.0, -0.5).normalized()));
  for (const TopCase& c : {TopCase{RotorSymmetry::prolate, Vec3(3.0, 1.0, 1.0)},
                           TopCase{RotorSymmetry::oblate, Vec3(1.0, 1.0, 0.4)},
                           TopCase{RotorSymmetry::spherical, Vec3(0.8, 0.8, 0.8)}}) {
    for (const double dt : {0.05 / (3.0 * L.norm()), 0.5 / (3.0 * L.norm())}) {
      Eigen::Quaterniond q = q0;
      const int steps = 2000;
      for (int n = 0; n < steps; ++n) {
        const Eigen::Matrix3d rot = q.toRotationMatrix();
        free_rotation(q, rot, L, c.inv_inertia, dt, c.symmetry);
      }
      const int u = c.symmetry == RotorSymmetry::oblate ? 2 : 0;
      EXPECT_NEAR(angle_between(q, closed_form(q0, L, c.inv_inertia, u, steps * dt)), 0.0, 1e-12)
          << rotor_name(c.symmetry) << " dt " << dt;
    }
  }
}

// top_omega equals the general R diag(s) R^T L for equal pair moments (relative round-off 1e-15).
TEST(SolverRigidRotation, TopOmegaIsTheGeneralFormula) {
  const Vec3 L(0.3, -0.7, 1.1);
  const Eigen::Matrix3d R = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Vec3(1.0, 2.0, -0.5).normalized())).toRotationMatrix();
  const Vec3 sp(3.0, 1.0, 1.0), so(1.0, 1.0, 0.4), ss(0.8, 0.8, 0.8);
  const auto general = [&](const Vec3& s) { return Vec3(R * s.cwiseProduct(R.transpose() * L)); };
  EXPECT_NEAR((top_omega<RotorSymmetry::prolate>(R, L, sp) - general(sp)).norm(), 0.0, 1e-15 * general(sp).norm());
  EXPECT_NEAR((top_omega<RotorSymmetry::oblate>(R, L, so) - general(so)).norm(), 0.0, 1e-15 * general(so).norm());
  EXPECT_NEAR((top_omega<RotorSymmetry::spherical>(R, L, ss) - general(ss)).norm(), 0.0, 1e-15 * general(ss).norm());
  const Vec3 sa(3.0, 1.5, 1.0);
  EXPECT_EQ(top_omega<RotorSymmetry::asymmetric>(R, L, sa), general(sa));
}

// For a symmetric top the splitting (valid for any body) and the exact flow agree to the splitting's
// local error O((|w| dt)^3): at |w| dt = 0.01 and 0.02 one step differs by < 1e-5 rad, and halving
// the step shrinks the difference by 8 (third order, band 6-10).
TEST(SolverRigidRotation, SplittingConvergesToTheExactTopFlow) {
  const Vec3 L(0.3, -0.7, 1.1), s(3.0, 1.0, 1.0);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.9, Vec3(1.0, 2.0, -0.5).normalized()));
  const double w = (q0.toRotationMatrix() * s.cwiseProduct(q0.toRotationMatrix().transpose() * L)).norm();
  double previous = 0.0;
  for (const double wdt : {0.02, 0.01}) {
    const double dt = wdt / w;
    Eigen::Quaterniond split = q0, exact = q0;
    free_rotation(split, q0.toRotationMatrix(), L, s, dt, RotorSymmetry::asymmetric);
    free_rotation(exact, q0.toRotationMatrix(), L, s, dt, RotorSymmetry::prolate);
    const double diff = angle_between(split, exact);
    EXPECT_LT(diff, 1e-5);
    EXPECT_GT(diff, 0.0);
    if (previous > 0.0) {
      EXPECT_GT(previous / diff, 6.0);
      EXPECT_LT(previous / diff, 10.0);
    }
    previous = diff;
  }
}

}  // namespace
}  // namespace sievebench::solver
