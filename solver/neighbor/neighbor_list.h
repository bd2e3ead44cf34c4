// Verlet pair list built by linked cells, for polydisperse spheres.
//
// Contract: pairs (i < j), not two members of one clump, with |x_i - x_j| < r_i + r_j + skin, sorted
// by (i, j). Cells have edge >= 2 r_max + skin, so the 27 cells around a particle's cell hold every
// such pair (build_rows scans only those within r_i + r_max + skin of the particle). The list stays
// valid (contains every touching pair) while no two particles have moved more than the skin together
// since the build (|dx_i| + |dx_j| <= skin for every i, j; the owner checks the two largest
// displacements and rebuilds when their sum exceeds the skin). Each entry carries its
// tangential-spring history; a rebuild keeps the history of every pair present in both lists (keyed
// by the pair's indices, which remain stable between rebuilds; remove() renumbers monotonically so
// the keys stay sorted).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "solver/types.h"

namespace sievebench::solver {

struct PairEntry {
  int i = 0;
  int j = 0;
  int kind = 0;      // pair-kind index (class_i * n_classes + class_j)
  int touching = 0;  // 1 while in contact (history meaningful)
  Vec3 history = Vec3::Zero();  // tangential spring xi [m]
};

class NeighborList {
 public:
  // Rebuilds from positions, radii and classes (n_classes for the kind index). With `body` (body
  // index per sphere, -1 = free sphere) pairs of two members of the same rigid body are left out.
  // `threads` > 1 builds the rows in that many contiguous chunks in parallel: the same list. Chunk t
  // is the rows [(*row_first)[t], (*row_first)[t+1]) when `row_first` is given (threads + 1 ordered
  // bounds from 0 to x.size()), else an even split; thread t also writes its chunk's part of the
  // list, so that the rows stay in the cache of the thread that owns those spheres.
  void build(const std::vector<Vec3>& x, const std::vector<double>& radius, const std::vector<int>& size_class,
             int n_classes, double skin, const std::vector<int>* body = nullptr, int threads = 1,
             const std::vector<int>* row_first = nullptr);

  // Drops pairs of removed particles and renumbers: old_to_new[k] = new index, or -1 if removed.
  void remove(const std::vector<int>& old_to_new);

  // Renumbers after a permutation of the particles (old_to_new a permutation): a pair whose order
  // flips becomes (j, i) with its history negated (the spring is j's displacement relative to i
  // then: v_rel and the normal both change sign, contact_geometry.h); the list is sorted again, so
  // that the next build keeps every history.
  void permute(const std::vector<int>& old_to_new);

  std::vector<PairEntry>& pairs() { return pairs_; }
  const std::vector<PairEntry>& pairs() const { return pairs_; }
  std::int64_t builds() const { return builds_; }

 private:
  // Cells: counts per axis, lower corner and width per axis [m] (>= 2 r_max + skin), largest radius.
  struct Grid {
    int nx, ny, nz;
    double lo[3], width[3];
    double r_max;
  };
  struct alignas(32) BinnedSphere {
    double x, y, z, r;
  };
  void build_rows(int a, int b, const std::vector<Vec3>& x, const std::vector<double>& radius,
                  const std::vector<int>& size_class, int n_classes, double skin, const std::vector<int>* body,
                  const Grid& g, std::vector<PairEntry>& out, std::vector<int>& scratch) const;

  std::vector<PairEntry> pairs_;
  std::vector<PairEntry> old_;
  // Per-thread buffers of a threaded build, each on cache lines of its own: a push_back writes the
  // vector's end pointer, and two threads writing one line take turns owning it (false sharing).
  struct alignas(64) ChunkBuffers {
    std::vector<PairEntry> pairs;
    std::vector<int> scratch;
  };
  std::vector<ChunkBuffers> chunks_;
  std::vector<size_t> chunk_at_;
  std::vector<int> cell_of_, cell_start_, order_, scratch_;
  std::vector<BinnedSphere> binned_;  // position and radius of order_[k], k in cell order
  std::int64_t builds_ = 0;
};

// Reference O(N^2) pair set with the same criterion, sorted (for tests).
std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<Vec3>& x, const std::vector<double>& radius,
                                                   double skin);

}  // namespace sievebench::solver
