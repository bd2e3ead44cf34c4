// Linked-cell Verlet list against the brute-force pair set on a random polydisperse bed.
#include "solver/neighbor/neighbor_list.h"

#include <gtest/gtest.h>

#include <random>

#include "solver/insertion.h"

namespace sievebench::solver {
namespace {

struct Bed {
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<int> cls;
};

// 600 spheres of diameters 1, 3 and 7 mm (size ratio 7) at random, overlapping positions in a
// 40 x 30 x 20 mm box: dense enough for every kind of pair.
Bed random_bed(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Bed b;
  const double radii[3] = {0.5e-3, 1.5e-3, 3.5e-3};
  for (int k = 0; k < 600; ++k) {
    const int c = static_cast<int>(rng() % 3);
    b.x.emplace_back(0.04 * unit_uniform(rng()), 0.03 * unit_uniform(rng()), 0.02 * unit_uniform(rng()));
    b.r.push_back(radii[c]);
    b.cls.push_back(c);
  }
  return b;
}

std::vector<std::pair<int, int>> pairs_of(const NeighborList& nl) {
  std::vector<std::pair<int, int>> out;
  for (const auto& p : nl.pairs()) out.emplace_back(p.i, p.j);
  return out;
}

TEST(SolverNeighborList, MatchesBruteForceOnPolydisperseBed) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const Bed b = random_bed(seed);
    for (const double skin : {0.0, 0.3e-3, 2.0e-3}) {
      NeighborList nl;
      nl.build(b.x, b.r, b.cls, 3, skin);
      const auto expected = brute_force_pairs(b.x, b.r, skin);
      EXPECT_EQ(pairs_of(nl), expected) << "seed " << seed << " skin " << skin;
      EXPECT_FALSE(expected.empty());
      for (const auto& p : nl.pairs()) EXPECT_EQ(p.kind, b.cls[p.i] * 3 + b.cls[p.j]);
    }
  }
}

// A single far-away particle must not break the cell grid (cells are capped, pairs still exact).
TEST(SolverNeighborList, StrayParticle) {
  Bed b = random_bed(7);
  b.x.emplace_back(1.0e3, -2.0e3, 5.0e2);
  b.r.push_back(0.5e-3);
  b.cls.push_back(0);
  NeighborList nl;
  nl.build(b.x, b.r, b.cls, 3, 0.5e-3);
  EXPECT_EQ(pairs_of(nl), brute_force_pairs(b.x, b.r, 0.5e-3));
}

// Histories survive a rebuild for pairs present in both lists, and are zero for new pairs.
TEST(SolverNeighborList, HistorySurvivesRebuild) {
  Bed b = random_bed(4);
  NeighborList nl;
  nl.build(b.x, b.r, b.cls, 3, 1.0e-3);
  for (auto& p : nl.pairs()) {
    p.history = Vec3(p.i, p.j, 1.0);
    p.touching = 1;
  }
  for (auto& x : b.x) x += Vec3(1e-4, -2e-4, 0.5e-4);  // uniform shift: same pairs
  b.x[0] += Vec3(5e-3, 0, 0);                            // particle 0 changes neighbours
  nl.build(b.x, b.r, b.cls, 3, 1.0e-3);
  int kept = 0;
  for (const auto& p : nl.pairs()) {
    if (p.touching) {
      EXPECT_EQ(p.history, Vec3(p.i, p.j, 1.0));
      ++kept;
    } else {
      EXPECT_EQ(p.history, Vec3::Zero());
      EXPECT_EQ(p.i, 0);
    }
  }
  EXPECT_GT(kept, 0);
  EXPECT_EQ(nl.builds(), 2);
}

// Removing particles renumbers monotonically, drops their pairs, keeps the others' histories.
TEST(SolverNeighborList, RemoveRenumbers) {
  const Bed b = random_bed(5);
  NeighborList nl;
  nl.build(b.x, b.r, b.cls, 3, 0.5e-3);
  for (auto& p : nl.pairs()) p.history = Vec3(b.x[p.i].x(), b.x[p.j].x(), 0.0);
  std::vector<int> old_to_new(b.x.size());
  Bed kept;
  int k = 0;
  for (size_t i = 0; i < b.x.size(); ++i) {
    old_to_new[i] = (i % 3 == 1) ? -1 : k++;
    if (old_to_new[i] >= 0) {
      kept.x.push_back(b.x[i]);
      kept.r.push_back(b.r[i]);
      kept.cls.push_back(b.cls[i]);
    }
  }
  nl.remove(old_to_new);
  EXPECT_EQ(pairs_of(nl), brute_force_pairs(kept.x, kept.r, 0.5e-3));
  for (const auto& p : nl.pairs()) EXPECT_EQ(p.history, Vec3(kept.x[p.i].x(), kept.x[p.j].x(), 0.0));
}


// Members of one clump are never paired; members of different bodies and free spheres are.
TEST(SolverNeighborList, SkipsPairsWithinOneBody) {
  const std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(1e-3, 0, 0), Vec3(2e-3, 0, 0), Vec3(3e-3, 0, 0)};
  const std::vector<double> r(4, 1e-3);
  const std::vector<int> cls(4, 0), body{-1, 0, 0, 1};
  NeighborList nl;
  nl.build(x, r, cls, 1, 0.5e-3, &body);
  std::vector<std::pair<int, int>> got;
  for (const auto& e : nl.pairs()) got.emplace_back(e.i, e.j);
  // Cut-off r_i + r_j + skin = 2.5 mm: (0,3) is too far, (1,2) is inside body 0.
  const std::vector<std::pair<int, int>> want{{0, 1}, {0, 2}, {1, 3}, {2, 3}};
  EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace sievebench::solver
