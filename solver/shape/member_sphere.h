// MemberSphere: one sphere of a multi-sphere clump (centre and radius in one length unit).
#pragma once

#include <vector>

#include "solver/types.h"

namespace sievebench::solver {

struct MemberSphere {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};

using MemberList = std::vector<MemberSphere>;

}  // namespace sievebench::solver
