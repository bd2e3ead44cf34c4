#include "solver/neighbor/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sievebench::solver {

void NeighborList::build(const std::vector<Vec3>& x, const std::vector<double>& radius,
                         const std::vector<int>& size_class, int n_classes, double skin,
                         const std::vector<int>* body, int threads, const std::vector<int>* row_first) {
  ++builds_;
  std::swap(old_, pairs_);
  const int n = static_cast<int>(x.size());
  if (n == 0) {
    pairs_.clear();
    return;
  }
  Vec3 lo = x[0], hi = x[0];
  double r_max = 0.0;
  for (int i = 0; i < n; ++i) {
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
    r_max = std::max(r_max, radius[i]);
  }
  const double cell = 2.0 * r_max + skin;
  // Cell counts per axis; capped so that a stray far particle cannot blow up memory (cells only grow).
  const long long cap = 8LL * n + 64;
  int dims[3];
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1, static_cast<int>(std::min(1.0e6, std::floor((hi[d] - lo[d]) / cell))));
  while (static_cast<long long>(dims[0]) * dims[1] * dims[2] > cap) {
    for (int d = 0; d < 3; ++d) dims[d] = std::max(1, dims[d] / 2);
  }
  double inv[3];
  for (int d = 0; d < 3; ++d) inv[d] = dims[d] / std::max(hi[d] - lo[d], 1e-300);
  const int n_cells = dims[0] * dims[1] * dims[2];
  cell_of_.resize(n);
  cell_start_.assign(n_cells + 1, 0);
  auto coord = [&](int i, int d) { return std::min(dims[d] - 1, static_cast<int>((x[i][d] - lo[d]) * inv[d])); };
  for (int i = 0; i < n; ++i) {
    const int c = (coord(i, 2) * dims[1] + coord(i, 1)) * dims[0] + coord(i, 0);
    cell_of_[i] = c;
    ++cell_start_[c + 1];
  }
  for (int c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);
  scratch_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) order_[scratch_[cell_of_[i]]++] = i;
  // The spheres in cell order, position and radius side by side: the candidate loop of build_rows
  // reads one contiguous 32-byte record per candidate instead of gathering x[j] and radius[j]
  // (with the reach test of build_rows, G3's build 6.4 -> 4.2 ms; BENCHMARKS.md). Same doubles,
  // same arithmetic: the same pairs.
  binned_.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const int j = order_[k];
    binned_[static_cast<size_t>(k)] = {x[j].x(), x[j].y(), x[j].z(), radius[j]};
  }

  Grid g{dims[0], dims[1], dims[2], {}, {}, r_max};
  for (int d = 0; d < 3; ++d) {
    g.lo[d] = lo[d];
    g.width[d] = (hi[d] - lo[d]) / dims[d];
  }
  if (threads <= 1 || n < 2 * threads) {
    pairs_.clear();
    build_rows(0, n, x, radius, size_class, n_classes, skin, body, g, pairs_, scratch_);
    return;
  }
  // Rows in contiguous chunks, one per thread, then concatenated in order: the same list as the
  // serial build (each row is sorted by j and takes its histories from the old list by (i, j)).
  if (row_first) {
    bool ok = static_cast<int>(row_first->size()) == threads + 1 && row_first->front() == 0 && row_first->back() == n;
    for (int t = 0; ok && t < threads; ++t) ok = (*row_first)[t] <= (*row_first)[t + 1];
    if (!ok) throw std::logic_error("NeighborList::build: row chunks do not cover the spheres in order");
  }
  chunks_.resize(static_cast<size_t>(threads));
  chunk_at_.assign(static_cast<size_t>(threads) + 1, 0);
#pragma omp parallel num_threads(threads)
  {
#pragma omp for schedule(static, 1)
    for (int t = 0; t < threads; ++t) {
      ChunkBuffers& buf = chunks_[static_cast<size_t>(t)];
      auto& out = buf.pairs;
      out.clear();
      const int a = row_first ? (*row_first)[t] : static_cast<int>(static_cast<long long>(n) * t / threads);
      const int b = row_first ? (*row_first)[t + 1] : static_cast<int>(static_cast<long long>(n) * (t + 1) / threads);
      build_rows(a, b, x, radius, size_class, n_classes, skin, body, g, out, buf.scratch);
    }
#pragma omp single
    {
      for (int t = 0; t < threads; ++t) chunk_at_[t + 1] = chunk_at_[t] + chunks_[static_cast<size_t>(t)].pairs.size();
      // pairs_ holds the list of two builds ago: resizing constructs only the difference.
      pairs_.resize(chunk_at_[static_cast<size_t>(threads)]);
    }
#pragma omp for schedule(static, 1)
    for (int t = 0; t < threads; ++t)
      std::copy(chunks_[static_cast<size_t>(t)].pairs.begin(), chunks_[static_cast<size_t>(t)].pairs.end(),
                pairs_.begin() + static_cast<std::ptrdiff_t>(chunk_at_[static_cast<size_t>(t)]));
  }
}

// Rows [a, b) of the list, appended to `out`; histories from old_ (sorted by (i, j)).
void NeighborList::build_rows(int a, int b, const std::vector<Vec3>& x, const std::vector<double>& radius,
                              const std::vector<int>& size_class, int n_classes, double skin,
                              const std::vector<int>* body, const Grid& g, std::vector<PairEntry>& out,
                              std::vector<int>& scratch) const {
  const int dims[3] = {g.nx, g.ny, g.nz};
  size_t old_pos = static_cast<size_t>(
      std::lower_bound(old_.begin(), old_.end(), a, [](const PairEntry& e, int i) { return e.i < i; }) - old_.begin());
  const BinnedSphere* const bs = binned_.data();
  const int* const ord = order_.data();
  for (int i = a; i < b; ++i) {
    const int c = cell_of_[i];
    const int cc[3] = {c % dims[0], (c / dims[0]) % dims[1], c / (dims[0] * dims[1])};
    const double xi = x[i].x(), yi = x[i].y(), zi = x[i].z(), ri = radius[i];
    // The neighbour cells that can hold a partner: a pair needs |x_i - x_j| < r_i + r_j + skin <=
    // reach = r_i + r_max + skin (<= the cell width, so never beyond the next cell), so the cell
    // below (above) along an axis is scanned only when sphere i lies within reach of that face.
    // The margin, 1e-9 of a cell, covers the rounding of the binning (~1e-16 of the extent).
    int lo_c[3], hi_c[3];
    for (int d = 0; d < 3; ++d) {
      const double reach = ri + g.r_max + skin + 1e-9 * g.width[d];
      const double face = g.lo[d] + cc[d] * g.width[d];
      lo_c[d] = cc[d] > 0 && x[i][d] - face < reach ? cc[d] - 1 : cc[d];
      hi_c[d] = cc[d] + 1 < dims[d] && face + g.width[d] - x[i][d] < reach ? cc[d] + 1 : cc[d];
    }
    scratch.clear();
    for (int z = lo_c[2]; z <= hi_c[2]; ++z) {
      for (int y = lo_c[1]; y <= hi_c[1]; ++y) {
        // Cells along x are consecutive in the cell index: one range of candidates per (y, z).
        const int row = (z * dims[1] + y) * dims[0];
        const int k_end = cell_start_[row + hi_c[0] + 1];
        for (int k = cell_start_[row + lo_c[0]]; k < k_end; ++k) {
          const int j = ord[k];
          if (j <= i) continue;
          const BinnedSphere& o = bs[k];
          const double cut = ri + o.r + skin;
          // (x_i - x_j).squaredNorm() as Eigen sums it, (dx^2 + dy^2) + dz^2: the same bits.
          const double dx = xi - o.x, dy = yi - o.y, dz = zi - o.z;
          if (dx * dx + dy * dy + dz * dz < cut * cut) scratch.push_back(j);
        }
      }
    }
    if (body && (*body)[i] >= 0) {
      const int bi = (*body)[i];
      scratch.erase(std::remove_if(scratch.begin(), scratch.end(), [&](int j) { return (*body)[j] == bi; }),
                    scratch.end());
    }
    std::sort(scratch.begin(), scratch.end());
    for (const int j : scratch) {
      PairEntry e;
      e.i = i;
      e.j = j;
      e.kind = size_class[i] * n_classes + size_class[j];
      while (old_pos < old_.size() && (old_[old_pos].i < i || (old_[old_pos].i == i && old_[old_pos].j < j))) ++old_pos;
      if (old_pos < old_.size() && old_[old_pos].i == i && old_[old_pos].j == j) {
        e.touching = old_[old_pos].touching;
        e.history = old_[old_pos].history;
      }
      out.push_back(e);
    }
  }
}

void NeighborList::remove(const std::vector<int>& old_to_new) {
  size_t out = 0;
  for (size_t k = 0; k < pairs_.size(); ++k) {
    PairEntry e = pairs_[k];
    const int ni = old_to_new[e.i], nj = old_to_new[e.j];
    if (ni < 0 || nj < 0) continue;
    e.i = ni;
    e.j = nj;
    pairs_[out++] = e;
  }
  pairs_.resize(out);
}

void NeighborList::permute(const std::vector<int>& old_to_new) {
  for (PairEntry& e : pairs_) {
    e.i = old_to_new[e.i];
    e.j = old_to_new[e.j];
    if (e.i > e.j) {
      std::swap(e.i, e.j);
      e.history = -e.history;
    }
  }
  std::sort(pairs_.begin(), pairs_.end(),
            [](const PairEntry& a, const PairEntry& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
}

std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<Vec3>& x, const std::vector<double>& radius,
                                                   double skin) {
  std::vector<std::pair<int, int>> out;
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double cut = radius[i] + radius[j] + skin;
      if ((x[i] - x[j]).squaredNorm() < cut * cut) out.emplace_back(i, j);
    }
  return out;
}

}  // namespace sievebench::solver
