// run_gauge(): one timed run of a gauge scene and the numbers BENCHMARKS.md records.
#pragma once

#include <vector>

#include "solver/result.h"
#include "solver/scene.h"

namespace sievebench::bench {

struct ResidualAt {
  double t_s = 0.0;                 // requested time; the nearest output sample is used
  std::vector<double> remaining;    // remaining mass fraction per class
};

struct BenchReport {
  double settle_wall_s = 0.0, settle_cpu_s = 0.0;
  double vibrate_wall_s = 0.0, vibrate_cpu_s = 0.0;
  double particle_steps_per_s = 0.0;   // vibrated phase, per CPU second
  std::int64_t particle_steps = 0;
  std::int64_t sphere_steps = 0;       // free spheres + clump member spheres, vibrated phase
  double sphere_steps_per_s = 0.0;
  std::int64_t steps = 0;
  std::int64_t neighbor_rebuilds = 0;
  double max_overlap_ratio = 0.0;
  solver::StopReason stop_reason = solver::StopReason::completed;
  std::vector<ResidualAt> residuals;   // at 0.25, 0.5, 1, 1.5, 2, 3 s (those within the run)
  solver::RunResult result;
};

BenchReport run_gauge(const solver::Scene& scene);

}  // namespace sievebench::bench
