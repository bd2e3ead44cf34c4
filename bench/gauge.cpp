#include "bench/gauge.h"

#include <cmath>

#include "solver/simulation.h"

namespace sievebench::bench {

BenchReport run_gauge(const solver::Scene& scene) {
  BenchReport rep;
  rep.result = solver::run(scene);
  const auto& r = rep.result;
  const auto& d = r.diagnostics;
  rep.settle_wall_s = d.settle_wall_s;
  rep.settle_cpu_s = d.settle_cpu_s;
  rep.vibrate_wall_s = d.vibrate_wall_s;
  rep.vibrate_cpu_s = d.vibrate_cpu_s;
  rep.particle_steps_per_s = d.particle_steps_per_s;
  rep.particle_steps = d.particle_steps;
  rep.sphere_steps = d.sphere_steps;
  rep.sphere_steps_per_s = d.sphere_steps_per_s;
  rep.steps = d.steps;
  rep.neighbor_rebuilds = d.neighbor_rebuilds;
  rep.max_overlap_ratio = d.max_overlap_ratio;
  rep.stop_reason = r.stop_reason;
  for (const double t : {0.25, 0.5, 1.0, 1.5, 2.0, 3.0}) {
    if (r.samples.empty() || t > r.samples.back().t_s + 1e-9) break;
    const solver::ResidualSample* best = &r.samples.front();
    for (const auto& s : r.samples)
      if (std::abs(s.t_s - t) < std::abs(best->t_s - t)) best = &s;
    ResidualAt at;
    at.t_s = t;
    for (size_t k = 0; k < r.classes.size(); ++k)
      at.remaining.push_back(r.classes[k].initial_mass_kg > 0.0 ? best->mass_kg[k] / r.classes[k].initial_mass_kg : 0.0);
    rep.residuals.push_back(at);
  }
  return rep;
}

}  // namespace sievebench::bench
