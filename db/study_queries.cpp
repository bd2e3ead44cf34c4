#include "db/study_queries.h"

namespace sievebench::db {

std::vector<StudyJobRow> list_study_jobs(Connection& c, SweepId sweep) {
  auto s = c.cached(
      "SELECT j.id, j.axes_json, j.seed, j.state, j.failure_class, j.last_error,"
      " r.id, r.cpu_time_s, r.wall_time_s, r.particle_steps, r.particle_steps_per_s, r.dt_s,"
      " json_extract(r.diagnostics_json, '$.sphere_steps')"
      " FROM jobs j LEFT JOIN runs r ON r.job_id = j.id WHERE j.sweep_id = ?1 ORDER BY j.id");
  s->bind(1, sweep.value);
  std::vector<StudyJobRow> out;
  while (s->step()) {
    StudyJobRow r;
    r.id = JobId{s->column_int64(0)};
    r.axes_json = s->column_text(1);
    r.seed = s->column_int64(2);
    r.state = parse_job_state(s->column_text(3)).value_or(JobState::queued);
    r.failure_class = s->column_optional_text(4);
    r.last_error = s->column_optional_text(5);
    if (auto id = s->column_optional_int64(6)) r.run_id = RunId{*id};
    r.cpu_time_s = s->column_optional_double(7);
    r.wall_time_s = s->column_optional_double(8);
    r.particle_steps = s->column_optional_int64(9);
    r.particle_steps_per_s = s->column_optional_double(10);
    r.dt_s = s->column_optional_double(11);
    r.sphere_steps = s->column_optional_int64(12);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace sievebench::db
