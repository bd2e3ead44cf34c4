// A sphere striking a vibrating deck feels the deck where the prescribed motion puts it at the time
// of each force evaluation: X(t) = A sin(w t) along the stroke, V(t) = A w cos(w t)
// (docs/edge-passage.md). On the flat top face the linear law then gives, at step n,
//   F_n = k_n delta_n + gamma_n (V_z(t_n) - v_z),   delta_n = r - (z_n - X_z(t_n)),
// with the sphere's half-step velocity v_z = (z_n - z_{n-1}) / dt (velocity Verlet with half-step
// velocities in the damping term, as the G1 reference) and gamma_n = 2 zeta sqrt(k_n m),
// zeta = -ln e / sqrt(pi^2 + ln^2 e). The force is recovered from the positions alone,
//   F_n = m ((z_{n+1} - 2 z_n + z_{n-1}) / dt^2 + g),
// so the check covers the deck's position, its velocity and the timing of both within the step.
// A deck whose position were integrated from its velocity (X_n = sum V(t_j) dt, as a mesh moved by
// increments) would sit lower by (A_z w dt / 2)(1 - cos w t): the second check shows that this test
// tells the two apart by orders of magnitude.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "tests/verification/contact_rig.h"

namespace sievebench::solver {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kD = 4.5e-3, kR = 0.5 * kD;  // G1's near-size sphere
constexpr double kF = 25.0, kA = 2.0e-3, kAngle = 0.25 * kPi, kW = 2.0 * kPi * kF;
constexpr double kG = 9.81, kE = 0.5, kK = 1.0e4;

struct Residuals {
  double max_force_n = 0.0;        // largest contact force of the impact
  double max_exact_n = 0.0;        // largest |F - law| with the exact deck position
  double max_incremental_n = 0.0;  // the same with a velocity-integrated deck position
  int contact_steps = 0;
};

// Drops the sphere from rest with its lowest point `gap_m` above the deck at rest; the deck starts
// moving at t = 0. Steps until the first contact has ended.
Residuals impact(double gap_m) {
  Scene s = testing::blank_deck_scene(kE, 0.0, kG);  // frictionless: the normal force alone
  s.particles.classes[0].diameter_m = kD;
  s.motion = LinearMotion{kF, kA, kAngle};
  testing::set_time_step(s, 1.0 / 20.0);
  testing::use_packing(s, {{1, 0, kD, 0.1, 0.1, kR + gap_m}});
  Engine e(s, initial_particles(s));
  e.set_deck_moving(true, 0.0);
  e.prepare();
  const double dt = e.dt();
  const double m = s.particles.density_kg_m3 * kPi * kD * kD * kD / 6.0;
  const double zeta = -std::log(kE) / std::sqrt(kPi * kPi + std::log(kE) * std::log(kE));
  const double gamma = 2.0 * zeta * std::sqrt(kK * m);
  const double az = kA * std::sin(kAngle);  // vertical amplitude of the stroke

  std::vector<double> z{e.state().x[0].z()}, t{e.time()};
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    e.step();
    z.push_back(e.state().x[0].z());
    t.push_back(e.time());
    const double delta = kR - (z.back() - az * std::sin(kW * t.back()));
    if (delta > 0.0) touched = true;
    if (touched && delta < -1.0e-5) break;  // well clear of the deck again
  }
  Residuals out;
  for (std::size_t n = 1; n + 1 < z.size(); ++n) {
    const double xz = az * std::sin(kW * t[n]), vz_deck = az * kW * std::cos(kW * t[n]);
    const double v_half = (z[n] - z[n - 1]) / dt;
    const double f = m * ((z[n + 1] - 2.0 * z[n] + z[n - 1]) / (dt * dt) + kG);
    const double delta = kR - (z[n] - xz);
    if (delta <= 0.0) continue;
    ++out.contact_steps;
    const double law = kK * delta + gamma * (vz_deck - v_half);
    const double x_incremental = xz + 0.5 * az * kW * dt * (std::cos(kW * t[n]) - 1.0);
    const double law_incremental = kK * (kR - (z[n] - x_incremental)) + gamma * (vz_deck - v_half);
    out.max_force_n = std::max(out.max_force_n, std::fabs(f));
    out.max_exact_n = std::max(out.max_exact_n, std::fabs(f - law));
    out.max_incremental_n = std::max(out.max_incremental_n, std::fabs(f - law_incremental));
  }
  return out;
}

// Gaps: 1.0 mm meets the deck rising at 0.17 m/s (phase 0.69 rad), 1.9 mm near its top (phase
// ~1.57 rad, deck at rest, the largest position error of an incremental deck).
class VerificationMovingDeckContact : public ::testing::TestWithParam<double> {};

TEST_P(VerificationMovingDeckContact, ForceFollowsTheLawWithTheExactDeckPosition) {
  const Residuals r = impact(GetParam());
  // A linear contact lasts t_c = 20 steps here; fewer would mean the impact was missed.
  ASSERT_GE(r.contact_steps, 15);
  ASSERT_GT(r.max_force_n, 0.01);  // a real impact (~0.1 N at 0.2 m/s)
  // Round-off of the recovered force: positions ~3e-3 m carry ~5e-19 m, the second difference
  // divided by dt^2 ~ 4.6e-11 s^2 gives ~5e-8 m/s^2, i.e. ~6e-12 N; 1e-9 of the peak force is far
  // above that and four orders below the incremental deck's deviation.
  EXPECT_LT(r.max_exact_n, 1.0e-9 * r.max_force_n);
  // The incremental deck differs by k (A_z w dt / 2)(1 - cos w t): ~1 % of the peak force at the
  // 1 mm gap and ~8 % near the top at G1's step, more at this rig's longer step; 0.3 % is the floor.
  EXPECT_GT(r.max_incremental_n, 3.0e-3 * r.max_force_n);
}

INSTANTIATE_TEST_SUITE_P(Gaps, VerificationMovingDeckContact, ::testing::Values(1.0e-3, 1.9e-3));

}  // namespace
}  // namespace sievebench::solver
