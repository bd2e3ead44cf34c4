// Small vocabulary types shared by the solver: Vec3 over Eigen (SI units, deck-at-rest frame).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sievebench::solver {

using Vec3 = Eigen::Vector3d;

}  // namespace sievebench::solver
