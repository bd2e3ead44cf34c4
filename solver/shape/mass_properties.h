// Mass properties of the union of (possibly overlapping) spheres, counting shared volume once.
//
// Method: the sums over the individual spheres are analytic (V_i = 4/3 pi r_i^3, first moment V_i c_i,
// second moments V_i (c_i c_i^T + r_i^2/5 1)); what the union does NOT contain — the multiply covered
// volume — is integrated numerically and subtracted. Only lines through regions covered at least twice
// contribute: on an N x N midpoint grid of lines parallel to z over the bounding box of the pairwise
// overlaps, the chords of all spheres on a line are merged exactly and the excess
// (sum of chords - union) of the z-moments 1, z, z^2 is integrated exactly along the line. The 2D
// midpoint rule on the excess (continuous, with square-root edges) converges like h^1.5; N doubles
// from 64 until the Richardson estimate |Q_N - Q_{N/2}| / (2^1.5 - 1) of the error of the volume, the
// centroid and every inertia entry (relative to the union volume, its cube root and the trace of the
// inertia), taken as the larger of the last two such estimates, is below `tolerance` (or
// N = kMassGridMax). Checked against the analytic lens of two overlapping spheres
// (tests/solver/mass_properties_test.cpp): the actual error stays below the stated one there. Spheres that overlap no other sphere cost nothing: disjoint (or
// touching) members give exact results with error estimate 0.
//
// All quantities per unit density in the members' length unit: volume [L^3], inertia/rho [L^5].
#pragma once

#include <Eigen/Core>

#include "solver/shape/member_sphere.h"

namespace sievebench::solver {

struct MassProperties {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the centroid, per unit density
  Vec3 principal_moments = Vec3::Zero();              // eigenvalues of `inertia`, ascending
  // Columns: principal axes in the input frame; a proper rotation (det = +1), body -> input frame.
  Eigen::Matrix3d principal_axes = Eigen::Matrix3d::Identity();
  double relative_error = 0.0;  // estimated error (see above); 0 when exact
  int grid = 0;                 // lines per axis of the last grid (0: exact, no overlap)
};

inline constexpr int kMassGridStart = 64;
inline constexpr int kMassGridMax = 2048;
inline constexpr double kMassTolerance = 1e-6;

MassProperties union_mass_properties(const MemberList& members, double tolerance = kMassTolerance);

}  // namespace sievebench::solver
