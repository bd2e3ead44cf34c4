// Hertz-Mindlin law (solver/contact/hertz_law.h, docs/hertz-mindlin.md) against closed forms: contact
// time and maximum overlap of an elastic impact, the force-overlap exponent 3/2 (from how both scale
// with the impact speed), and the restitution of the damped law against its own curve (the damped
// Hertz ODE integrated independently, contact_rig.h) at every speed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "solver/contact/impact.h"
#include "tests/verification/contact_rig.h"

namespace sievebench::solver {
namespace {

constexpr double kR = 1.5e-3;  // 3 mm spheres, rho 2500
constexpr double kE = 1.0e7, kNu = 0.3;

Scene hertz_scene(double e) {
  Scene s = testing::blank_deck_scene(e, 0.5, 0.0);
  testing::LawRig<HertzMindlinParams>::apply(s);
  testing::set_time_step(s, 1.0 / 200.0);
  return s;
}

struct Pair {
  const char* text;
  double m_eff, r_eff;
};

double sphere_mass_3mm() { return 2500.0 * std::numbers::pi * std::pow(2 * kR, 3) / 6.0; }

const Pair kPairs[] = {{"fines:fines", 0.5 * sphere_mass_3mm(), 0.5 * kR}, {"fines:wall", sphere_mass_3mm(), kR}};

// Closed forms written out here (not the header's functions): E* = E / (2 (1 - nu^2)),
//   t_c = 2.8683 (m*^2 / (R* E*^2 v))^(1/5),  delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
// (The often quoted 2.87 is 2.8683 rounded.) At e = 1, dt <= t_c/160 (the step is t_c,min/200 of
// the 1 m/s or Rayleigh time, and t_c falls as v^(-1/5)): the scheme's O(dt/t_c) error and the
// sampling of the maximum (relative (pi dt / t_c)^2 / 2 < 2e-4) stay below 0.3 %: tolerance 0.5 %
// on both, 0.002 on e = 1.
TEST(VerificationHertz, ElasticImpactMatchesClosedForms) {
  const Scene s = hertz_scene(1.0);
  const double e_star = kE / (2.0 * (1.0 - kNu * kNu));
  for (const Pair& p : kPairs) {
    for (const double v : {0.1, 1.0, 3.0}) {
      SCOPED_TRACE(std::string(p.text) + " v = " + std::to_string(v));
      const ImpactOutcome o = simulate_impact(s, parse_impact_pair(s, p.text), v);
      const double tc = 2.8683 * std::pow(p.m_eff * p.m_eff / (p.r_eff * e_star * e_star * v), 0.2);
      const double dmax = std::pow(15.0 * p.m_eff * v * v / (16.0 * e_star * std::sqrt(p.r_eff)), 0.4);
      EXPECT_NEAR(o.contact_time_s / tc, 1.0, 0.005);
      EXPECT_NEAR(o.max_overlap_m / dmax, 1.0, 0.005);
      EXPECT_NEAR(o.restitution, 1.0, 0.002);
    }
  }
}

// F = K delta^n gives delta_max ~ v^(2/(n+1)) and t_c ~ v^((1-n)/(n+1)): from the slopes of the
// realised values over 0.1 .. 3 m/s, n = 2/slope_delta - 1 and n = (1 - s_t)/(1 + s_t). Each value
// is within 0.5 % (test above), so over ln(30) = 3.4 the slopes are within 0.003: n to +-0.02.
TEST(VerificationHertz, ForceOverlapExponentIsThreeHalves) {
  const Scene s = hertz_scene(1.0);
  for (const Pair& p : kPairs) {
    SCOPED_TRACE(p.text);
    const ImpactOutcome slow = simulate_impact(s, parse_impact_pair(s, p.text), 0.1);
    const ImpactOutcome fast = simulate_impact(s, parse_impact_pair(s, p.text), 3.0);
    const double lv = std::log(3.0 / 0.1);
    const double slope_delta = std::log(fast.max_overlap_m / slow.max_overlap_m) / lv;
    const double slope_t = std::log(fast.contact_time_s / slow.contact_time_s) / lv;
    EXPECT_NEAR(2.0 / slope_delta - 1.0, 1.5, 0.02);
    EXPECT_NEAR((1.0 - slope_t) / (1.0 + slope_t), 1.5, 0.02);
  }
}

// The Tsuji dashpot grows like delta^(1/4), so the realised restitution is one function of the
// input e at every speed; it is not e itself (docs/hertz-mindlin.md §3). The engine's e against
// that curve (RK4 reference, contact_rig.h) within 1 % + 0.002 (scheme error at t_c/200, as the
// linear suite), at 0.2 and 2 m/s; and the two speeds agree within 1.5 %.
TEST(VerificationHertz, RestitutionFollowsTheDampingCurveAtEverySpeed) {
  for (const double e : {0.2, 0.5, 0.8}) {
    const Scene s = hertz_scene(e);
    const MaterialTable mat = derive_material(s);
    for (const Pair& p : kPairs) {
      SCOPED_TRACE(std::string(p.text) + " e = " + std::to_string(e));
      const PairParams& pp = std::string(p.text).ends_with("wall") ? mat.pw(0) : mat.pp(0, 0);
      const auto& k = std::get<HertzCoefficients>(pp.law);
      double at[2];
      int i = 0;
      for (const double v : {0.2, 2.0}) {
        const ImpactOutcome o = simulate_impact(s, parse_impact_pair(s, p.text), v);
        const testing::ReferenceImpact ref = testing::hertz_reference_impact(k.e_star_pa, k.damping_factor, p.m_eff, p.r_eff, v);
        EXPECT_NEAR(o.restitution, ref.restitution, 0.01 * ref.restitution + 0.002) << "v = " << v;
        at[i++] = o.restitution;
      }
      EXPECT_NEAR(at[0] / at[1], 1.0, 0.015);
    }
  }
}

}  // namespace
}  // namespace sievebench::solver
