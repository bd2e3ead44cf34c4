// Torque-free rigid clumps (docs/screening-models.md §4.5, §6.1.8): energy and angular momentum of an
// asymmetric body over many rotation periods, the symmetric top's precession rate and the exact
// motion of symmetric and spherical tops (velocity Verlet). Gravity off, the body far from every wall.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/verification/clump_rig.h"

namespace sievebench::solver {
namespace {

// Asymmetric user clump: four disjoint members (exact mass properties), I1 < I2 < I3.
UserClumpShape asymmetric() {
  return {{{2.0, 0.0, 0.0, 1.0}, {-2.0, 0.0, 0.0, 1.0}, {0.0, 1.0, 0.0, 0.8}, {0.0, -1.0, 0.0, 0.8}}};
}

// Symmetric top: a dumbbell-like rod of three members on x (I1 < I2 = I3).
UserClumpShape top() { return {{{-1.0, 0.0, 0.0, 0.5}, {0.0, 0.0, 0.0, 0.5}, {1.0, 0.0, 0.0, 0.5}}}; }

// One clump, velocity Verlet, |w| = 50 rad/s, |w| dt = 0.002 rad (clump_rig.h).
Engine spinning(const ShapeSpec& shape, const Vec3& w_body, double* period_s) {
  return testing::spinning_clump(shape, IntegratorKind::velocity_verlet, w_body, 0.002, period_s);
}

// Asymmetric body spinning about a generic axis: over 100 rotation periods (~31 400 steps) the
// kinetic energy stays within 1e-5 relative of its start (the splitting's error is O((w dt)^2) =
// O(4e-6) and bounded, no drift: the last-period mean equals the first-period mean within 2e-6),
// and the world angular momentum is conserved exactly up to round-off (1e-12 relative; the
// free-rotation sub-steps leave it unchanged by construction, and no torque acts).
TEST(VerificationRigidBody, TorqueFreeConservesEnergyAndAngularMomentum) {
  double period = 0.0;
  Engine e = spinning(asymmetric(), Vec3(0.6, 0.5, 0.62), &period);
  const auto& b = e.bodies();
  ASSERT_LT(b.inertia[0][0], b.inertia[0][1]);
  ASSERT_LT(b.inertia[0][1], b.inertia[0][2]);
  const double ke0 = e.kinetic_energy();
  const Vec3 l0 = b.L[0];
  const int steps = static_cast<int>(100.0 * period / e.dt());
  const int per = static_cast<int>(period / e.dt());
  double worst = 0.0, first = 0.0, last = 0.0;
  for (int k = 0; k < steps; ++k) {
    e.step();
    const double rel = e.kinetic_energy() / ke0 - 1.0;
    worst = std::max(worst, std::abs(rel));
    if (k < per) first += rel / per;
    if (k >= steps - per) last += rel / per;
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_NEAR(last, first, 2e-6);
  EXPECT_NEAR((b.L[0] - l0).norm() / l0.norm(), 0.0, 1e-12);
  // L from the state's own angular velocity and orientation (independent of the stored L).
  const Vec3 l_from_w = b.q[0] * b.inertia[0].cwiseProduct(b.q[0].conjugate() * b.omega[0]);
  EXPECT_NEAR((l_from_w - l0).norm() / l0.norm(), 0.0, 1e-12);
  EXPECT_FALSE(e.instability());
}

// Symmetric top (I1 < I2 = I3), w_b = (w1, w_perp, 0): Euler's equations give a precession of the
// transverse body component about axis 1 at Omega = (I2 - I1)/I2 * w1 (body frame). After a time T
// the transverse component has turned by Omega T; tolerance 1e-3 rad after ~2 rad of turning
// (O((w dt)^2) phase error per unit angle).
TEST(VerificationRigidBody, SymmetricTopPrecessesAtEulerRate) {
  double period = 0.0;
  Engine e = spinning(top(), Vec3(0.8, 0.6, 0.0), &period);
  const auto& b = e.bodies();
  const double i1 = b.inertia[0][0], i2 = b.inertia[0][1];
  ASSERT_NEAR(b.inertia[0][1], b.inertia[0][2], 1e-9 * i2);
  const Vec3 w0 = testing::body_omega(e, 0);
  const double omega_p = (i2 - i1) / i2 * w0.x();
  const double t_end = 2.0 / std::abs(omega_p);
  const int steps = static_cast<int>(t_end / e.dt());
  for (int k = 0; k < steps; ++k) e.step();
  const Vec3 w1 = testing::body_omega(e, 0);
  const double turned = std::atan2(w0.y() * w1.z() - w0.z() * w1.y(), w0.y() * w1.y() + w0.z() * w1.z());
  // Sense: in the body frame the transverse part turns by -Omega about axis 1 (w' = w x (I-1 ...)).
  EXPECT_NEAR(std::abs(turned), std::abs(omega_p) * steps * e.dt(), 1e-3);
  // w1 is conserved by Euler's equations for a symmetric top; the exact top flow keeps it to
  // round-off (the splitting would keep it to O((w dt)^2) = 4e-6 relative; bound kept at that).
  EXPECT_NEAR(w1.x(), w0.x(), 4e-6 * w0.norm());
}

// Symmetric (rod: prolate) and spherical (tetrahedron) tops through the engine over 100 rotation
// periods (~31 400 steps): classified as such, kinetic energy and world L conserved to round-off
// (1e-12 relative; the exact flow has no splitting error, only ~1e-16 per step), and the
// orientation is the closed-form motion Q(t) = R_L(|L| t / I_p) Q0 R_u((1/I_u - 1/I_p) pi_u t) to
// 1e-9 rad (round-off of 31 400 quaternion products and of the renormalisation).
void expect_exact_top(const ShapeSpec& shape, RotorSymmetry symmetry) {
  double period = 0.0;
  Engine e = spinning(shape, Vec3(0.6, 0.5, 0.62), &period);
  const auto& b = e.bodies();
  ASSERT_EQ(b.rotor[0], symmetry);
  const double ke0 = e.kinetic_energy();
  const Vec3 l0 = b.L[0];
  const Eigen::Quaterniond q0 = b.q[0];
  const int steps = static_cast<int>(100.0 * period / e.dt());
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    e.step();
    worst = std::max(worst, std::abs(e.kinetic_energy() / ke0 - 1.0));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR((b.L[0] - l0).norm() / l0.norm(), 0.0, 1e-12);
  const Vec3 s = b.inv_inertia[0];
  const int u = symmetry == RotorSymmetry::oblate ? 2 : 0, pair = u == 0 ? 1 : 0;
  const double t = steps * e.dt(), pi_u = (q0 * Vec3::Unit(u)).dot(l0);
  const Eigen::Quaterniond world(Eigen::AngleAxisd(s[pair] * l0.norm() * t, l0.normalized()));
  const Eigen::Quaterniond body(Eigen::AngleAxisd((s[u] - s[pair]) * pi_u * t, Vec3::Unit(u)));
  EXPECT_NEAR(b.q[0].angularDistance(world * q0 * body), 0.0, 1e-9);
  EXPECT_FALSE(e.instability());
}

TEST(VerificationRigidBody, SymmetricTopMovesExactly) { expect_exact_top(top(), RotorSymmetry::prolate); }

TEST(VerificationRigidBody, SphericalTopMovesExactly) {
  expect_exact_top(TetrahedronShape{}, RotorSymmetry::spherical);
}

// The intermediate-axis instability (and stability about the other two axes) is verified for every
// scheme, velocity Verlet included, in integrator_rotation_test.cpp.

}  // namespace
}  // namespace sievebench::solver
