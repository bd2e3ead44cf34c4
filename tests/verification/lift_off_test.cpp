// Throw number: a particle riding a sinusoidally vibrating deck first lifts off at the phase
// sin(w t0) = 1/Gamma after the deck's upward zero crossing, Gamma = A w^2 / g
// (docs/screening-models.md §6.1.9).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/verification/contact_rig.h"

namespace sievebench::solver {
namespace {

constexpr double kR = 1.5e-3;
constexpr double kF = 25.0;
constexpr double kW = 2.0 * std::numbers::pi * kF;

// Returns the deck phase w t at which the contact first ends, or a negative value if it never
// does within `periods`.
double lift_off_phase(double gamma, double periods) {
  Scene s = testing::blank_deck_scene(0.5, 0.5, 9.81);
  const double amplitude = gamma * 9.81 / (kW * kW);
  s.motion = LinearMotion{kF, amplitude, 0.5 * std::numbers::pi};  // vertical stroke
  testing::set_time_step(s, 1.0 / 20.0);
  const double m = 2500.0 * std::numbers::pi * std::pow(2 * kR, 3) / 6.0;
  testing::use_packing(s, {{1, 0, 2 * kR, 0.0, 0.0, kR - m * 9.81 / 1.0e4}});  // static overlap
  Engine e(s, initial_particles(s));
  e.set_deck_moving(true, 0.0);
  e.state().v[0] = Vec3(0.0, 0.0, amplitude * kW);  // riding with the deck (V(0) = A w, X(0) = 0)
  e.prepare();
  const int n = static_cast<int>(periods / kF / e.dt());
  for (int k = 0; k < n; ++k) {
    e.step();
    if (!e.state().on_deck[0]) return kW * e.time();
  }
  return -1.0;
}

// The contact ends when the spring has unloaded, which lags the rigid-body lift-off by about the
// spring's response time (~1/w0 = 6e-5 s at k = 1e4 N/m, m = 3.5e-5 kg, plus the damping lag
// 2 zeta/w0): w * 1e-4 s = 0.016 rad. Tolerance 0.03 rad.
TEST(VerificationLiftOff, PhaseFromThrowNumber) {
  for (const double gamma : {1.5, 2.0, 3.0, 5.0}) {
    const double phase = lift_off_phase(gamma, 1.0);
    EXPECT_NEAR(phase, std::asin(1.0 / gamma), 0.03) << "Gamma = " << gamma;
  }
}

// Below Gamma = 1 the particle never leaves the deck.
TEST(VerificationLiftOff, NoLiftOffBelowGammaOne) { EXPECT_LT(lift_off_phase(0.8, 3.0), 0.0); }

}  // namespace
}  // namespace sievebench::solver
