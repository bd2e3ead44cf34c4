// Prescribed deck kinematics: closed forms, derivatives, extreme values.
#include "solver/deck/deck_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace sievebench::solver {
namespace {

const DeckMotion kMotions[] = {
    LinearMotion{25.0, 2.0e-3, std::numbers::pi / 4.0},
    CircularMotion{20.0, 1.5e-3},
    EllipticalMotion{15.0, 3.0e-3, 1.0e-3, 0.6},
};

TEST(SolverDeckMotion, StartsAtRestPosition) {
  for (const auto& m : kMotions) EXPECT_LT(kinematics(m, 0.0).displacement.norm(), 1e-18);
}

// Central differences of X and V (h = 1e-6 s, truncation error ~ h^2 w^2 |V| ~ 1e-8 relative):
// the closed-form velocity and acceleration are the derivatives.
TEST(SolverDeckMotion, VelocityAndAccelerationAreDerivatives) {
  const double h = 1e-6;
  for (const auto& m : kMotions) {
    for (const double t : {0.0123, 0.031, 0.2}) {
      const auto k = kinematics(m, t);
      const Vec3 v_num = (kinematics(m, t + h).displacement - kinematics(m, t - h).displacement) / (2 * h);
      const Vec3 a_num = (kinematics(m, t + h).velocity - kinematics(m, t - h).velocity) / (2 * h);
      EXPECT_LT((v_num - k.velocity).norm(), 1e-6 * peak_deck_speed(m));
      EXPECT_LT((a_num - k.acceleration).norm(), 1e-6 * peak_deck_acceleration(m));
    }
  }
}

// G1: |A| = 2 mm at 45 deg, 25 Hz: peak speed 0.314 m/s, 5.03 g, lowest point -1.414 mm, so
// z_pass = -1 mm - 1.414 mm = -2.414 mm (docs/G1.md).
TEST(SolverDeckMotion, G1Extremes) {
  const DeckMotion m = LinearMotion{25.0, 2.0e-3, std::numbers::pi / 4.0};
  EXPECT_NEAR(peak_deck_speed(m), 0.314159, 1e-6);
  EXPECT_NEAR(peak_deck_acceleration(m) / 9.81, 5.03, 0.005);
  EXPECT_NEAR(-1.0e-3 + lowest_underside_offset(m), -2.41421e-3, 1e-8);
  EXPECT_NEAR(kinematics(m, 0.0).velocity.norm(), 0.314159, 1e-6);  // starts at peak speed
}

// Lowest offset and peak speed against dense sampling of one period (sampling error of the minimum
// ~ A (pi/n)^2 / 2 with n = 20000 samples: < 1e-10 m).
TEST(SolverDeckMotion, ExtremesMatchSampling) {
  for (const auto& m : kMotions) {
    const double period = 1.0 / frequency_hz(m);
    double z_min = 0.0, v_max = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const auto s = kinematics(m, period * k / 20000.0);
      z_min = std::min(z_min, s.displacement.z());
      v_max = std::max(v_max, s.velocity.norm());
    }
    EXPECT_NEAR(lowest_underside_offset(m), z_min, 1e-10);
    EXPECT_NEAR(peak_deck_speed(m), v_max, 1e-6 * v_max);
  }
}

}  // namespace
}  // namespace sievebench::solver
