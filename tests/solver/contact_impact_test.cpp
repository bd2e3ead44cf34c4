// Single-contact experiment (solver/contact/impact.h) against analytic answers: the linear law's
// restitution and contact time, the sliding tangential restitution, the Hertz law's reference
// impact; pair names.
#include "solver/contact/impact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "solver/material.h"
#include "solver/time_step.h"
#include "tests/verification/contact_rig.h"

namespace sievebench::solver {
namespace {

Scene fine_step_scene(double mu) {
  Scene s = testing::blank_deck_scene(0.5, mu, 9.81);
  testing::set_time_step(s, 1.0 / 200.0);
  return s;
}

// Linear law at t_c/200: e = 0.5 within 1 % + 0.002 and t_c (material's, exact) within 1 % (the
// interpolated onset and end leave the scheme's O(dt/t_c) error, ~0.1-0.4 % at t_c/200).
TEST(SolverContactImpact, LinearLawGivesTheMaterialsRestitutionAndContactTime) {
  const Scene s = fine_step_scene(0.5);
  const MaterialTable mat = derive_material(s);
  for (const char* pair : {"fines:fines", "fines:wall"}) {
    SCOPED_TRACE(pair);
    const ImpactOutcome o = simulate_impact(s, parse_impact_pair(s, pair), 1.0);
    const double tc = std::string(pair).ends_with("wall") ? mat.pw(0).contact_time : mat.pp(0, 0).contact_time;
    EXPECT_NEAR(o.restitution, 0.5, 0.007);
    EXPECT_NEAR(o.contact_time_s / tc, 1.0, 0.01);
    EXPECT_FALSE(o.tangential_restitution.has_value());
    // Linear spring: delta_max ~ v sqrt(m*/k) exp(-zeta ...) < v sqrt(m*/k).
    const double m = std::string(pair).ends_with("wall") ? mat.pw(0).m_eff : mat.pp(0, 0).m_eff;
    EXPECT_GT(o.max_overlap_m, 0.5 * std::sqrt(m / 1.0e4));
    EXPECT_LT(o.max_overlap_m, std::sqrt(m / 1.0e4));
  }
}

// At the scene's own step (base scene: t_c/20, rounded to whole steps per output interval) the
// realised e carries the scheme's O(dt/t_c) error, which depends on the phase of the contact onset
// against the steps (G1.md: LIGGGHTS 0.494 / 0.480 at this step): band 0.45 .. 0.55 (10 % = twice
// dt/t_c).
TEST(SolverContactImpact, UsesTheScenesOwnTimeStep) {
  const Scene s = testing::base_scene();
  const ImpactOutcome o = simulate_impact(s, parse_impact_pair(s, "fines:wall"), 1.0);
  EXPECT_EQ(o.dt_s, resolve_time_step(s.run, derive_material(s).min_contact_time_s));
  EXPECT_GT(o.restitution, 0.45);
  EXPECT_LT(o.restitution, 0.55);
}

// Sliding (mu = 0.1 at 45 deg: 7/2 mu (1 + e) v_n < u_t, the contact point never stops): for a
// solid sphere u_t' = u_t - 7/2 J_t / m, e_t = -u_t'/u_t. The normal force is clipped at zero so
// that the limit mu |F_n| integrates to mu J_n, J_n = m (1 + e) v_n. At the onset the dashpot makes
// the limit jump to mu gamma_n v_n while the spring starts at zero: the contact sticks until
// k_t u_t t* = mu (k_n v_n t* + gamma_n v_n), losing J_lost = mu gamma_n v_n t* / 2, so
// J_t = mu J_n - J_lost. Tolerance 1 %: v_n and u_t change during t* (a ~10 % error on the
// ~4 % correction).
TEST(SolverContactImpact, SlidingImpactTangentialRestitution) {
  Scene s = fine_step_scene(0.1);
  s.material.clip_attractive_normal_force = true;
  const MaterialTable mat = derive_material(s);
  const auto& k = std::get<LinearCoefficients>(mat.pw(0).law);
  const double m = mat.pw(0).m_eff, mu = 0.1, v_n = 1.0, u_t = 1.0;
  const ImpactOutcome o = simulate_impact(s, parse_impact_pair(s, "fines:wall"), v_n, std::numbers::pi / 4.0);
  ASSERT_TRUE(o.tangential_restitution.has_value());
  const double t_stick = mu * k.gamma_n * v_n / (k.k_t * u_t - mu * k.k_n * v_n);
  const double j_t = mu * m * (1.0 + o.restitution) * v_n - 0.5 * mu * k.gamma_n * v_n * t_stick;
  const double expected = -1.0 + 3.5 * j_t / (m * u_t);
  EXPECT_NEAR(*o.tangential_restitution, expected, 0.01 * std::abs(expected));
}

// Hertz law: the experiment reproduces the reference impact of the damped law (RK4, contact_rig.h)
// within 1 % + 0.002 in e and 1 % in t_c.
TEST(SolverContactImpact, HertzLawMatchesTheReferenceImpact) {
  Scene s = fine_step_scene(0.5);
  testing::LawRig<HertzMindlinParams>::apply(s);
  const MaterialTable mat = derive_material(s);
  const auto& k = std::get<HertzCoefficients>(mat.pw(0).law);
  const ImpactOutcome o = simulate_impact(s, parse_impact_pair(s, "fines:wall"), 1.0);
  const testing::ReferenceImpact ref = testing::hertz_reference_impact(k.e_star_pa, k.damping_factor, mat.pw(0).m_eff, 1.5e-3, 1.0);
  EXPECT_NEAR(o.restitution, ref.restitution, 0.01 * ref.restitution + 0.002);
  EXPECT_NEAR(o.contact_time_s / ref.contact_time_s, 1.0, 0.01);
}

TEST(SolverContactImpact, PairNames) {
  Scene s = testing::base_scene();
  SizeClass big = s.particles.classes[0];
  big.name = "big";
  big.diameter_m = 6.0e-3;
  s.particles.classes.push_back(big);
  EXPECT_EQ(parse_impact_pair(s, "fines:wall"), (ImpactPair{0, std::nullopt}));
  EXPECT_EQ(parse_impact_pair(s, "big:fines"), (ImpactPair{1, 0}));
  try {
    parse_impact_pair(s, "gravel:wall");
    ADD_FAILURE() << "unknown class accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"gravel\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_impact_pair(s, "fines"), std::invalid_argument);
  EXPECT_THROW(parse_impact_pair(s, "fines:fines:wall"), std::invalid_argument);
  EXPECT_THROW(simulate_impact(s, ImpactPair{0, std::nullopt}, -1.0), std::invalid_argument);
  EXPECT_THROW(simulate_impact(s, ImpactPair{0, std::nullopt}, 1.0, 2.0), std::invalid_argument);
}

}  // namespace
}  // namespace sievebench::solver
