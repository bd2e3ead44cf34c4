// Velocity Verlet for spheres as LIGGGHTS `fix nve/sphere`:
//   first_half:  v += dt/2 F/m;  w += dt/2 T/I;  x += dt v
//   (forces at x(t+dt) with the half-step velocities v(t+dt/2), w(t+dt/2) in damping and friction)
//   second_half: v += dt/2 F/m;  w += dt/2 T/I
// Exact for constant acceleration. Orientation is not tracked for spheres.
// Rigid clumps (bodies.h), same kick-drift-kick structure:
//   first_half:  V += dt/2 F/m;  L += dt/2 T;  X += dt V;  q <- free rotation over dt (rigid_rotation.h:
//                the splitting for asymmetric bodies, the exact flow for symmetric and spherical tops)
//                then members x_i = X + Q b_i, v_i = V + w x (Q b_i), w_i = w = Q I^-1 Q^T L
//   second_half: V += dt/2 F/m;  L += dt/2 T;  w from the new L (members are set by the next first_half)
// (T = torque about the centre of mass in the world frame, L the world angular momentum).
// The sphere kernels act on the free spheres [0, n_free) only.
#pragma once

#include <algorithm>
#include <limits>

#include "solver/bodies.h"
#include "solver/integrate/rigid_rotation.h"
#include "solver/particles.h"

namespace sievebench::solver {

struct VelocityVerlet {};

// The two largest squared displacements from x_build seen (0 while fewer were seen): the neighbour
// list stays exact while their square roots sum to at most the skin (Engine::step). Merging in any
// order gives the same values (max and min are exact).
struct TopTwo {
  double first = 0.0, second = 0.0;
  // Branch-free (minsd/maxsd): on a settling bed the order of the displacements is random, and
  // branches on it mispredict. A NaN d2 is never taken (a non-finite state is the stability check's).
  void take(double d2) {
    second = std::max(second, std::min(d2, first));
    first = std::max(first, d2);
  }
  void merge(const TopTwo& o) {
    second = std::max(std::max(second, o.second), std::min(first, o.first));
    first = std::max(first, o.first);
  }
};

// The sphere kernel over [begin, end): the whole range for one thread, a chunk for each of several
// (Engine::step; per-sphere updates, so any chunking gives the same bits). The two largest squared
// displacements from x_build of the range go into `top`, the lowest new centre height z [m] of the
// range into `lowest_z` (non-finite heights are never taken), so that the engine's removal check
// (any z < z_pass) needs no pass of its own over the positions.
inline void first_half_range(ParticleState& p, int begin, int end, double dt, TopTwo& top, double& lowest_z) {
  const double h = 0.5 * dt;
  TopTwo t;
  double low = std::numeric_limits<double>::infinity();
  for (int i = begin; i < end; ++i) {
    p.v[i] += (h * p.inv_mass[i]) * p.force[i];
    p.omega[i] += (h * p.inv_inertia[i]) * p.torque[i];
    p.x[i] += dt * p.v[i];
    t.take((p.x[i] - p.x_build[i]).squaredNorm());
    const double z = p.x[i].z();
    low = z < low ? z : low;
  }
  top = t;
  lowest_z = low;
}

// Returns the index of the first particle in the range whose speed s = sqrt(|v|^2 + |w r|^2)
// (translation and surface spin in quadrature) is not finite or not below sqrt(speed2_limit), or -1.
inline int second_half_range(ParticleState& p, int begin, int end, double dt, double speed2_limit) {
  const double h = 0.5 * dt;
  int bad = -1;
  for (int i = begin; i < end; ++i) {
    p.v[i] += (h * p.inv_mass[i]) * p.force[i];
    p.omega[i] += (h * p.inv_inertia[i]) * p.torque[i];
    const double s2 = p.v[i].squaredNorm() + p.omega[i].squaredNorm() * (p.radius[i] * p.radius[i]);
    if (!(s2 < speed2_limit) && bad < 0) bad = i;
  }
  return bad;
}

// Returns the largest squared displacement from x_build.
inline double first_half(const VelocityVerlet&, ParticleState& p, int n, double dt) {
  TopTwo top;
  double lowest_z = 0.0;
  first_half_range(p, 0, n, dt, top, lowest_z);
  return top.first;
}

inline int second_half(const VelocityVerlet&, ParticleState& p, int n, double dt, double speed2_limit) {
  return second_half_range(p, 0, n, dt, speed2_limit);
}

// Members of a body from its pose held in registers (X, V, w, R; offsets `off`, first member
// `first`): x_i = X + R b_i, v_i = V + w x (R b_i), w_i = w. Returns the largest squared member
// displacement from x_build. Taking the pose by value, not from BodyState, lets the caller skip
// reading back what it has just stored (a 16-byte load across two just-written 16-byte stores
// cannot be store-forwarded and stalls the body loop).
inline double place_members_from(const std::vector<Vec3>& off, int first, const Vec3& X, const Vec3& V,
                                 const Vec3& w, const Eigen::Matrix3d& R, ParticleState& p) {
  double max_d2 = 0.0;
  for (int m = 0, i = first; m < static_cast<int>(off.size()); ++m, ++i) {
    const Vec3 r = R * off[m];
    const Vec3 xi = X + r;
    p.x[i] = xi;
    const double d2 = (xi - p.x_build[i]).squaredNorm();
    max_d2 = d2 > max_d2 ? d2 : max_d2;
    p.v[i] = V + w.cross(r);
    p.omega[i] = w;
  }
  return max_d2;
}

// Members of body k from its stored pose and velocities; positions too when `positions` (returns
// the largest squared member displacement from x_build, else 0).
inline double place_members(const BodyState& b, int k, ParticleState& p, bool positions) {
  const auto& off = b.offsets[b.shape[k]];
  if (positions) return place_members_from(off, b.first[k], b.x[k], b.v[k], b.omega[k], b.rot[k], p);
  for (int m = 0, i = b.first[k]; m < static_cast<int>(off.size()); ++m, ++i) {
    p.v[i] = b.v[k] + b.omega[k].cross(b.rot[k] * off[m]);
    p.omega[i] = b.omega[k];
  }
  return 0.0;
}

namespace vv_detail {

// Orientation, angular velocity and members of the bodies of symmetry S after their rotation over
// the step (q not yet renormalised); returns the largest squared member displacement.
template <RotorSymmetry S>
double pose_group(BodyState& b, ParticleState& p) {
  double max_d2 = 0.0;
  for (const int k : b.by_rotor[static_cast<int>(S)]) {
    // Renormalisation: the step's rotations are unit quaternions to round-off, so |q|^2 = 1 + e with
    // |e| ~ 1e-16, and q (3 - |q|^2)/2 has |q|^2 = 1 - 3 e^2/4 + O(e^3): unit to round-off without
    // the square root and division of normalize() (engine prepare() normalises exactly first).
    const Eigen::Quaterniond q(b.q[k].coeffs() * (0.5 * (3.0 - b.q[k].squaredNorm())));
    b.q[k] = q;
    const Eigen::Matrix3d R = q.toRotationMatrix();
    b.rot[k] = R;
    Vec3 w;
    if constexpr (S == RotorSymmetry::asymmetric) {
      // pi = Q(t+dt)^T L after the sub-flows (they conserve L exactly), so w = Q diag(1/I) pi.
      w = R * b.inv_inertia[k].cwiseProduct(b.pi[k]);
    } else {
      w = top_omega<S>(R, b.L[k], b.inv_inertia[k]);
    }
    b.omega[k] = w;
    const double d2 = place_members_from(b.offsets[b.shape[k]], b.first[k], b.x[k], b.v[k], w, R, p);
    max_d2 = d2 > max_d2 ? d2 : max_d2;
  }
  return max_d2;
}

// Exact free rotation of the symmetric and spherical tops of symmetry S over dt (rot = Q(t)).
template <RotorSymmetry S>
void rotate_tops(BodyState& b, double dt) {
  constexpr int u = unique_axis(S) < 0 ? 0 : unique_axis(S);
  for (const int k : b.by_rotor[static_cast<int>(S)]) {
    const double pi_u = S == RotorSymmetry::spherical ? 0.0 : b.rot[k].col(u).dot(b.L[k]);
    free_rotation_top<S>(b.q[k], b.L[k], pi_u, b.inv_inertia[k], dt);
  }
}

// Second half-step of the bodies of symmetry S; returns the first too fast body or -1. The members
// keep the velocities of the force evaluation (nothing reads them before the next first half-step
// sets them again; solver output takes member velocities from the body, particles.h).
template <RotorSymmetry S>
int kick_group(BodyState& b, double h, double speed2_limit) {
  int bad = -1;
  for (const int k : b.by_rotor[static_cast<int>(S)]) {
    const Vec3 V = b.v[k] + (h * b.inv_mass[k]) * b.force[k];
    b.v[k] = V;
    const Vec3 L = b.L[k] + h * b.torque[k];
    b.L[k] = L;
    const Vec3 w = top_omega<S>(b.rot[k], L, b.inv_inertia[k]);
    b.omega[k] = w;
    const double s2 = V.squaredNorm() + w.squaredNorm() * (b.bound_radius[k] * b.bound_radius[k]);
    if (!(s2 < speed2_limit) && (bad < 0 || k < bad)) bad = k;
  }
  return bad;
}

}  // namespace vv_detail

// Kick and drift of all bodies, then the rotation per symmetry group: asymmetric bodies by the
// splitting staged over the group (rigid_rotation.h, free_rotation_all: each sub-flow applied to
// all of them before the next, so the CPU overlaps their dependency chains; per body the arithmetic
// is that of free_rotation), symmetric and spherical tops by their exact flow; then pose and members.
inline double first_half(const VelocityVerlet&, BodyState& b, ParticleState& p, double dt) {
  using vv_detail::pose_group;
  using vv_detail::rotate_tops;
  const double h = 0.5 * dt;
  const int nb = b.size();
  for (int k = 0; k < nb; ++k) {
    b.v[k] += (h * b.inv_mass[k]) * b.force[k];
    b.L[k] += h * b.torque[k];
    b.x[k] += dt * b.v[k];
  }
  const auto& asym = b.by_rotor[static_cast<int>(RotorSymmetry::asymmetric)];
  if (!asym.empty()) {
    b.pi.resize(static_cast<size_t>(nb));
    for (const int k : asym) b.pi[k] = b.rot[k].transpose() * b.L[k];
    free_rotation_all(asym, b.q, b.pi, b.inv_inertia, dt);
  }
  rotate_tops<RotorSymmetry::prolate>(b, dt);
  rotate_tops<RotorSymmetry::oblate>(b, dt);
  rotate_tops<RotorSymmetry::spherical>(b, dt);
  const double d_a = pose_group<RotorSymmetry::asymmetric>(b, p);
  const double d_p = pose_group<RotorSymmetry::prolate>(b, p);
  const double d_o = pose_group<RotorSymmetry::oblate>(b, p);
  const double d_s = pose_group<RotorSymmetry::spherical>(b, p);
  return std::max(std::max(d_a, d_p), std::max(d_o, d_s));
}

// Returns the index of the first body whose speed sqrt(|V|^2 + |w R_bound|^2) is not finite or not
// below sqrt(speed2_limit), or -1.
inline int second_half(const VelocityVerlet&, BodyState& b, ParticleState&, double dt, double speed2_limit) {
  using vv_detail::kick_group;
  const double h = 0.5 * dt;
  int bad = -1;
  for (const int g : {kick_group<RotorSymmetry::asymmetric>(b, h, speed2_limit),
                      kick_group<RotorSymmetry::prolate>(b, h, speed2_limit),
                      kick_group<RotorSymmetry::oblate>(b, h, speed2_limit),
                      kick_group<RotorSymmetry::spherical>(b, h, speed2_limit)})
    if (g >= 0 && (bad < 0 || g < bad)) bad = g;
  return bad;
}

}  // namespace sievebench::solver
