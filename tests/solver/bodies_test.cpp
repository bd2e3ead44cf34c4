// BodyState (solver/bodies.h): the per-symmetry index lists follow add() and compact().
#include "solver/bodies.h"

#include <gtest/gtest.h>

namespace sievebench::solver {
namespace {

void add(BodyState& b, int id, int shape, RotorSymmetry s, int first) {
  b.add(id, shape, shape, first, 1.0, Vec3(1.0, 2.0, 2.0), 0.01, Vec3::Zero(), Eigen::Quaterniond::Identity(), s);
}

TEST(SolverBodies, RotorGroupsFollowAddAndCompact) {
  BodyState b;
  b.offsets = {{Vec3(-1, 0, 0), Vec3(1, 0, 0)}, {Vec3(0, 0, 0)}};
  add(b, 10, 0, RotorSymmetry::prolate, 3);
  add(b, 11, 1, RotorSymmetry::spherical, 5);
  add(b, 12, 0, RotorSymmetry::prolate, 6);
  add(b, 13, 1, RotorSymmetry::asymmetric, 8);
  using G = std::vector<int>;
  EXPECT_EQ(b.by_rotor[static_cast<int>(RotorSymmetry::prolate)], (G{0, 2}));
  EXPECT_EQ(b.by_rotor[static_cast<int>(RotorSymmetry::spherical)], (G{1}));
  EXPECT_EQ(b.by_rotor[static_cast<int>(RotorSymmetry::asymmetric)], (G{3}));
  EXPECT_TRUE(b.by_rotor[static_cast<int>(RotorSymmetry::oblate)].empty());
  // Remove body 0 (ids 11, 12, 13 stay, renumbered 0..2); 2 free spheres precede the members now.
  b.compact({-1, 0, 1, 2}, 2);
  ASSERT_EQ(b.size(), 3);
  EXPECT_EQ(b.id, (G{11, 12, 13}));
  EXPECT_EQ(b.by_rotor[static_cast<int>(RotorSymmetry::prolate)], (G{1}));
  EXPECT_EQ(b.by_rotor[static_cast<int>(RotorSymmetry::spherical)], (G{0}));
  EXPECT_EQ(b.by_rotor[static_cast<int>(RotorSymmetry::asymmetric)], (G{2}));
  EXPECT_EQ(b.first, (G{2, 3, 5}));  // 1 member, then 2, then 1
  int listed = 0;
  for (const auto& g : b.by_rotor) listed += static_cast<int>(g.size());
  EXPECT_EQ(listed, b.size());
}

}  // namespace
}  // namespace sievebench::solver
