// Spatial reordering of the free spheres (Engine::set_spatial_sort, docs/threading.md): the rule is
// that a sorted run differs from an unsorted one only by the summation order of contact forces, that
// the same schedule gives bitwise the same run, and that outputs keep the original order.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <numbers>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

// 300 spheres of two sizes and 20 dumbbells (members never move in memory) dropped on a still deck,
// friction on, Gear integration (per-sphere scheme memory that has to move with the spheres).
Scene bed() {
  Scene s = testing::mixed_bed(240, 60, 20, 0, 0.03);
  s.run.integrator = IntegratorKind::gear5;
  s.run.seed = 3;
  return s;
}

std::unique_ptr<Engine> stepped(const Scene& s, const std::vector<PlacedParticle>& placed, int every, int steps) {
  auto e = std::make_unique<Engine>(s, placed);
  e->set_spatial_sort(every, 0);
  e->set_blanking_plate(true);
  e->prepare();
  for (int k = 0; k < steps; ++k) e->step();
  return e;
}

TEST(SolverSpatialSort, ReorderedRunMatchesUnsortedToRoundOffAndKeepsOutputOrder) {
  const Scene s = bed();
  const std::vector<PlacedParticle> placed = initial_particles(s);
  const int steps = 1500;  // spheres fall ~0.1 mm per step at most: several rebuilds, many contacts
  const auto plain = stepped(s, placed, 0, steps);
  const auto sorted = stepped(s, placed, 1, steps);
  ASSERT_FALSE(plain->instability());
  ASSERT_FALSE(sorted->instability());
  ASSERT_EQ(plain->spatial_sorts(), 0);
  ASSERT_GT(sorted->spatial_sorts(), 0);
  const ParticleState &a = plain->state(), &b = sorted->state();
  ASSERT_EQ(a.size(), b.size());
  // The sort really moved spheres in memory (else the comparison below is vacuous).
  int moved = 0;
  for (int i = 0; i < b.size(); ++i) moved += b.origin[i] != i;
  ASSERT_GT(moved, 100);
  // Same physics: positions per sphere agree to round-off growth. 1e-9 m after 1500 steps of a
  // contact-rich fall is ~1e-7 of a diameter (differences start at ~1e-19 m, the last bit of a
  // millimetre-scale coordinate, and grow with the contact chaos); a wrong history sign, a lost
  // spring or a mixed-up sphere gives differences of micrometres or more.
  std::map<int, Vec3> by_origin;
  for (int i = 0; i < b.size(); ++i) by_origin[b.origin[i]] = b.x[i];
  double worst = 0.0;
  for (int i = 0; i < a.size(); ++i) worst = std::max(worst, (by_origin.at(a.origin[i]) - a.x[i]).norm());
  EXPECT_LT(worst, 1e-9);
  // Members stay in place: the body's member range is unchanged.
  for (int i = plain->free_spheres(); i < b.size(); ++i) EXPECT_EQ(b.origin[i], a.origin[i]);
  // Frames list spheres in the original order, identically.
  const Frame fa = capture_frame(*plain, 0.0), fb = capture_frame(*sorted, 0.0);
  EXPECT_EQ(fa.id, fb.id);
  EXPECT_EQ(fa.size_class, fb.size_class);
  ASSERT_EQ(fa.x_m.size(), fb.x_m.size());
  for (size_t k = 0; k < fa.x_m.size(); ++k) EXPECT_NEAR(fa.z_m[k], fb.z_m[k], 1e-9);
}

TEST(SolverSpatialSort, SameScheduleGivesBitwiseTheSameRunForAnyThreadCount) {
  const Scene s = bed();
  const std::vector<PlacedParticle> placed = initial_particles(s);
  const auto one = stepped(s, placed, 1, 300);
  auto two = std::make_unique<Engine>(s, placed);
  two->set_spatial_sort(1, 0);
  two->set_threads(2);
  two->set_blanking_plate(true);
  two->prepare();
  for (int k = 0; k < 300; ++k) two->step();
  ASSERT_GT(one->spatial_sorts(), 0);
  EXPECT_EQ(one->spatial_sorts(), two->spatial_sorts());
  const ParticleState &a = one->state(), &b = two->state();
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.origin[i], b.origin[i]);
    EXPECT_EQ(a.x[i], b.x[i]);
    EXPECT_EQ(a.v[i], b.v[i]);
  }
}

// Passages of one step are reported in the original order of the spheres: a row of spheres placed
// below the pass plane in reverse spatial order is removed in the first step in packing order.
TEST(SolverSpatialSort, PassagesOfOneStepAreReportedInOriginalOrder) {
  Scene s = testing::base_scene();
  s.run.threads = 1;
  s.deck.side_wall_height_m = 0.04;
  std::vector<PlacedParticle> placed;
  // Spheres 1..40 high above the deck and in descending x, so a sort reverses them; ...
  for (int k = 0; k < 40; ++k) placed.push_back({k + 1, 0, 3.0e-3, 0.025 - 0.0012 * k, 0.0, 0.02 + 0.004 * (k % 3)});
  testing::use_packing(s, placed);
  Engine e(s, initial_particles(s));
  e.set_spatial_sort(1, 0);
  e.prepare();
  ASSERT_GT(e.spatial_sorts(), 0);
  ASSERT_NE(e.state().origin.front(), 0);
  // ... then all moved below the pass plane at once.
  for (int i = 0; i < e.state().size(); ++i) e.state().x[i].z() = e.pass_plane_z() - 1e-3;
  e.step();
  const auto& removed = e.removed_last_step();
  ASSERT_EQ(removed.size(), 40u);
  for (size_t k = 0; k < removed.size(); ++k) EXPECT_EQ(removed[k].particle_id, static_cast<int>(k) + 1);
}

}  // namespace
}  // namespace sievebench::solver
