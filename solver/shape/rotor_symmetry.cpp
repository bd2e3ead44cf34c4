#include "solver/shape/rotor_symmetry.h"

#include <algorithm>

namespace sievebench::solver {

RotorSymmetry classify_rotor(Vec3& moments, double relative_error) {
  const double e = std::max(relative_error, 1e-12);
  const double tol = 2.0 * e * moments.sum();
  const bool low = moments[1] - moments[0] <= tol, high = moments[2] - moments[1] <= tol;
  if (low && high) {
    moments.setConstant(moments.sum() / 3.0);
    return RotorSymmetry::spherical;
  }
  if (high) {
    moments[1] = moments[2] = 0.5 * (moments[1] + moments[2]);
    return RotorSymmetry::prolate;
  }
  if (low) {
    moments[0] = moments[1] = 0.5 * (moments[0] + moments[1]);
    return RotorSymmetry::oblate;
  }
  return RotorSymmetry::asymmetric;
}

const char* rotor_name(RotorSymmetry s) {
  switch (s) {
    case RotorSymmetry::prolate: return "prolate";
    case RotorSymmetry::oblate: return "oblate";
    case RotorSymmetry::spherical: return "spherical";
    case RotorSymmetry::asymmetric: break;
  }
  return "asymmetric";
}

}  // namespace sievebench::solver
