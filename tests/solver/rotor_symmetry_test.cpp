// Rotor symmetry classification (solver/shape/rotor_symmetry.h) and the symmetry of the library
// shapes (shape_properties.h).
#include "solver/shape/rotor_symmetry.h"

#include <gtest/gtest.h>

#include "solver/shape/shape_properties.h"

namespace sievebench::solver {
namespace {

// Equality threshold: |Ia - Ib| <= 2 e trace with e = max(relative_error, 1e-12). Just inside and just
// outside (a factor 1.5 each way) decide the class; the equal moments become their mean exactly.
TEST(SolverRotorSymmetry, ThresholdIsTwiceTheStatedErrorOfTheTrace) {
  const double e = 1e-6, trace = 6.0, tol = 2.0 * e * trace;
  Vec3 in(1.0, 2.5 - 0.25 * tol, 2.5 + 0.25 * tol);     // difference 0.5 tol
  Vec3 out(1.0, 2.5 - 0.75 * tol, 2.5 + 0.75 * tol);    // difference 1.5 tol
  const Vec3 in0 = in;
  EXPECT_EQ(classify_rotor(in, e), RotorSymmetry::prolate);
  EXPECT_EQ(in[1], in[2]);
  EXPECT_DOUBLE_EQ(in[1], 0.5 * (in0[1] + in0[2]));
  EXPECT_EQ(in[0], 1.0);
  EXPECT_EQ(classify_rotor(out, e), RotorSymmetry::asymmetric);
  EXPECT_EQ(out, Vec3(1.0, 2.5 - 0.75 * tol, 2.5 + 0.75 * tol));
}

TEST(SolverRotorSymmetry, ClassesAndUniqueAxes) {
  Vec3 sph(2.0, 2.0, 2.0 * (1.0 + 1e-13)), pro(1.0, 3.0, 3.0), obl(2.0, 2.0, 4.0), asym(1.0, 2.0, 3.0);
  EXPECT_EQ(classify_rotor(sph, 0.0), RotorSymmetry::spherical);
  EXPECT_EQ(sph[0], sph[2]);
  EXPECT_EQ(classify_rotor(pro, 0.0), RotorSymmetry::prolate);
  EXPECT_EQ(classify_rotor(obl, 0.0), RotorSymmetry::oblate);
  EXPECT_EQ(classify_rotor(asym, 0.0), RotorSymmetry::asymmetric);
  EXPECT_EQ(unique_axis(RotorSymmetry::prolate), 0);
  EXPECT_EQ(unique_axis(RotorSymmetry::oblate), 2);
  EXPECT_EQ(unique_axis(RotorSymmetry::spherical), -1);
  EXPECT_EQ(unique_axis(RotorSymmetry::asymmetric), -1);
  EXPECT_STREQ(rotor_name(RotorSymmetry::oblate), "oblate");
}

// Without a stated error, differences above round-off (1e-12 of the trace) stay asymmetric.
TEST(SolverRotorSymmetry, ExactMomentsOnlyMergeAtRoundOff) {
  Vec3 m(1.0, 2.0, 2.0 + 1e-10);
  EXPECT_EQ(classify_rotor(m, 0.0), RotorSymmetry::asymmetric);
}

// Library shapes by their geometric symmetry: rods and dumbbells are axisymmetric about their axis
// (prolate), a square one-layer disc has 4-fold symmetry about its normal (in-plane moments equal:
// oblate), a regular tetrahedron and a cube lattice have isotropic inertia (spherical), a 3 x 2 x 1
// cuboid none.
TEST(SolverRotorSymmetry, LibraryShapesHaveTheirGeometricSymmetry) {
  const double d = 4e-3, rho = 2500.0;
  EXPECT_EQ(shape_properties(RodShape{}, d, rho).rotor, RotorSymmetry::prolate);
  EXPECT_EQ(shape_properties(DumbbellShape{0.5}, d, rho).rotor, RotorSymmetry::prolate);
  EXPECT_EQ(shape_properties(DiscShape{}, d, rho).rotor, RotorSymmetry::oblate);
  EXPECT_EQ(shape_properties(TetrahedronShape{}, d, rho).rotor, RotorSymmetry::spherical);
  EXPECT_EQ(shape_properties(CuboidShape{2, 2, 2, 1.0}, d, rho).rotor, RotorSymmetry::spherical);
  EXPECT_EQ(shape_properties(CuboidShape{3, 2, 1, 1.0}, d, rho).rotor, RotorSymmetry::asymmetric);
  EXPECT_EQ(shape_properties(SphereShape{}, d, rho).rotor, RotorSymmetry::spherical);
  const UserClumpShape asym{{{2.0, 0.0, 0.0, 1.0}, {-2.0, 0.0, 0.0, 1.0}, {0.0, 1.0, 0.0, 0.8}, {0.0, -1.0, 0.0, 0.8}}};
  EXPECT_EQ(shape_properties(asym, d, rho).rotor, RotorSymmetry::asymmetric);
  // Overlapping dumbbell (numerical union integration): its two transverse moments are equal after
  // classification, and within the stated error of the trace of each other before (they are set to
  // their mean).
  const ShapeProperties db = shape_properties(DumbbellShape{0.5}, d, rho);
  EXPECT_EQ(db.principal_inertia_kg_m2[1], db.principal_inertia_kg_m2[2]);
  EXPECT_LT(db.principal_inertia_kg_m2[0], db.principal_inertia_kg_m2[1]);
}

}  // namespace
}  // namespace sievebench::solver
