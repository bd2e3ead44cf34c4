// Coulomb spring friction and torque: sliding deceleration, sliding -> rolling at 5/7 v0, oblique
// impacts (docs/screening-models.md §6.1.4, §6.2).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/verification/contact_rig.h"

namespace sievebench::solver {
namespace {

constexpr double kR = 1.5e-3;
constexpr double kG = 9.81;
constexpr double kMu = 0.5;

// A sphere resting on the plane (at the law's static overlap under its weight) launched at v0 along
// x without spin; typed over the normal laws (contact_rig.h).
template <class Law>
struct Slider {
  Scene scene;
  Engine engine;
  explicit Slider(double v0)
      : scene(make_scene()), engine(scene, initial_particles(scene)) {
    engine.state().v[0] = Vec3(v0, 0.0, 0.0);
    engine.prepare();
  }
  static Scene make_scene() {
    Scene s = testing::blank_deck_scene(0.5, kMu, kG);
    testing::LawRig<Law>::apply(s);
    testing::set_time_step(s, 1.0 / 20.0);
    const double m = 2500.0 * std::numbers::pi * std::pow(2 * kR, 3) / 6.0;
    testing::use_packing(s, {{1, 0, 2 * kR, -0.4, 0.0, kR - testing::LawRig<Law>::static_overlap(s, m * kG, kR)}});
    return s;
  }
  void advance(double t) {
    const int n = static_cast<int>(std::llround(t / engine.dt()));
    for (int k = 0; k < n; ++k) engine.step();
  }
};

template <class Law>
class VerificationFriction : public ::testing::Test {};
TYPED_TEST_SUITE(VerificationFriction, testing::Laws, testing::LawName);

// While sliding, |F_t| = mu m g: v(t) = v0 - mu g t. The spring reaches the Coulomb limit within
// one step (linear: mu m g / k_t = 6e-8 m; Hertz, E = 1e7 Pa: 5e-7 m; both << v0 dt ~ 7e-6 m);
// normal-force fluctuations are < 1e-3 m g at rest overlap. Tolerance 0.5 % of the velocity change
// 0.147 m/s over 0.03 s.
TYPED_TEST(VerificationFriction, SlidingDeceleratesAtMuG) {
  const double v0 = 1.0;
  Slider<TypeParam> s(v0);
  s.advance(0.03);
  const double t = s.engine.time();
  EXPECT_NEAR(s.engine.state().v[0].x(), v0 - kMu * kG * t, 0.005 * kMu * kG * t);
}

// Rolling without slip is reached at t = 2 v0 / (7 mu g) with v = 5/7 v0 (solid sphere,
// I = 2/5 m r^2). After it the tangential spring rings with amplitude ~ mu g / w_t ~ 3e-4 m/s
// (linear, undamped; the Hertz-Mindlin spring is damped); averaged over 0.01 s this is negligible.
// Tolerance 0.3 % of 5/7 v0, and the rolling condition v = w r (lever r - delta/2) to 0.5 %.
TYPED_TEST(VerificationFriction, SlidingSphereRollsAtFiveSevenths) {
  const double v0 = 1.0;
  Slider<TypeParam> s(v0);
  s.advance(2.0 * v0 / (7.0 * kMu * kG) + 0.01);
  double v = 0.0, w = 0.0;
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    s.engine.step();
    v += s.engine.state().v[0].x() / n;
    w += s.engine.state().omega[0].y() / n;
  }
  EXPECT_NEAR(v, 5.0 / 7.0 * v0, 0.003 * 5.0 / 7.0 * v0);
  EXPECT_NEAR(w * kR, v, 0.005 * v);
}

// Oblique wall impacts at 1 m/s, no spin, gravity off, sweep of incidence angles from the normal:
// kinetic energy (translation + rotation) never grows (a known defect of some peer codes,
// docs/screening-models.md §4.6), e_n stays the normal restitution, and the energy ratio is close to the
// LIGGGHTS 3.8.0 values for the same scheme and step (§6.2): band +-0.03 around the peer value,
// which covers the peer's +-0.5 % onset wobble and our different contact-onset phase.
TEST(VerificationFrictionOblique, ObliqueImpactsNeverGainEnergy) {
  struct Case {
    double theta_deg, peer_ke_ratio;
  };
  const Case cases[] = {{10, -1}, {30, 0.399}, {45, 0.549}, {60, 0.617}, {76, 0.712}, {85, 0.873}, {89, -1}};
  for (const auto& c : cases) {
    Scene s = testing::blank_deck_scene(0.5, kMu, 0.0);
    testing::set_time_step(s, 1.0 / 20.0);
    testing::use_packing(s, {{1, 0, 2 * kR, 0.0, 0.0, kR + 0.05e-3}});
    Engine e(s, initial_particles(s));
    const double th = c.theta_deg * std::numbers::pi / 180.0;
    e.state().v[0] = Vec3(std::sin(th), 0.0, -std::cos(th));
    e.prepare();
    auto ke = [&] {
      const auto& p = e.state();
      return 0.5 * p.mass[0] * p.v[0].squaredNorm() + 0.5 / p.inv_inertia[0] * p.omega[0].squaredNorm();
    };
    const double ke0 = ke();
    bool touched = false;
    double ke_max = 0.0;
    for (int k = 0; k < 100000; ++k) {
      e.step();
      const bool on = e.state().x[0].z() < kR;
      touched |= on;
      ke_max = std::max(ke_max, ke());
      if (touched && !on) break;
    }
    const double ratio = ke() / ke0;
    EXPECT_LE(ratio, 1.0) << c.theta_deg;
    EXPECT_LE(ke_max, ke0 * (1.0 + 1e-9)) << c.theta_deg;
    EXPECT_NEAR(e.state().v[0].z() / std::cos(th), 0.5, 0.01) << c.theta_deg;
    if (c.peer_ke_ratio > 0) {
      EXPECT_NEAR(ratio, c.peer_ke_ratio, 0.03) << c.theta_deg;
    }
  }
}

}  // namespace
}  // namespace sievebench::solver
