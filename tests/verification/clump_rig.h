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

// Engine with one clump of `shape` (sieve diameter 6 mm) at (0, 0, 0.1) m over a blank deck,
// gravity off, integrated by `kind`, body-frame angular velocity along w_body with |w| = 50 rad/s,
// dt such that |w| dt = w_dt; *period_s = 2 pi / |w|.
inline Engine spinning_clump(const ShapeSpec& shape, IntegratorKind kind, const Vec3& w_body, double w_dt,
                             double* period_s) {
  Scene s = blank_deck_scene(0.5, 0.5, 0.0);
  s.run.integrator = kind;
  use_shape(s, shape, 6.0e-3);
  const double w = 50.0;
  s.run.time_step = FixedTimeStep{w_dt / w};
  s.run.output_interval_s = 1.0;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()));
  use_packing(s, {placed(1, 0, 6.0e-3, Vec3(0.0, 0.0, 0.1), q)});
  s.deck.side_wall_height_m = 0.2;
  Engine e(s, initial_particles(s));
  e.bodies().set_omega(0, e.bodies().q[0] * (w * w_body.normalized()));
  e.prepare();
  *period_s = 2.0 * M_PI / w;
  return e;
}

// Body-frame angular velocity of body k.
inline Vec3 body_omega(const Engine& e, int k) { return e.bodies().q[k].conjugate() * e.bodies().omega[k]; }

}  // namespace sievebench::solver::testing
