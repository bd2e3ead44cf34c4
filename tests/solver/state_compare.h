// Bit-for-bit comparison of two engines' states (threading, removal and reordering tests): every
// per-sphere quantity the next step reads, and the clumps' poses and momenta.
#pragma once

#include <gtest/gtest.h>

#include "solver/engine.h"

namespace sievebench::solver::testing {

// Compacts both engines' arrays first (Engine::state() flushes buried spheres).
inline void expect_bitwise_same_state(Engine& one, Engine& other) {
  const ParticleState &a = one.state(), &b = other.state();
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.id[i], b.id[i]);
    EXPECT_EQ(a.x[i], b.x[i]);
    EXPECT_EQ(a.v[i], b.v[i]);
    EXPECT_EQ(a.omega[i], b.omega[i]);
    EXPECT_EQ(a.force[i], b.force[i]);
    EXPECT_EQ(a.torque[i], b.torque[i]);
    EXPECT_EQ(a.walls[i].n, b.walls[i].n);
    EXPECT_EQ(a.has_walls[i], b.has_walls[i]);
    EXPECT_EQ(a.has_walls[i] != 0, a.walls[i].n > 0);
    for (int w = 0; w < a.walls[i].n; ++w) EXPECT_EQ(a.walls[i].history[w], b.walls[i].history[w]);
  }
  const BodyState &p = one.bodies(), &q = other.bodies();
  ASSERT_EQ(p.size(), q.size());
  for (int k = 0; k < p.size(); ++k) {
    EXPECT_EQ(p.x[k], q.x[k]);
    EXPECT_EQ(p.L[k], q.L[k]);
    EXPECT_EQ(p.q[k].coeffs(), q.q[k].coeffs());
  }
}

}  // namespace sievebench::solver::testing
