// Tangential contact laws: pure functions of (parameters, geometry, history) -> tangential force.
#pragma once

#include <cmath>
#include <variant>

#include "solver/types.h"

namespace sievebench::solver {

// Frictionless contact: no tangential force, history unused.
struct NoFriction {};

inline Vec3 tangential_force(const NoFriction&, const Vec3&, const Vec3&, double, double, Vec3&) {
  return Vec3::Zero();
}

// Linear spring with Coulomb limit (LSCL, Cundall & Strack 1979), as LIGGGHTS `tangential history`
// without tangential damping (docs/screening-models.md §4.2). Per step, with v_t the tangential relative
// velocity of the contact points (rotation included) and history xi [m]:
//   xi += v_t dt;  xi -= (xi . n) n            (projected into the current tangent plane)
//   F_t = -k_t xi;  if |F_t| > mu |F_n|: F_t *= mu |F_n| / |F_t|, xi = -F_t / k_t  (truncated)
// |F_n| is the full normal force (damping included). Units: k_t [N/m], F [N].
struct CoulombSpring {
  double k_t = 0.0;  // [N/m]
  double mu = 0.0;   // Coulomb coefficient, >= 0
};

// Always inlined into contact_force (contact_law.h): GCC's unit-growth limit otherwise leaves it a
// call per touching contact in the engine's contact loops.
[[gnu::always_inline]] inline Vec3 tangential_force(const CoulombSpring& law, const Vec3& n, const Vec3& v_t, double dt,
                                                    double fn_abs, Vec3& xi) {
  xi += dt * v_t;
  xi -= xi.dot(n) * n;
  Vec3 ft = -law.k_t * xi;
  const double limit = law.mu * fn_abs;
  const double f2 = ft.squaredNorm();
  if (f2 > limit * limit) {
    ft *= limit / std::sqrt(f2);
    xi = ft * (-1.0 / law.k_t);
  }
  return ft;
}

using TangentialLaw = std::variant<CoulombSpring, NoFriction>;

}  // namespace sievebench::solver
