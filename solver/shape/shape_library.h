// The built-in shape library: each ShapeSpec alternative -> its member spheres in the RAW frame
// (library shapes: member diameter 1; user clumps: as given), before scaling to the sieve diameter.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "solver/scene.h"
#include "solver/shape/member_sphere.h"

namespace sievebench::solver {

// Parameter problems of a shape: (field below ".../shape", message), e.g. ("/sphere_count", "...").
// Empty = the shape can be built.
std::vector<std::pair<std::string, std::string>> shape_problems(const ShapeSpec& shape);

// Member spheres of a valid shape (shape_problems empty) in the raw frame.
MemberList raw_members(const ShapeSpec& shape);

bool is_sphere(const ShapeSpec& shape);

}  // namespace sievebench::solver
