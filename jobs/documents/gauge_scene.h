// Gauge scenes: the benchmark scenes G1, G2, G3 (BENCHMARKS.md) as scene documents
// (jobs/documents/gauge_scenes/*.json, layout of scene_json.h), embedded in the binary at build time
// so that `sievebench bench` and the benchmark programs read the same data without the source tree.
//
//   g1  1310 spheres of three classes (3.0 / 4.5 / 7.0 mm: 953 / 282 / 75) on a 60 x 60 mm punched
//       plate (5 mm square holes, 6 mm pitch), k_n = 1e4 N/m, e = 0.5, mu = 0.5, linear 25 Hz / 2 mm /
//       45 deg, settle 0.3 s, vibrate 3 s, dt = 6.76133e-6 s; the imported packing of the LIGGGHTS
//       reference (G1_packing.csv), reference band g1_reference_band().
//   g2  G1 with dumbbell fines and tetrahedral near-size clumps, equal class masses (1/3 of 100.99 g),
//       random sequential addition (seed 1), dt = t_c,min / 20.
//   g3  the large scene: G1's material, plate and motion on a 240 x 240 mm deck (16x the area) with
//       16x each class (15248 / 4512 / 1200 = 20960 spheres), random sequential addition in G1's fill
//       height (same solid fraction per unit area, so the same bed depth), settle 0.3 s, vibrate 0.5 s
//       (the 0.25 and 0.5 s residuals; 3 s would cost 16x G1's run).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/result.h"
#include "solver/scene.h"
#include "solver/simulation.h"

namespace sievebench::jobs {

// "g1", "g2", "g3".
const std::vector<std::string>& gauge_scene_names();

// The scene document of a gauge scene, with a CSV packing already written inline (so it parses
// without files). Throws std::invalid_argument for an unknown name.
nlohmann::json gauge_scene_json(std::string_view name);

// parse_scene(gauge_scene_json(name)).
solver::Scene gauge_scene(std::string_view name);

// Reference band of G1 (LIGGGHTS 3.8.0, 4 runs): mean [min, max] of the remaining mass fraction.
struct BandPoint {
  double t_s;
  std::array<double, 3> mean, lo, hi;  // fines, near, over
};
const std::vector<BandPoint>& g1_reference_band();

struct ResidualAt {
  double t_s = 0.0;                 // requested time; the nearest output sample is used
  std::vector<double> remaining;    // remaining mass fraction per class
};

// One timed run of a scene and the numbers BENCHMARKS.md records.
struct GaugeReport {
  double settle_wall_s = 0.0, settle_cpu_s = 0.0;
  double vibrate_wall_s = 0.0, vibrate_cpu_s = 0.0;
  double particle_steps_per_s = 0.0;   // vibrated phase, per CPU second
  std::int64_t particle_steps = 0;
  std::int64_t sphere_steps = 0;       // free spheres + clump member spheres, vibrated phase
  double sphere_steps_per_s = 0.0;
  std::int64_t pair_steps = 0;         // neighbour-list pairs tested, summed over the vibrated steps
  double mean_coordination = 0.0;      // 2 contacts / spheres, mean over the vibrated output times
  std::int64_t steps = 0;
  std::int64_t neighbor_rebuilds = 0;
  double max_overlap_ratio = 0.0;
  solver::StopReason stop_reason = solver::StopReason::completed;
  std::vector<ResidualAt> residuals;   // at 0.25, 0.5, 1, 1.5, 2, 3 s (those within the run)
  solver::RunResult result;
};

GaugeReport run_gauge(const solver::Scene& scene, const solver::RunHooks& hooks = {});

}  // namespace sievebench::jobs
