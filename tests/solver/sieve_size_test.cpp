// Sieve diameter: known answers (sphere, dumbbell, rod = member diameter) and global optimality
// against dense random sampling of orientations.
#include "solver/shape/sieve_size.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "solver/shape/shape_library.h"

namespace sievebench::solver {
namespace {

// Every width of a union is >= its largest member diameter d, and for these shapes d is reached by
// passing along the axis: the answer is exactly d; tolerance 1e-8 (local refinement to 1e-10 rad).
TEST(SolverSieveSize, SphereDumbbellRodPassTheirDiameter) {
  EXPECT_NEAR(sieve_size(raw_members(SphereShape{})).diameter, 1.0, 1e-12);
  EXPECT_NEAR(sieve_size(raw_members(DumbbellShape{1.0})).diameter, 1.0, 1e-8);
  EXPECT_NEAR(sieve_size(raw_members(DumbbellShape{0.5})).diameter, 1.0, 1e-8);
  EXPECT_NEAR(sieve_size(raw_members(RodShape{5.0, 5})).diameter, 1.0, 1e-8);
  // Rotated copy of the rod (arbitrary frame): same answer.
  MemberList rod = raw_members(RodShape{4.0, 4});
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (auto& m : rod) m.centre = rot * m.centre;
  EXPECT_NEAR(sieve_size(rod).diameter, 1.0, 1e-8);
}

// Width along a direction: two unit spheres at +-1 on x have width 2 + 2 cos(angle) along e.
TEST(SolverSieveSize, WidthAlongDirection) {
  const MemberList m{{Vec3(-1, 0, 0), 1.0}, {Vec3(1, 0, 0), 1.0}};
  EXPECT_NEAR(width_along(m, Vec3::UnitX()), 4.0, 1e-15);
  EXPECT_NEAR(width_along(m, Vec3::UnitY()), 2.0, 1e-15);
  EXPECT_NEAR(width_along(m, Vec3(1, 1, 0).normalized()), 2.0 + std::sqrt(2.0), 1e-15);
}

// Regular tetrahedron of touching unit-diameter spheres: looking along the line joining two
// opposite edge midpoints, the centres project onto a square of side a/sqrt(2) (a = 1), so a square
// aperture of side 1/sqrt(2) + 1 passes it: an upper bound. Any width exceeds the member diameter 1
// (four non-collinear centres): a lower bound. Global optimality: none of 50 000 seeded random
// rotations gives a smaller side (margin 1e-9), for the tetrahedron and a random 6-sphere clump.
TEST(SolverSieveSize, TetrahedronAndRandomClumpAreGlobalMinima) {
  const MemberList tet = raw_members(TetrahedronShape{1.0});
  const SieveSize s = sieve_size(tet);
  EXPECT_LE(s.diameter, 1.0 / std::sqrt(2.0) + 1.0 + 1e-12);
  EXPECT_GT(s.diameter, 1.0);
  MemberList blob;
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 6; ++k) blob.push_back({Vec3(u(g), u(g), u(g)), 0.4 + 0.2 * u(g)});
  for (const MemberList* m : std::vector<const MemberList*>{&tet, &blob}) {
    const SieveSize ss = sieve_size(*m);
    const double best = ss.diameter;
    double sampled = 1e300;
    for (int k = 0; k < 50000; ++k) {
      const double u1 = 0.5 * (u(g) + 1.0), t2 = M_PI * (u(g) + 1.0), t3 = M_PI * (u(g) + 1.0);
      const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
      const Eigen::Matrix3d r =
          Eigen::Quaterniond(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3)).toRotationMatrix();
      sampled = std::min(sampled, std::max(width_along(*m, r.col(0)), width_along(*m, r.col(1))));
    }
    EXPECT_LE(best, sampled + 1e-9);
    // And the reported orientation reproduces the reported value.
    EXPECT_NEAR(std::max(width_along(*m, ss.orientation.col(0)), width_along(*m, ss.orientation.col(1))), ss.diameter,
                1e-12);
  }
}

}  // namespace
}  // namespace sievebench::solver
