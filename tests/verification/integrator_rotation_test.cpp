// Torque-free rotation of an asymmetric rigid clump (I1 < I2 < I3) for every integration scheme
// (docs/screening-models.md §4.5, §6.1.8): kinetic energy and world angular momentum over 100 rotation
// periods, and the intermediate-axis instability. Gravity off, the body far from every wall, so
// the only error is the scheme's rotational treatment (stated in each scheme's header).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/verification/clump_rig.h"
#include "tests/verification/integrator_typed.h"

namespace sievebench::solver {
namespace {

UserClumpShape asymmetric() {
  return {{{2.0, 0.0, 0.0, 1.0}, {-2.0, 0.0, 0.0, 1.0}, {0.0, 1.0, 0.0, 0.8}, {0.0, -1.0, 0.0, 0.8}}};
}

// One asymmetric clump at |w| = 50 rad/s with |w| dt = w_dt (clump_rig.h).
Engine spinning(IntegratorKind kind, const Vec3& w_body, double w_dt, double* period_s) {
  return testing::spinning_clump(asymmetric(), kind, w_body, w_dt, period_s);
}

struct Conservation {
  double worst_energy = 0.0;  // max |E/E0 - 1| over the run
  double momentum = 0.0;      // |L_end - L0| / |L0|
};

Conservation spin_100_periods(IntegratorKind kind, double w_dt) {
  double period = 0.0;
  Engine e = spinning(kind, Vec3(0.6, 0.5, 0.62), w_dt, &period);
  const auto& b = e.bodies();
  const double ke0 = e.kinetic_energy();
  const Vec3 l0 = b.L[0];
  Conservation c;
  const int steps = static_cast<int>(100.0 * period / e.dt());
  for (int k = 0; k < steps; ++k) {
    e.step();
    c.worst_energy = std::max(c.worst_energy, std::abs(e.kinetic_energy() / ke0 - 1.0));
  }
  // L from the state's angular velocity and orientation, independent of the stored L.
  const Vec3 l = b.q[0] * b.inertia[0].cwiseProduct(b.q[0].conjugate() * b.omega[0]);
  c.momentum = (l - l0).norm() / l0.norm();
  EXPECT_FALSE(e.instability());
  return c;
}

// Per scheme, at |w| dt = 0.002 over 100 periods (31 400 steps), and the ratio when dt is halved:
// energy_bound, momentum_bound two-sided around 0; halving_min/max bound E(dt)/E(dt/2) (the order).
//   Free-rotation splitting (velocity Verlet, symplectic Euler and the Verlet variants share it):
//   bounded O((w dt)^2) energy error (measured 3.5e-8, halving ratio 4.0), L unchanged by every
//   sub-step (round-off, 1e-12).
//   Forward Euler: L += dt T is exact without torque (1e-12), but the explicit orientation update
//   turns about the start-of-step axis: energy grows (measured +0.92 at 0.002, +0.21 at 0.001).
//   Gear (q, w_b): started with zero higher derivatives, an O(dt^2) start-up error (measured
//   2.6e-7 in energy, 1.6e-7 in L, halving ratio 4.0), then no visible drift.
struct Expectation {
  double energy_bound, momentum_bound, halving_min, halving_max;
};
template <class S>
constexpr Expectation kExpect{};
template <>
constexpr Expectation kExpect<VelocityVerlet>{1e-6, 1e-12, 3.0, 5.5};
template <>
constexpr Expectation kExpect<ForwardEuler>{1.5, 1e-12, 2.0, 8.0};
template <>
constexpr Expectation kExpect<SymplecticEuler>{1e-6, 1e-12, 3.0, 5.5};
template <>
constexpr Expectation kExpect<VerletCorrected>{1e-6, 1e-12, 3.0, 5.5};
template <>
constexpr Expectation kExpect<VerletExtrapolated>{1e-6, 1e-12, 3.0, 5.5};
template <>
constexpr Expectation kExpect<Gear5>{1e-6, 1e-6, 3.0, 5.5};

template <class S>
class VerificationIntegratorRotation : public ::testing::Test {};
TYPED_TEST_SUITE(VerificationIntegratorRotation, testing::Schemes, testing::SchemeName);

TYPED_TEST(VerificationIntegratorRotation, TorqueFreeEnergyAndAngularMomentum) {
  constexpr Expectation x = kExpect<TypeParam>;
  static_assert(x.energy_bound > 0.0, "state the rotational behaviour of every scheme in kExpect");
  const Conservation c = spin_100_periods(testing::kind_of<TypeParam>(), 0.002);
  const Conservation half = spin_100_periods(testing::kind_of<TypeParam>(), 0.001);
  EXPECT_NEAR(c.worst_energy, 0.0, x.energy_bound);
  EXPECT_NEAR(c.momentum, 0.0, x.momentum_bound);
  const double ratio = c.worst_energy / half.worst_energy;
  EXPECT_GT(ratio, x.halving_min);
  EXPECT_LT(ratio, x.halving_max);
}

// Spin about principal axis k with a 1e-3 perturbation on the others, 40 periods at |w| dt = 0.002:
// about the smallest and the largest axis the body component along k stays >= 0.99 |w|; about the
// intermediate axis it reverses (below -0.9 |w|; the tennis-racket flip). Every scheme must show the
// physics, including forward Euler (its energy gain over 40 periods is ~0.4, not enough to leave
// the stable axes).
TYPED_TEST(VerificationIntegratorRotation, IntermediateAxisIsUnstable) {
  auto min_axial_fraction = [](int axis) {
    Vec3 w = Vec3::Constant(1e-3);
    w[axis] = 1.0;
    double period = 0.0;
    Engine e = spinning(testing::kind_of<TypeParam>(), w, 0.002, &period);
    double lowest = 1.0;
    const int steps = static_cast<int>(40.0 * period / e.dt());
    for (int k = 0; k < steps; ++k) {
      e.step();
      const Vec3 wb = testing::body_omega(e, 0);
      lowest = std::min(lowest, wb[axis] / wb.norm());
    }
    return lowest;
  };
  EXPECT_GT(min_axial_fraction(0), 0.99);
  EXPECT_GT(min_axial_fraction(2), 0.99);
  EXPECT_LT(min_axial_fraction(1), -0.9);
}

}  // namespace
}  // namespace sievebench::solver
