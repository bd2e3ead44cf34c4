// Normal, tangential and rolling laws as pure functions; assembled contact force and torques.
#include <gtest/gtest.h>

#include "solver/contact/contact_law.h"

namespace sievebench::solver {
namespace {

TEST(SolverContactLaws, LinearSpringDashpot) {
  const LinearSpringDashpot law{1.0e4, 0.2, false};
  const NormalForce approach = normal_force(law, 1e-5, -0.5);
  EXPECT_DOUBLE_EQ(approach.elastic, 0.1);
  EXPECT_DOUBLE_EQ(approach.total, 0.1 + 0.1);
  // Separating fast at small overlap: attractive unless clipped.
  EXPECT_DOUBLE_EQ(normal_force(law, 1e-6, 1.0).total, 0.01 - 0.2);
  const LinearSpringDashpot clipped{1.0e4, 0.2, true};
  EXPECT_DOUBLE_EQ(normal_force(clipped, 1e-6, 1.0).total, 0.0);
  EXPECT_DOUBLE_EQ(normal_force(clipped, 1e-6, 1.0).elastic, 0.01);
}

TEST(SolverContactLaws, CoulombSpringSticks) {
  const CoulombSpring law{1000.0, 0.5};
  Vec3 xi = Vec3::Zero();
  const Vec3 n = Vec3::UnitZ();
  const Vec3 ft = tangential_force(law, n, Vec3(0.1, 0, 0), 1e-5, 10.0, xi);
  EXPECT_NEAR(xi.x(), 1e-6, 1e-20);
  EXPECT_NEAR(ft.x(), -1e-3, 1e-15);
}

// Sliding: |F_t| = mu |F_n| exactly and the spring is truncated to F_t = -k_t xi.
TEST(SolverContactLaws, CoulombSpringTruncatesAtLimit) {
  const CoulombSpring law{1000.0, 0.5};
  Vec3 xi(0.0, 0.01, 0.0);
  const Vec3 ft = tangential_force(law, Vec3::UnitZ(), Vec3(0.0, 1.0, 0.0), 1e-3, 2.0, xi);
  EXPECT_NEAR(ft.norm(), 1.0, 1e-14);
  EXPECT_NEAR(ft.y(), -1.0, 1e-14);
  EXPECT_NEAR((-law.k_t * xi - ft).norm(), 0.0, 1e-14);
}

// The history is projected into the current tangent plane (the normal has rotated).
TEST(SolverContactLaws, CoulombSpringProjectsHistory) {
  const CoulombSpring law{1000.0, 10.0};
  Vec3 xi(1e-6, 0.0, 0.0);
  const Vec3 n = Vec3(1.0, 0.0, 1.0).normalized();
  tangential_force(law, n, Vec3::Zero(), 1e-5, 1.0, xi);
  EXPECT_NEAR(xi.dot(n), 0.0, 1e-20);
  EXPECT_NEAR(xi.x(), 0.5e-6, 1e-20);
}

TEST(SolverContactLaws, NoFrictionIsZero) {
  Vec3 xi(1, 2, 3);
  EXPECT_EQ(tangential_force(NoFriction{}, Vec3::UnitZ(), Vec3(1, 0, 0), 1e-5, 1.0, xi), Vec3::Zero());
}

// CDT: |M_r| = mu_r R* |F_n,el|, opposing the relative spin; the torsional part (along n) ignored.
TEST(SolverContactLaws, ConstantTorqueOpposesRolling) {
  const ConstantTorque law{0.1};
  const Vec3 m = rolling_torque(law, Vec3::UnitZ(), Vec3(2.0, 0.0, 5.0), 1e-3, 3.0);
  EXPECT_NEAR(m.x(), -0.1 * 1e-3 * 3.0, 1e-18);
  EXPECT_NEAR(m.y(), 0.0, 1e-18);
  EXPECT_NEAR(m.z(), 0.0, 1e-18);
  EXPECT_EQ(rolling_torque(law, Vec3::UnitZ(), Vec3(0, 0, 5.0), 1e-3, 3.0), Vec3::Zero());
  EXPECT_EQ(rolling_torque(NoRolling{}, Vec3::UnitZ(), Vec3(1, 0, 0), 1e-3, 3.0), Vec3::Zero());
}

// Assembled contact: force on i = F_n n + F_t; torque about i = (-lever_i n) x F_t.
TEST(SolverContactLaws, ContactForceTorques) {
  const ContactLaw law{LinearSpringDashpot{1e4, 0.0, false}, CoulombSpring{1e3, 1.0}, NoRolling{}};
  ContactPoint cp{Vec3::UnitZ(), 1e-5};
  const ContactGeometry g =
      sphere_sphere_geometry(cp, Vec3(0, 0, 1e-3), 1e-3, Vec3(1.0, 0, 0), Vec3::Zero(), 1e-3, Vec3::Zero(),
                             Vec3::Zero(), 1e-5);
  EXPECT_NEAR(g.lever_i, 1e-3 - 0.5e-5, 1e-18);
  Vec3 xi = Vec3::Zero();
  const ContactForce cf = contact_force(law, g, 1e-6, xi);
  EXPECT_NEAR(cf.force.z(), 0.1, 1e-14);
  EXPECT_NEAR(cf.force.x(), -1e-3, 1e-14);
  const Vec3 ti = (-g.lever_i * Vec3::UnitZ()).cross(Vec3(-1e-3, 0, 0));
  EXPECT_NEAR((cf.torque_i - ti).norm(), 0.0, 1e-18);
  // j: force -F_t at +lever_j n gives the same torque direction (both spheres spun the same way).
  EXPECT_NEAR((cf.torque_j - (g.lever_j * Vec3::UnitZ()).cross(Vec3(1e-3, 0, 0))).norm(), 0.0, 1e-18);
}

// Relative velocity at the contact point includes spin: v_rel = v_i - v_j + n x (l_i w_i + l_j w_j).
TEST(SolverContactLaws, RelativeVelocityIncludesSpin) {
  ContactPoint cp{Vec3::UnitZ(), 0.0};
  const ContactGeometry g = sphere_wall_geometry(cp, Vec3(0, 0, 1e-3), 1e-3, Vec3::Zero(), Vec3(0, 10.0, 0),
                                                 Vec3::Zero(), 1e-5);
  // Spin (0, 10, 0) rad/s moves the bottom point r = (0, 0, -1 mm) at w x r = (-0.01, 0, 0) m/s.
  EXPECT_NEAR(g.v_rel.x(), -0.01, 1e-15);
  EXPECT_NEAR(g.v_rel.z(), 0.0, 1e-15);
}

// A table of one axis keeps the per-kind parameters and refuses mixed alternatives.
TEST(SolverContactLaws, LawTables) {
  std::vector<ContactLaw> laws = {{LinearSpringDashpot{1, 2, false}, CoulombSpring{3, 0.5}, NoRolling{}},
                                  {LinearSpringDashpot{4, 5, false}, CoulombSpring{6, 0.5}, NoRolling{}}};
  const auto t = make_law_table<TangentialLaw>(laws, [](const ContactLaw& l) -> const TangentialLaw& { return l.tangential; });
  const auto& v = std::get<std::vector<CoulombSpring>>(t);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1].k_t, 6);
  laws[1].tangential = NoFriction{};
  EXPECT_THROW(make_law_table<TangentialLaw>(laws, [](const ContactLaw& l) -> const TangentialLaw& { return l.tangential; }),
               std::logic_error);
}

}  // namespace
}  // namespace sievebench::solver
