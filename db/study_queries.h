// Per-job rows of one sweep for speed-versus-accuracy studies (jobs/analysis/study.h): state, failure, and the
// cost columns of the job's run. Residual curves come from load_residual_curves (db/result_store.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

struct StudyJobRow {
  JobId id;
  std::string axes_json;  // {"<json pointer>": value} of the swept values
  std::int64_t seed = 0;
  JobState state = JobState::queued;
  std::optional<std::string> failure_class, last_error;  // jobs.failure_class/last_error (latest attempt)
  // From the job's run (absent until a run is stored).
  std::optional<RunId> run_id;
  std::optional<double> cpu_time_s, wall_time_s;  // settling + vibration, s
  std::optional<std::int64_t> particle_steps;  // Σ over vibration steps of the particles simulated
  std::optional<double> particle_steps_per_s;  // particle_steps / vibration CPU s
  std::optional<double> dt_s;
  // runs.diagnostics_json -> sphere_steps: Σ over vibration steps of the spheres simulated, clump
  // members counted (absent for runs stored before it was recorded).
  std::optional<std::int64_t> sphere_steps;
};

// Every job of the sweep, ordered by id (= expansion order of the first submit). Works on a
// read-only connection.
std::vector<StudyJobRow> list_study_jobs(Connection& c, SweepId sweep);

}  // namespace sievebench::db
