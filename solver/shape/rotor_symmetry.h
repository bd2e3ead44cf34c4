// Rotor symmetry of a rigid body from its principal moments I0 <= I1 <= I2 (ascending):
//   spherical   I0 = I1 = I2   (regular tetrahedron of equal spheres, cube lattice, one-sphere clump)
//   prolate     I0 < I1 = I2   (dumbbell, rod: the unique axis is body axis 0)
//   oblate      I0 = I1 < I2   (disc, platelet: the unique axis is body axis 2)
//   asymmetric  otherwise.
// Two moments count as equal when |Ia - Ib| <= 2 e (I0 + I1 + I2) with e = max(relative_error, 1e-12):
// the union integration states each moment to e of the trace (mass_properties.h), so moments closer
// than twice that cannot be told apart; the floor 1e-12 covers the round-off of the eigen-decomposition
// of exactly symmetric member sets (exact mass properties, e = 0).
// classify_rotor sets the equal moments to their mean, so the body simulated IS the symmetric top it is
// classified as, and the exact free rotation of a symmetric or spherical top applies
// (integrate/rigid_rotation.h); asymmetric bodies use the splitting.
#pragma once

#include <cstdint>

#include "solver/types.h"

namespace sievebench::solver {

enum class RotorSymmetry : std::uint8_t { asymmetric = 0, prolate = 1, oblate = 2, spherical = 3 };
inline constexpr int kRotorSymmetries = 4;

// Classifies ascending principal moments and symmetrises the equal ones in place.
// Requires 0 < moments[0] <= moments[1] <= moments[2]; relative_error >= 0.
RotorSymmetry classify_rotor(Vec3& moments, double relative_error);

// Body axis of the unique moment: 0 (prolate), 2 (oblate); -1 for spherical and asymmetric.
constexpr int unique_axis(RotorSymmetry s) {
  return s == RotorSymmetry::prolate ? 0 : s == RotorSymmetry::oblate ? 2 : -1;
}

const char* rotor_name(RotorSymmetry s);

}  // namespace sievebench::solver
