// Linked-cell Verlet list against the brute-force pair set on a random polydisperse bed.
#include "solver/neighbor/neighbor_list.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "solver/insertion.h"

namespace sievebench::solver {
namespace {

struct Bed {
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<int> cls;
  int size() const { return static_cast<int>(x.size()); }
};

// `count` spheres (default 600) of diameters 1, 3 and 7 mm (size ratio 7) at random, overlapping
// positions in a box (default 40 x 30 x 20 mm): dense enough for every kind of pair.
Bed random_bed(std::uint64_t seed, int count = 600, const Vec3& box = Vec3(0.04, 0.03, 0.02)) {
  std::mt19937_64 rng(seed);
  Bed b;
  const double radii[3] = {0.5e-3, 1.5e-3, 3.5e-3};
  for (int k = 0; k < count; ++k) {
    const int c = static_cast<int>(rng() % 3);
    b.x.emplace_back(box.x() * unit_uniform(rng()), box.y() * unit_uniform(rng()), box.z() * unit_uniform(rng()));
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

// The row search skips a neighbour cell when the sphere is farther than r_i + r_max + skin from its
// face (build_rows). Pairs just inside and just outside the cutoff across a face, an edge and a
// corner of a cell, with the upper sphere barely past the face, half way, or almost a whole cutoff
// past it; a small sphere with a small one, with one as large as the largest (their cutoff is then
// the pruning reach) on either side of the face, and both index orders (the row belongs to the lower
// index, so the search from below and from above are both exercised).
TEST(SolverNeighborList, FindsPartnersAcrossCellFacesUpToTheCutoff) {
  const double skin = 0.5e-3, r_small = 0.5e-3, r_max = 3.5e-3;
  // Two anchors fix the grid: extent 74.9 mm, cell >= 2 r_max + skin = 7.5 mm, so 9 cells of
  // 74.9 / 9 mm per axis; the pair straddles the faces at 4 cells from the low corner. 120 fillers
  // along one edge of the box (far from the pair) lift the cap on the cell count (8 n + 64) above
  // 9^3, so that the grid is the one assumed here.
  const double extent = 0.0749, width = extent / 9.0, face = 4.0 * width;
  const std::vector<Vec3> directions{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 0).normalized(),
                                     Vec3(1, 1, 1).normalized()};
  const std::vector<std::pair<double, double>> radii{{r_small, r_small}, {r_small, r_max}, {r_max, r_small}};
  int built = 0;
  for (const auto& [r_low, r_high] : radii) {
    const double cut = r_low + r_high + skin;
    for (const Vec3& dir : directions) {
      for (const double past : {1e-6, 0.5, 1.0 - 1e-6}) {      // upper sphere's distance past the face / cut
        for (const double factor : {1.0 - 1e-9, 1.0 + 1e-9}) {  // 1e-9 of a cutoff: ~1e-12 m, far above round-off
          for (const bool low_first : {true, false}) {
            // The spheres at factor * cut apart along dir, the upper one `past` * factor * cut
            // beyond the face (along dir).
            const Vec3 x_low = Vec3::Constant(face) - (1.0 - past) * cut * factor * dir;
            const Vec3 x_high = x_low + factor * cut * dir;
            Bed b;
            auto add = [&](const Vec3& x, double r) {
              b.x.push_back(x);
              b.r.push_back(r);
              b.cls.push_back(r == r_max ? 1 : 0);
            };
            add(Vec3::Zero(), r_small);
            add(Vec3::Constant(extent), r_max);  // also sets r_max of the grid
            for (int k = 1; k <= 120; ++k) add(Vec3(extent * k / 121.0, 0.0, 0.0), r_small);
            const std::pair<int, int> pair{b.size(), b.size() + 1};
            if (low_first) {
              add(x_low, r_low);
              add(x_high, r_high);
            } else {
              add(x_high, r_high);
              add(x_low, r_low);
            }
            NeighborList nl;
            nl.build(b.x, b.r, b.cls, 2, skin);
            ++built;
            const auto expected = brute_force_pairs(b.x, b.r, skin);
            EXPECT_EQ(pairs_of(nl), expected) << "r " << r_low << " " << r_high << " dir " << dir.transpose()
                                              << " past " << past << " factor " << factor << " low first " << low_first;
            const bool inside = factor < 1.0;
            EXPECT_EQ(std::count(expected.begin(), expected.end(), pair), inside ? 1 : 0);
            // Nothing else reaches the pair: every other pair is between anchors and fillers.
            for (const auto& [i, j] : expected) {
              if (std::make_pair(i, j) != pair) {
                EXPECT_LT(j, pair.first);
              }
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(built, 3 * 5 * 3 * 2 * 2);
}

// Larger and denser polydisperse beds (2000 spheres in a 50 x 50 x 12 mm box: many cells in x and
// y, two in z) with a thin and a wide skin.
TEST(SolverNeighborList, MatchesBruteForceOnDenserBeds) {
  for (const std::uint64_t seed : {11u, 12u, 13u, 14u}) {
    const Bed b = random_bed(seed, 2000, Vec3(0.05, 0.05, 0.012));
    for (const double skin : {0.1e-3, 1.0e-3}) {
      NeighborList nl;
      nl.build(b.x, b.r, b.cls, 3, skin);
      EXPECT_EQ(pairs_of(nl), brute_force_pairs(b.x, b.r, skin)) << "seed " << seed << " skin " << skin;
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
