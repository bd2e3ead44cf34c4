// Frames (solver/simulation.h, capture_frame): what on_frame hooks and snapshots receive.
#include "solver/simulation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

// A dumbbell tumbling in free flight (gravity on, far above the deck) next to a free sphere, after
// 200 steps: every member's frame velocity is its body's velocity field V + w x (x_i - X) at the end
// of the step (not the half-step velocity of the last force evaluation), the free sphere's its own;
// two members of one rigid body have (v_i - v_j) . (x_i - x_j) = 0. Round-off tolerances 1e-12
// relative (a few operations on values of magnitude |V| + |w| |r|).
TEST(SolverSimulation, FrameGivesClumpMembersTheirBodysVelocityField) {
  Scene s = testing::base_scene();
  SizeClass db = s.particles.classes[0];
  db.name = "dumbbells";
  db.shape = DumbbellShape{0.5};
  s.particles.classes.push_back(db);
  s.deck.side_wall_height_m = 0.2;
  PlacedParticle sphere{1, 0, 3.0e-3, 0.01, 0.0, 0.05};
  PlacedParticle clump{2, 1, 3.0e-3, -0.01, 0.0, 0.05};
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  clump.qw = q.w(), clump.qx = q.x(), clump.qy = q.y(), clump.qz = q.z();
  testing::use_packing(s, {sphere, clump});
  Engine e(s, initial_particles(s));
  e.bodies().v[0] = Vec3(0.1, -0.2, 0.3);
  e.bodies().set_omega(0, Vec3(40.0, -25.0, 60.0));
  e.state().v[0] = Vec3(-0.1, 0.05, 0.2);
  e.prepare();
  for (int k = 0; k < 200; ++k) e.step();
  ASSERT_EQ(e.bodies().size(), 1);
  const Frame f = capture_frame(e, 0.123);
  EXPECT_EQ(f.t_s, 0.123);
  ASSERT_EQ(f.id.size(), 3u);
  const auto& b = e.bodies();
  const double scale = b.v[0].norm() + b.omega[0].norm() * b.bound_radius[0];
  for (int i = 0; i < 3; ++i) {
    const Vec3 v(f.vx_m_s[i], f.vy_m_s[i], f.vz_m_s[i]), x(f.x_m[i], f.y_m[i], f.z_m[i]);
    EXPECT_EQ(x, e.state().x[i]);
    const Vec3 w(f.wx_rad_s[i], f.wy_rad_s[i], f.wz_rad_s[i]);
    const Eigen::Quaterniond qf(f.qw[i], f.qx[i], f.qy[i], f.qz[i]);
    if (e.state().body[i] < 0) {
      EXPECT_EQ(v, e.state().v[i]);
      EXPECT_EQ(w, e.state().omega[i]);
      EXPECT_EQ(qf.coeffs(), Eigen::Quaterniond::Identity().coeffs());  // free spheres: identity
      continue;
    }
    EXPECT_EQ(f.id[i], 2);
    // Members carry their body's spin and orientation, exactly (copies).
    EXPECT_EQ(w, b.omega[0]);
    EXPECT_EQ(qf.coeffs(), b.q[0].coeffs());
    EXPECT_NEAR((v - (b.v[0] + b.omega[0].cross(x - b.x[0]))).norm(), 0.0, 1e-12 * scale);
  }
  const Vec3 v1(f.vx_m_s[1], f.vy_m_s[1], f.vz_m_s[1]), v2(f.vx_m_s[2], f.vy_m_s[2], f.vz_m_s[2]);
  const Vec3 x1(f.x_m[1], f.y_m[1], f.z_m[1]), x2(f.x_m[2], f.y_m[2], f.z_m[2]);
  EXPECT_GT((v1 - v2).norm(), 0.01 * scale);  // the body does spin: the check above is not vacuous
  // ... its orientation is not the identity (what free spheres get), so the member check above is
  // not vacuous, and it has turned from its start (|w| ~ 76 rad/s for 200 steps: ~0.1 rad).
  EXPECT_GT(b.q[0].angularDistance(Eigen::Quaterniond::Identity()), 1e-3);
  EXPECT_GT(b.q[0].angularDistance(q), 1e-3);
  EXPECT_NEAR((v1 - v2).dot(x1 - x2), 0.0, 1e-12 * scale * (x1 - x2).norm());
}

}  // namespace
}  // namespace sievebench::solver
