// Benchmark (not a test): every registry model fitted to one synthetic run with three classes
// (301 samples each over 10 s, i.i.d. noise 0.5 % of W0) plus the whole undersize; reports wall time
// per run (median over repeats), single thread.
//   usage: fitting_bench [repeats=20] [scenario=weibull|first_order]
// weibull: classes R = exp(-(t/tau)^n) with (tau, n) = (1.5 s, 0.8), (4 s, 0.75), (12 s, 0.7), DEM-like;
// first_order: gaudin_trials example (pure first-order classes): the worst case, where every extended
// model has a non-identifiable extra parameter heading for a bound.

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "fitting/model_registry.h"
#include "tests/fitting/synthetic.h"

using namespace sievebench::fitting;

int main(int argc, char** argv) {
  silence_logging(argv[0]);
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 20;
  const std::string scenario = argc > 2 ? argv[2] : "weibull";
  const ModelInfo& g = find_model("gaudin_trials");
  const std::vector<double> t = testing::time_grid(10.0, 301);
  FitTarget target = testing::make_target(g, g.example_params, t);
  if (scenario == "weibull") {
    const ModelInfo& w = find_model("weibull");
    const double tau[] = {1.5, 4.0, 12.0}, n[] = {0.8, 0.75, 0.7};
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < t.size(); ++i) target.curves[c].remaining[i] = predict(w, {tau[c], n[c]}, t[i]);
  }
  std::printf("scenario %s\n", scenario.c_str());
  std::mt19937_64 rng(99);
  testing::add_gaussian_noise(target, 0.005, rng);
  for (Curve& c : target.curves) {
    for (double& v : c.remaining) v = std::max(0.0, v) * 0.2;  // 0.2 kg per class
    c.initial = 0.2;
  }
  target.curves.push_back(combine_by_mass(target.curves));
  std::vector<std::string> names;
  for (const ModelInfo& m : registry()) names.push_back(m.name);

  for (bool predictive : {true, false}) {
    FitOptions opt;
    opt.predictive = predictive;
    std::vector<double> times, cpu;
    std::vector<FitResult> last;
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      last = fit_models(target, names, opt);
      cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    std::sort(cpu.begin(), cpu.end());
    std::printf("predictive=%d: %zu fits per run (3 classes + undersize, %zu models): wall median %.2f ms (min %.2f, max %.2f); "
                "CPU median %.2f ms (min %.2f)\n",
                predictive ? 1 : 0, last.size(), names.size(), 1e3 * times[times.size() / 2], 1e3 * times.front(),
                1e3 * times.back(), 1e3 * cpu[cpu.size() / 2], 1e3 * cpu.front());
    if (predictive) {
      for (const FitResult& r : last)
        std::printf("  %-20s %-12s %-15s rmse %.5f aicc %9.1f starts %d/%d iters %3d  %.3f ms %s\n", r.model.c_str(),
                    r.curve_label.substr(0, 12).c_str(), std::string(to_string(r.status)).c_str(), r.rmse, r.aicc,
                    r.n_starts_best, r.n_starts, r.iterations, 1e3 * r.wall_time_s, r.message.substr(0, 60).c_str());
    }
  }
  return 0;
}
