// Sieve diameter of a rigid union of spheres: the side of the smallest square aperture (in a plane
// of zero thickness) that the body passes by translation in its best orientation.
//
// A body translating along u passes a square hole with sides along e1, e2 (e1, e2, u orthonormal)
// iff its projection fits in the square, i.e. iff both widths w(e1), w(e2) are <= the side, where
// w(e) = max_i (c_i . e + r_i) - min_i (c_i . e - r_i) is the width of the union in direction e (the
// projected member discs have the member radii). Hence
//   sieve diameter = min over rotations R of max(w(R e_x), w(R e_y)).
// The minimum is taken over SO(3) by multi-start pattern search: 4096 seeded uniformly random
// rotations plus the 6 alignments of the principal axes of the members' centre cloud (which contain
// the exact optimum of spheres, rods and dumbbells), the best 12 refined by a compass search over
// the 26 rotation directions {-1, 0, 1}^3 \ 0, step halved (when no direction improves, or after 64
// accepted moves) from 0.2 rad down to 1e-10 rad. A local
// minimum is therefore resolved to ~1e-9 relative; that the multi-start finds the global one is
// checked on shapes with known answers (tests/solver/sieve_size_test.cpp).
#pragma once

#include <Eigen/Core>

#include "solver/shape/member_sphere.h"

namespace sievebench::solver {

struct SieveSize {
  double diameter = 0.0;    // same length unit as the members
  // Best orientation: the columns e1, e2 span the aperture plane, e3 the passage direction
  // (in the members' frame).
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
};

// Width of the union of spheres along unit direction e.
double width_along(const MemberList& members, const Vec3& e);

SieveSize sieve_size(const MemberList& members);

}  // namespace sievebench::solver
