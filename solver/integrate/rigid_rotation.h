// Free rotation of a rigid body over one step by symmetric splitting of the kinetic energy
// T = sum_k pi_k^2 / (2 I_k) (Dullweber, Leimkuhler & McLachlan, J. Chem. Phys. 107 (1997) 5840;
// a symplectic, time-reversible Omelyan-type splitting). Each sub-flow of pi_k^2 / (2 I_k) is an exact
// rotation about body axis k by theta = tau pi_k / I_k:
//   q <- q (cos theta/2, sin theta/2 e_k),   pi <- R_k(theta)^T pi   (pi = body angular momentum),
// so the world angular momentum L = Q pi is unchanged by every sub-step (exactly, in exact
// arithmetic); sequence 1 (dt/2), 2 (dt/2), 3 (dt), 2 (dt/2), 1 (dt/2) with axes in ascending moment.
// The energy error is O(dt^2) and bounded (no drift) for a torque-free body; q is renormalised.
//
// Symmetric and spherical tops (shape/rotor_symmetry.h) have an exact free rotation, used instead:
// with s_k = 1/I_k, unique axis u and pair moment I_p (s_p = 1/I_p),
//   T = s_p |L|^2 / 2 + (s_u - s_p) pi_u^2 / 2,   pi_u = L . (Q e_u),
// and the flows of the two terms commute: the first turns the body about the fixed world vector L by
// s_p |L| dt (q <- r_L q), the second about its own axis e_u by (s_u - s_p) pi_u dt (q <- q r_u); both
// leave L and pi_u unchanged, so their product is the exact torque-free motion (energy and L
// conserved to round-off; Goldstein, Classical Mechanics, 3rd ed., §5.6: the body axis precesses about
// L at |L|/I_p). A spherical top (s_u = s_p) turns about L only. Two quaternion products (one for a
// sphere-like top) instead of the splitting's five axis rotations.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "solver/shape/rotor_symmetry.h"
#include "solver/types.h"

namespace sievebench::solver {

// cos x and sin x. DEM steps turn a body by |w dt| ~ 1e-4 rad, where the library calls dominate the
// cost of a clump step: Taylor series replace them where the truncation is below half an ulp
// (1.1e-16): |x| < 0.005 to x^4 / x^5 (error <= x^6/720 = 2e-17), |x| < 0.05 to x^10 / x^11 (error
// < 0.05^12/12! = 5e-25); beyond, std::cos / std::sin.
inline void cos_sin(double x, double& c, double& s) {
  const double ax = std::abs(x);
  if (ax < 0.005) {
    const double x2 = x * x;
    c = 1.0 + x2 * (-1.0 / 2 + x2 * (1.0 / 24));
    s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120)));
    return;
  }
  if (ax < 0.05) {
    const double x2 = x * x;
    c = 1.0 + x2 * (-1.0 / 2 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800)))));
    s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800))))));
    return;
  }
  c = std::cos(x);
  s = std::sin(x);
}

// cos a and sin(a)/a from a^2 (a >= 0): Taylor series where the truncation is below half an ulp
// (a^2 < 2.5e-5: to a^4, error <= a^6/720 = 2e-17; a^2 < 2.5e-3: to a^10, error < 0.05^12/12! = 5e-25),
// beyond, std::cos and std::sin of sqrt(a^2). No square root for the small angles of DEM steps.
inline void cos_sinc_sq(double a2, double& c, double& sinc) {
  if (a2 < 2.5e-5) {
    c = 1.0 + a2 * (-1.0 / 2 + a2 * (1.0 / 24));
    sinc = 1.0 + a2 * (-1.0 / 6 + a2 * (1.0 / 120));
    return;
  }
  if (a2 < 2.5e-3) {
    c = 1.0 + a2 * (-1.0 / 2 + a2 * (1.0 / 24 + a2 * (-1.0 / 720 + a2 * (1.0 / 40320 + a2 * (-1.0 / 3628800)))));
    sinc = 1.0 + a2 * (-1.0 / 6 + a2 * (1.0 / 120 + a2 * (-1.0 / 5040 + a2 * (1.0 / 362880 + a2 * (-1.0 / 39916800)))));
    return;
  }
  const double a = std::sqrt(a2);
  c = std::cos(a);
  sinc = std::sin(a) / a;
}

// q <- q (ch, sh e_K): rotation by 2 atan2(sh, ch) about body axis K, written out per axis.
template <int K>
inline void turn_about_body_axis(Eigen::Quaterniond& q, double ch, double sh) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  if constexpr (K == 0) {
    q = Eigen::Quaterniond(w * ch - x * sh, x * ch + w * sh, y * ch + z * sh, z * ch - y * sh);
  } else if constexpr (K == 1) {
    q = Eigen::Quaterniond(w * ch - y * sh, x * ch - z * sh, y * ch + w * sh, z * ch + x * sh);
  } else {
    q = Eigen::Quaterniond(w * ch - z * sh, x * ch + y * sh, y * ch - x * sh, z * ch + w * sh);
  }
}

// q <- (cos a, sin a L/|L|) q with a = s_p |L| dt / 2: rotation about the world vector L by s_p |L| dt.
inline void turn_about_world_vector(Eigen::Quaterniond& q, const Vec3& L, double s_p, double dt) {
  const double k = 0.5 * dt * s_p;
  double c = 1.0, sinc = 1.0;
  cos_sinc_sq(k * k * L.squaredNorm(), c, sinc);
  const Vec3 r = (k * sinc) * L;
  const Vec3 v = q.vec();
  const Vec3 vn = c * v + q.w() * r + r.cross(v);
  q = Eigen::Quaterniond(c * q.w() - r.dot(v), vn.x(), vn.y(), vn.z());
}

// Exact free rotation over dt of a top of symmetry S (prolate, oblate or spherical; see above).
// `inv_inertia` = (s_0, s_1, s_2) symmetrised; pi_u = L . (Q e_u) (unused for spherical tops).
// q is not renormalised here.
template <RotorSymmetry S>
inline void free_rotation_top(Eigen::Quaterniond& q, const Vec3& L, double pi_u, const Vec3& inv_inertia, double dt) {
  static_assert(S != RotorSymmetry::asymmetric);
  constexpr int u = S == RotorSymmetry::oblate ? 2 : 0;
  constexpr int pair = S == RotorSymmetry::oblate ? 0 : 1;
  const double s_p = inv_inertia[pair];
  if constexpr (S != RotorSymmetry::spherical) {
    double ch = 1.0, sh = 0.0;
    cos_sin(0.5 * dt * (inv_inertia[u] - s_p) * pi_u, ch, sh);
    turn_about_body_axis<u>(q, ch, sh);
  }
  turn_about_world_vector(q, L, s_p, dt);
}

// World angular velocity of a top of symmetry S with orientation matrix R and world momentum L:
// w = s_p L + (s_u - s_p) pi_u e_u with e_u = R e_u, pi_u = e_u . L (= R diag(s) R^T L for equal
// pair moments); spherical: w = s L. Asymmetric: R diag(s) R^T L.
template <RotorSymmetry S>
inline Vec3 top_omega(const Eigen::Matrix3d& R, const Vec3& L, const Vec3& inv_inertia) {
  if constexpr (S == RotorSymmetry::asymmetric) {
    return R * inv_inertia.cwiseProduct(R.transpose() * L);
  } else if constexpr (S == RotorSymmetry::spherical) {
    return inv_inertia[0] * L;
  } else {
    constexpr int u = S == RotorSymmetry::oblate ? 2 : 0;
    constexpr int pair = S == RotorSymmetry::oblate ? 0 : 1;
    const Vec3 e = R.col(u);
    return inv_inertia[pair] * L + ((inv_inertia[u] - inv_inertia[pair]) * e.dot(L)) * e;
  }
}

// Rotates pi about body axis K by -theta and q by +theta about the same axis, theta = tau pi_K / I_K
// (cos theta = 1 - 2 sin^2(theta/2), sin theta = 2 sin(theta/2) cos(theta/2); q <- q (ch, sh e_K)
// written out per axis).
template <int K>
inline void rotate_about_body_axis(double tau, const Vec3& inv_inertia, Vec3& pi, Eigen::Quaterniond& q) {
  double ch = 0.0, sh = 0.0;
  cos_sin(0.5 * tau * pi[K] * inv_inertia[K], ch, sh);
  const double c = 1.0 - 2.0 * sh * sh, s = 2.0 * sh * ch;
  constexpr int a = (K + 1) % 3, b = (K + 2) % 3;
  const double pa = pi[a], pb = pi[b];
  pi[a] = c * pa + s * pb;
  pi[b] = -s * pa + c * pb;
  turn_about_body_axis<K>(q, ch, sh);
}

// Free rotation of every body over dt, given the body-frame angular momenta pi[k] = Q_k^T L_k:
// the same five sub-flows as free_rotation (identical arithmetic, so identical results), but each
// sub-flow is applied to all bodies before the next. The bodies are independent, so these staged
// loops let the CPU overlap the long dependency chains of different bodies, which one body at a time
// (a chain of five rotations, each waiting on the previous) cannot. q is not renormalised here.
// `bodies` lists the indices to advance.
inline void free_rotation_all(const std::vector<int>& bodies, std::vector<Eigen::Quaterniond>& q,
                              std::vector<Vec3>& pi, const std::vector<Vec3>& inv_inertia, double dt) {
  const double h = 0.5 * dt;
  for (const int k : bodies) rotate_about_body_axis<0>(h, inv_inertia[k], pi[k], q[k]);
  for (const int k : bodies) rotate_about_body_axis<1>(h, inv_inertia[k], pi[k], q[k]);
  for (const int k : bodies) rotate_about_body_axis<2>(dt, inv_inertia[k], pi[k], q[k]);
  for (const int k : bodies) rotate_about_body_axis<1>(h, inv_inertia[k], pi[k], q[k]);
  for (const int k : bodies) rotate_about_body_axis<0>(h, inv_inertia[k], pi[k], q[k]);
}

// Advances orientation q over dt for world angular momentum L (constant over the free flight);
// `rot` is Q before the step (body -> world), returns nothing, q renormalised. Asymmetric rotor:
// the splitting; symmetric and spherical tops: the exact flow (free_rotation_top).
inline void free_rotation(Eigen::Quaterniond& q, const Eigen::Matrix3d& rot, const Vec3& L, const Vec3& inv_inertia,
                          double dt, RotorSymmetry symmetry = RotorSymmetry::asymmetric) {
  switch (symmetry) {
    case RotorSymmetry::prolate:
      free_rotation_top<RotorSymmetry::prolate>(q, L, rot.col(0).dot(L), inv_inertia, dt);
      q.normalize();
      return;
    case RotorSymmetry::oblate:
      free_rotation_top<RotorSymmetry::oblate>(q, L, rot.col(2).dot(L), inv_inertia, dt);
      q.normalize();
      return;
    case RotorSymmetry::spherical:
      free_rotation_top<RotorSymmetry::spherical>(q, L, 0.0, inv_inertia, dt);
      q.normalize();
      return;
    case RotorSymmetry::asymmetric:
      break;
  }
  Vec3 pi = rot.transpose() * L;
  const double h = 0.5 * dt;
  rotate_about_body_axis<0>(h, inv_inertia, pi, q);
  rotate_about_body_axis<1>(h, inv_inertia, pi, q);
  rotate_about_body_axis<2>(dt, inv_inertia, pi, q);
  rotate_about_body_axis<1>(h, inv_inertia, pi, q);
  rotate_about_body_axis<0>(h, inv_inertia, pi, q);
  q.normalize();
}

}  // namespace sievebench::solver
