#include "jobs/documents/convert.h"

#include <sstream>

#include <nlohmann/json.hpp>

#include "db/result_store.h"
#include "sievebench/version.h"

namespace sievebench::jobs {

std::string stop_reason_keyword(solver::StopReason reason) {
  switch (reason) {
    case solver::StopReason::completed: return "completed";
    case solver::StopReason::unstable: return "unstable";
    case solver::StopReason::stopped_by_hook: return "stopped_by_hook";
  }
  return "completed";
}

std::string solver_version_text(std::string_view solver) {
  std::string out(kVersion);
  if (solver != "dem") {
    out += '+';
    out += solver;
  }
  return out;
}

db::RunRecord to_run_record(const solver::RunResult& result, const RunProvenance& provenance) {
  db::RunRecord r;
  r.solver_version = solver_version_text(provenance.solver);
  r.git_hash = kGitHash;
  r.stop_reason = stop_reason_keyword(result.stop_reason);
  const solver::Diagnostics& d = result.diagnostics;
  r.settle_wall_s = d.settle_wall_s;
  r.settle_cpu_s = d.settle_cpu_s;
  r.vibrate_wall_s = d.vibrate_wall_s;
  r.vibrate_cpu_s = d.vibrate_cpu_s;
  r.wall_time_s = d.wall_time_s;
  r.cpu_time_s = d.cpu_time_s;
  r.particle_steps = d.particle_steps;
  r.particle_steps_per_s = d.particle_steps_per_s;
  r.n_steps = d.steps;
  r.settle_steps = d.settle_steps;
  r.dt_s = d.dt_s;
  r.min_contact_time_s = d.min_contact_time_s;
  r.max_overlap_ratio = d.max_overlap_ratio;
  r.pass_plane_z_m = d.pass_plane_z_m;
  r.neighbor_rebuilds = d.neighbor_rebuilds;
  r.neighbor_skin_m = d.neighbor_skin_m;
  if (result.instability) {
    r.instability_t_s = result.instability->t_s;
    r.instability_particle_id = result.instability->particle_id;
    r.instability_cause = result.instability->cause;
  }
  r.classes.reserve(result.classes.size());
  for (const solver::ClassSummary& c : result.classes) {
    r.classes.push_back({c.name, c.diameter_m, c.particle_mass_kg, c.initial_count, c.initial_mass_kg});
  }
  r.samples.reserve(result.samples.size());
  for (const solver::ResidualSample& s : result.samples) {
    r.samples.push_back({s.t_s, s.mass_kg, s.count, s.kinetic_energy_j, s.interval_mass_kg, s.interval_count});
  }
  r.intervals.reserve(result.intervals.size());
  for (const solver::IntervalSummary& iv : result.intervals) {
    r.intervals.push_back({iv.size_class, iv.lower_m, iv.upper_m, iv.initial_count, iv.initial_mass_kg});
  }
  r.passages.reserve(result.passages.size());
  for (const solver::PassageEvent& p : result.passages) {
    r.passages.push_back({p.particle_id, p.size_class, p.t_s, std::nullopt});
  }
  nlohmann::json diag = {{"case_key", provenance.case_key},
                         {"seed", provenance.seed},
                         {"solver", provenance.solver},
                         {"worker_id", provenance.worker_id},
                         {"n_samples", result.samples.size()},
                         {"n_passages", result.passages.size()},
                         // Σ over vibration steps of the spheres simulated (clump members counted):
                         // the cost measure of clump-resolution studies (jobs/analysis/study.h).
                         {"sphere_steps", d.sphere_steps}};
  r.diagnostics_json = diag.dump();
  db::validate_run_record(r);
  return r;
}

std::string instability_message(const solver::RunResult& result) {
  if (!result.instability) return "solver reported an instability without details";
  std::ostringstream o;
  o << result.instability->cause << " at t_s=" << result.instability->t_s << ", particle "
    << result.instability->particle_id;
  return o.str();
}

std::string seconds_text(double seconds) {
  std::ostringstream o;
  o.precision(4);
  o << seconds << " s";
  return o.str();
}

}  // namespace sievebench::jobs
