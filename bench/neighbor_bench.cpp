// neighbor_bench BED [threads] [builds]: times NeighborList::build on the build positions of a saved
// bed (`sievebench simulate SCENE --save-state BED --save-state-at-s T`), the way the engine calls it
// (classes, skin = 0.25 of the smallest diameter, as default_skin), and prints the median of
// `builds` builds (default 40) with the pair count. Each build after the first reuses the previous
// list's histories, as in a run. Side-by-side comparisons of builds: BENCHMARKS.md.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <vector>

#include "solver/neighbor/neighbor_list.h"
#include "solver/saved_state.h"

int main(int argc, char** argv) {
  using namespace sievebench::solver;
  if (argc < 2) {
    std::fprintf(stderr, "usage: neighbor_bench BED [threads] [builds]\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "neighbor_bench: cannot open %s\n", argv[1]);
    return 1;
  }
  const SavedState s = read_saved_state(in, argv[1]);
  const int threads = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
  const int builds = argc > 3 ? std::max(1, std::atoi(argv[3])) : 40;
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<int> cls;
  int n_classes = 0;
  double r_min = std::numeric_limits<double>::infinity();
  for (const auto& p : s.spheres) {
    x.emplace_back(p.x_build[0], p.x_build[1], p.x_build[2]);
    r.push_back(p.radius_m);
    cls.push_back(p.size_class);
    n_classes = std::max(n_classes, p.size_class + 1);
    r_min = std::min(r_min, p.radius_m);
  }
  const double skin = 0.25 * 2.0 * r_min;
  NeighborList nl;
  std::vector<double> t;
  for (int k = 0; k < builds; ++k) {
    const auto a = std::chrono::steady_clock::now();
    nl.build(x, r, cls, n_classes, skin, nullptr, threads);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  const double median = t[t.size() / 2];
  std::printf("spheres %zu threads %d skin_m %.4g pairs %zu median_build_ms %.4f ns_per_sphere %.1f\n", x.size(), threads,
              skin, nl.pairs().size(), 1e3 * median, 1e9 * median / static_cast<double>(x.size()));
  return 0;
}
