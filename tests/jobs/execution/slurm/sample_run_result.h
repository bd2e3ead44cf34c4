// A RunResult with every field set to a value that is awkward for text round trips (non-terminating
// binary fractions, subnormals, extremes, NaN and infinity), for the jobs/slurm file-format tests.
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "solver/result.h"
#include "tests/support/class_summary.h"

namespace sievebench::jobs::slurm::testing {

using sievebench::testing::sphere_class;

inline solver::RunResult sample_run_result() {
  solver::RunResult r;
  r.classes = {sphere_class("fines", 0.1e-3 / 3.0, 1.234567890123456e-9, 1200, 1200 * 1.234567890123456e-9),
               sphere_class("oversize", 2.0e-3, std::nextafter(4.0e-6, 1.0), 7, 2.8e-5)};
  r.classes[1].volume_equivalent_diameter_m = 2.0e-3 * std::cbrt(0.5);  // a clump: differs from the sieve size
  r.classes[1].member_spheres = 3;
  for (int i = 0; i < 5; ++i) {
    solver::ResidualSample s;
    s.t_s = 0.1 * i;
    s.mass_kg = {1e-6 / (i + 3.0), std::numeric_limits<double>::denorm_min() * (i + 1)};
    s.count = {1200 - 100 * i, 7};
    s.kinetic_energy_j = std::pow(2.0, -60) * (i + 1) / 7.0;
    r.samples.push_back(s);
  }
  r.passages = {{17, 0, 0.013}, {4, 0, 0.1 / 3.0}, {1999, 1, 0.39999999999999997}};
  r.diagnostics.steps = 123456789012LL;
  r.diagnostics.settle_steps = 4000;
  r.diagnostics.dt_s = 2.0e-6 / 3.0;
  r.diagnostics.min_contact_time_s = std::numeric_limits<double>::infinity();
  r.diagnostics.max_overlap_ratio = 0.0123;
  r.diagnostics.settle_wall_s = 1.5;
  r.diagnostics.settle_cpu_s = 1.4999999999999998;
  r.diagnostics.vibrate_wall_s = 10.25;
  r.diagnostics.vibrate_cpu_s = 0.0;
  r.diagnostics.wall_time_s = 11.75;
  r.diagnostics.cpu_time_s = std::numeric_limits<double>::max();
  r.diagnostics.particle_steps = 987654321;
  r.diagnostics.particle_steps_per_s = std::numeric_limits<double>::quiet_NaN();
  r.diagnostics.sphere_steps = 1975308642;
  r.diagnostics.sphere_steps_per_s = 1.0 / 3.0;
  r.diagnostics.pass_plane_z_m = -0.0021;
  r.diagnostics.neighbor_rebuilds = 311;
  r.diagnostics.neighbor_skin_m = 1e-4;
  r.stop_reason = solver::StopReason::unstable;
  r.instability = solver::Instability{0.399, 1999, "overlap 0.31 of radius > 0.25"};
  return r;
}

}  // namespace sievebench::jobs::slurm::testing
