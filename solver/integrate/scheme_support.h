// Shared pieces of the integration schemes (integrator.h): the per-step stability screen, the
// compaction of per-particle scheme state when particles leave the simulation, and the quaternion
// kinematics of a rigid body.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "solver/bodies.h"
#include "solver/integrate/velocity_verlet.h"
#include "solver/particles.h"
#include "solver/types.h"

namespace sievebench::solver {

// Index maps of one Engine::remove_passed call or spatial reordering (Engine::rebuild): `spheres` maps
// old sphere indices to new ones (-1 = removed; free spheres [0, n_free_old) map into [0, n_free_new)),
// `bodies` old body indices to new ones, or is null when no body moves (no bodies, or a reordering of
// free spheres only). Injective on the kept indices; monotone for a removal, a permutation of the
// free spheres for a reordering.
struct Removal {
  const std::vector<int>& spheres;
  int n_free_old = 0;
  const std::vector<int>* bodies = nullptr;
};

// Moves a[k] to a[map[k]] for map[k] >= 0 over k < n (map injective; a removal or a permutation); a
// is resized to the kept count. Arrays shorter than n (scheme state not yet started) are left alone.
template <class T>
void squeeze(std::vector<T>& a, const std::vector<int>& map, int n) {
  if (static_cast<int>(a.size()) != n) return;
  int kept = 0;
  for (int k = 0; k < n; ++k) kept += map[k] >= 0;
  std::vector<T> out(static_cast<size_t>(kept));
  for (int k = 0; k < n; ++k)
    if (map[k] >= 0) out[map[k]] = std::move(a[k]);
  a.swap(out);
}

template <class... A>
void squeeze_spheres(const Removal& r, A&... arrays) {
  (squeeze(arrays, r.spheres, r.n_free_old), ...);
}

template <class... A>
void squeeze_bodies(const Removal& r, A&... arrays) {
  if (r.bodies == nullptr) return;
  const int n = static_cast<int>(r.bodies->size());
  (squeeze(arrays, *r.bodies, n), ...);
}

// Speed screen of sphere i: s^2 = |v|^2 + |w r|^2 (translation and surface spin in quadrature);
// true when s is not finite or not below the limit (same criterion as velocity_verlet.h).
inline bool sphere_too_fast(const ParticleState& p, int i, double speed2_limit) {
  const double s2 = p.v[i].squaredNorm() + p.omega[i].squaredNorm() * (p.radius[i] * p.radius[i]);
  return !(s2 < speed2_limit);
}

// Body k: s^2 = |V|^2 + |w R_bound|^2.
inline bool body_too_fast(const BodyState& b, int k, double speed2_limit) {
  const double s2 = b.v[k].squaredNorm() + b.omega[k].squaredNorm() * (b.bound_radius[k] * b.bound_radius[k]);
  return !(s2 < speed2_limit);
}

// dq/dt = 1/2 q (0, w_b) for the body-frame angular velocity w_b (q: body -> world), as a 4-vector
// (w, x, y, z).
inline Eigen::Vector4d quaternion_rate(const Eigen::Vector4d& q, const Vec3& wb) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return 0.5 * Eigen::Vector4d(-x * wb.x() - y * wb.y() - z * wb.z(), w * wb.x() + y * wb.z() - z * wb.y(),
                               w * wb.y() + z * wb.x() - x * wb.z(), w * wb.z() + x * wb.y() - y * wb.x());
}

inline Eigen::Vector4d as_vector(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
inline Eigen::Quaterniond as_quaternion(const Eigen::Vector4d& v) {
  return Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized();
}

// Sets the pose-derived fields of body k from its orientation q[k] and world angular momentum L[k]
// (rot, omega) and places its members (velocity_verlet.h: positions when `positions`, velocities
// always); returns the largest squared member displacement from x_build (0 without positions).
inline double refresh_body(BodyState& b, int k, ParticleState& p, bool positions) {
  b.rot[k] = b.q[k].toRotationMatrix();
  b.omega[k] = b.world_omega(k);
  return place_members(b, k, p, positions);
}

}  // namespace sievebench::solver
