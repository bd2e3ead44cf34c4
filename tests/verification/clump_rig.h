// Clump rigs for the verification tests: scenes with one clump class, engines in free space or over
// a blank deck (contact_rig.h).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "tests/verification/contact_rig.h"

namespace sievebench::solver::testing {

// Sets class 0 of `s` to `shape` at sieve diameter d.
inline void use_shape(Scene& s, const ShapeSpec& shape, double d) {
  s.particles.classes[0].shape = shape;
  s.particles.classes[0].diameter_m = d;
}

inline PlacedParticle placed(int id, int cls, double d, const Vec3& x, const Eigen::Quaterniond& q) {
  PlacedParticle p{id, cls, d, x.x(), x.y(), x.z()};
  p.qw = q.w();
  p.qx = q.x();
  p.qy = q.y();
  p.qz = q.z();
  return p;
}

// Body-frame angular velocity of body k.
inline Vec3 body_omega(const Engine& e, int k) { return e.bodies().q[k].conjugate() * e.bodies().omega[k]; }

}  // namespace sievebench::solver::testing
