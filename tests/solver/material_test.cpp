// Pure derivations of the linear spring-dashpot parameters (docs/screening-models.md §4.1).
#include "solver/material.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

// Worked example of docs/screening-models.md §4.1 / docs/G1.md (values quoted to 5 significant digits, so a
// relative tolerance of 1e-4 is the quoting precision).
TEST(SolverMaterial, WorkedExampleEHalf) {
  EXPECT_NEAR(damping_ratio(0.5), 0.215454, 1e-6);
  const double m = sphere_mass(3.0e-3, 2500.0);
  EXPECT_NEAR(m, 3.53429e-5, 1e-9);
  const double m_eff = effective_mass(m, m);
  EXPECT_DOUBLE_EQ(m_eff, 0.5 * m);
  const double gamma = normal_damping(1.0e4, m_eff, 0.5);
  EXPECT_NEAR(gamma / 0.18114, 1.0, 1e-4);
  EXPECT_NEAR(contact_time(1.0e4, gamma, m_eff) / 1.3524e-4, 1.0, 1e-4);
  // Fines against a wall (m_eff = m): docs/G1.md 1.9126e-4 s.
  const double gamma_w = normal_damping(1.0e4, m, 0.5);
  EXPECT_NEAR(contact_time(1.0e4, gamma_w, m) / 1.9126e-4, 1.0, 1e-4);
}

TEST(SolverMaterial, WallIsInfiniteMass) {
  EXPECT_DOUBLE_EQ(effective_mass(2.0, std::numeric_limits<double>::infinity()), 2.0);
  EXPECT_DOUBLE_EQ(effective_mass(2.0, 2.0), 1.0);
}

// Perfectly elastic contacts have no damping and t_c = pi sqrt(m/k).
TEST(SolverMaterial, ElasticLimit) {
  EXPECT_DOUBLE_EQ(damping_ratio(1.0), 0.0);
  EXPECT_NEAR(contact_time(100.0, 0.0, 1.0), std::numbers::pi / 10.0, 1e-15);
}

// k_n from (t_c, e) and back: algebraic identities, exact to rounding.
TEST(SolverMaterial, StiffnessFromContactTimeRoundTrip) {
  for (const double e : {0.1, 0.3, 0.5, 0.7, 0.9, 1.0}) {
    const double m_eff = 1.7e-5, tc = 1.0e-4;
    const double k = stiffness_for_contact_time(tc, m_eff, e);
    const double g = normal_damping(k, m_eff, e);
    EXPECT_NEAR(contact_time(k, g, m_eff) / tc, 1.0, 1e-12) << "e = " << e;
    // The damping from e reproduces e = exp(-beta t_c).
    EXPECT_NEAR(std::exp(-g / (2.0 * m_eff) * tc), e, 1e-12) << "e = " << e;
  }
}

// G1: the smallest contact time of the scene is the fines-fines pair.
TEST(SolverMaterial, MinContactTimeOverPairKinds) {
  Scene s = testing::base_scene();
  SizeClass big;
  big.name = "big";
  big.diameter_m = 7.0e-3;
  big.count = 1;
  s.particles.classes.push_back(big);
  const MaterialTable t = derive_material(s);
  ASSERT_EQ(t.n_classes, 2);
  EXPECT_NEAR(t.min_contact_time_s / 1.3524e-4, 1.0, 1e-4);
  EXPECT_DOUBLE_EQ(t.pp(0, 1).m_eff, t.pp(1, 0).m_eff);
  EXPECT_GT(t.pp(1, 1).contact_time, t.pp(0, 0).contact_time);
  EXPECT_NEAR(std::get<LinearCoefficients>(t.pp(0, 0).law).k_t, 1.0e4 * 2.0 / 7.0, 1e-9);
}

// Collision time given: the lightest pair of each kind gets exactly that contact time.
TEST(SolverMaterial, CollisionTimeTargetsLightestPair) {
  Scene s = testing::base_scene();
  SizeClass big;
  big.name = "big";
  big.diameter_m = 6.0e-3;
  big.count = 1;
  s.particles.classes.push_back(big);
  std::get<solver::LinearSpringParams>(s.material.particle_particle.law).normal_stiffness_n_per_m.reset();
  std::get<solver::LinearSpringParams>(s.material.particle_particle.law).collision_time_s = 2.0e-4;
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).normal_stiffness_n_per_m.reset();
  std::get<solver::LinearSpringParams>(s.material.particle_wall.law).collision_time_s = 3.0e-4;
  const MaterialTable t = derive_material(s);
  EXPECT_NEAR(t.pp(0, 0).contact_time, 2.0e-4, 1e-15);
  EXPECT_NEAR(t.pw(0).contact_time, 3.0e-4, 1e-15);
  EXPECT_GT(t.pp(1, 1).contact_time, 2.0e-4);
  EXPECT_NEAR(t.min_contact_time_s, 2.0e-4, 1e-15);
}

}  // namespace
}  // namespace sievebench::solver
