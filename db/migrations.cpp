#include "db/migrations.h"

#include <string>

#include "db/records.h"

namespace sievebench::db {
namespace {

// Version 1: queue + results + fits + analysis views.
//
// Conventions: STRICT tables; times are REAL Unix seconds passed in by the application (never read
// inside SQL: unixepoch('subsec') is NULL on SQLite 3.40); JSON is TEXT checked with json_valid.
// Job states are a CHECK constraint; failure classes live in a lookup table (adding one is a
// migration that inserts a row, no table rebuild) and must match db/records.h kFailureClassNames.
// v_runs.throw_number below: docs/screening-models.md §5.1 (the SQL comment inside the script keeps its
// original text: a migration is never edited).
constexpr std::string_view kV1 = R"sql(
CREATE TABLE failure_classes (
  name TEXT PRIMARY KEY,
  retryable_default INTEGER NOT NULL CHECK (retryable_default IN (0, 1))
) STRICT, WITHOUT ROWID;
INSERT INTO failure_classes (name, retryable_default) VALUES
  ('invalid_scene', 0), ('unstable', 0), ('timeout', 1), ('crash', 1), ('out_of_memory', 1),
  ('lease_expired', 1), ('node_failure', 1), ('missing_result', 1), ('cancelled', 0), ('error', 1);

CREATE TABLE sweeps (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE CHECK (length(name) > 0),
  spec_json TEXT NOT NULL CHECK (json_valid(spec_json)),
  spec_sha TEXT NOT NULL,
  priority INTEGER NOT NULL DEFAULT 0,
  max_attempts INTEGER NOT NULL DEFAULT 3 CHECK (max_attempts >= 1),
  time_limit_s REAL CHECK (time_limit_s IS NULL OR time_limit_s > 0),
  fit_models_json TEXT NOT NULL DEFAULT '[]'
    CHECK (json_valid(fit_models_json) AND json_type(fit_models_json) = 'array'),
  created_at REAL NOT NULL
) STRICT;

CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id) ON DELETE CASCADE,
  case_key TEXT NOT NULL,
  params_json TEXT NOT NULL CHECK (json_valid(params_json)),
  axes_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(axes_json) AND json_type(axes_json) = 'object'),
  seed INTEGER NOT NULL,
  priority INTEGER NOT NULL DEFAULT 0,
  state TEXT NOT NULL DEFAULT 'queued'
    CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
  attempt INTEGER NOT NULL DEFAULT 0 CHECK (attempt >= 0),
  max_attempts INTEGER NOT NULL DEFAULT 3 CHECK (max_attempts >= 1),
  time_limit_s REAL CHECK (time_limit_s IS NULL OR time_limit_s > 0),
  run_after REAL NOT NULL DEFAULT 0,
  leased_by TEXT,
  leased_until REAL,
  heartbeat_at REAL,
  progress REAL CHECK (progress IS NULL OR (progress >= 0 AND progress <= 1)),
  last_error TEXT,
  failure_class TEXT REFERENCES failure_classes(name),
  created_at REAL NOT NULL,
  finished_at REAL,
  UNIQUE (sweep_id, case_key),
  -- a lease exists exactly while running: cancelling/finishing clears it, so the fence fails
  CHECK ((state = 'running') = (leased_by IS NOT NULL AND leased_until IS NOT NULL)),
  CHECK (state <> 'failed' OR failure_class IS NOT NULL),
  CHECK (state <> 'running' OR attempt >= 1)
) STRICT;
CREATE INDEX jobs_claim ON jobs (state, priority DESC, id) WHERE state = 'queued';
CREATE INDEX jobs_lease ON jobs (leased_until) WHERE state = 'running';
CREATE INDEX jobs_sweep_state ON jobs (sweep_id, state);
CREATE INDEX jobs_failed ON jobs (failure_class) WHERE state = 'failed';

CREATE TABLE attempts (
  job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  n INTEGER NOT NULL CHECK (n >= 1),
  backend TEXT NOT NULL,
  external_id TEXT,
  worker_id TEXT NOT NULL,
  host TEXT,
  pid INTEGER,
  started_at REAL NOT NULL,
  ended_at REAL,
  outcome TEXT NOT NULL DEFAULT 'running'
    CHECK (outcome IN ('running', 'done', 'failed', 'released', 'cancelled')),
  failure_class TEXT REFERENCES failure_classes(name),
  message TEXT,
  exit_code INTEGER,
  signal INTEGER,
  log_path TEXT,
  PRIMARY KEY (job_id, n),
  CHECK ((outcome = 'running') = (ended_at IS NULL))
) STRICT, WITHOUT ROWID;
CREATE INDEX attempts_open ON attempts (job_id) WHERE outcome = 'running';

-- AUTOINCREMENT: a rerun replaces a run row; its id is never handed out again (exports stay unambiguous)
CREATE TABLE runs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  job_id INTEGER NOT NULL UNIQUE REFERENCES jobs(id) ON DELETE CASCADE,
  attempt INTEGER NOT NULL,
  solver_version TEXT NOT NULL,
  git_hash TEXT NOT NULL,
  case_key TEXT NOT NULL,
  seed INTEGER NOT NULL,
  stop_reason TEXT NOT NULL CHECK (stop_reason IN ('completed', 'unstable', 'stopped_by_hook')),
  n_classes INTEGER NOT NULL,
  n_particles INTEGER NOT NULL,
  settle_wall_s REAL NOT NULL,
  settle_cpu_s REAL NOT NULL,
  vibrate_wall_s REAL NOT NULL,
  vibrate_cpu_s REAL NOT NULL,
  wall_time_s REAL NOT NULL,
  cpu_time_s REAL NOT NULL,
  particle_steps INTEGER NOT NULL,
  particle_steps_per_s REAL NOT NULL,
  n_steps INTEGER NOT NULL,
  settle_steps INTEGER NOT NULL,
  dt_s REAL NOT NULL,
  min_contact_time_s REAL NOT NULL,
  max_overlap_ratio REAL NOT NULL,
  pass_plane_z_m REAL NOT NULL,
  neighbor_rebuilds INTEGER NOT NULL,
  neighbor_skin_m REAL NOT NULL,
  instability_t_s REAL,
  instability_particle_id INTEGER,
  instability_cause TEXT,
  diagnostics_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(diagnostics_json)),
  created_at REAL NOT NULL,
  FOREIGN KEY (job_id, attempt) REFERENCES attempts(job_id, n)
) STRICT;

CREATE TABLE size_classes (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  size_class INTEGER NOT NULL CHECK (size_class >= 0),
  name TEXT NOT NULL,
  diameter_m REAL NOT NULL CHECK (diameter_m > 0),
  particle_mass_kg REAL NOT NULL CHECK (particle_mass_kg >= 0),
  initial_count INTEGER NOT NULL CHECK (initial_count >= 0),
  initial_mass_kg REAL NOT NULL CHECK (initial_mass_kg >= 0),
  PRIMARY KEY (run_id, size_class)
) STRICT, WITHOUT ROWID;

-- remaining (not yet passed) mass and count of a class at t_s (t = 0: blanking plate removed)
CREATE TABLE residual_samples (
  run_id INTEGER NOT NULL,
  size_class INTEGER NOT NULL,
  t_s REAL NOT NULL,
  mass_kg REAL NOT NULL CHECK (mass_kg >= 0),
  count INTEGER NOT NULL CHECK (count >= 0),
  PRIMARY KEY (run_id, size_class, t_s),
  FOREIGN KEY (run_id, size_class) REFERENCES size_classes(run_id, size_class) ON DELETE CASCADE
) STRICT, WITHOUT ROWID;

-- kinetic energy (translational + rotational) of the remaining particles, lab frame
CREATE TABLE run_energy (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  t_s REAL NOT NULL,
  kinetic_energy_j REAL NOT NULL,
  PRIMARY KEY (run_id, t_s)
) STRICT, WITHOUT ROWID;

-- a particle passes once: its centre dropped below the pass plane (runs.pass_plane_z_m)
CREATE TABLE passage_events (
  run_id INTEGER NOT NULL,
  particle_id INTEGER NOT NULL,
  size_class INTEGER NOT NULL,
  t_s REAL NOT NULL,
  deck_contacts INTEGER CHECK (deck_contacts IS NULL OR deck_contacts >= 0),
  PRIMARY KEY (run_id, particle_id),
  FOREIGN KEY (run_id, size_class) REFERENCES size_classes(run_id, size_class) ON DELETE CASCADE
) STRICT, WITHOUT ROWID;

CREATE TABLE fits (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  scope INTEGER NOT NULL CHECK (scope >= -1),
  model TEXT NOT NULL,
  status TEXT NOT NULL,
  message TEXT NOT NULL DEFAULT '',
  params_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(params_json)),
  std_errors_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(std_errors_json)),
  se_method TEXT NOT NULL DEFAULT '',
  extra_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(extra_json)),
  n_points INTEGER NOT NULL,
  sse REAL,
  rmse REAL,
  max_abs_err REAL,
  r2 REAL,
  aicc REAL,
  bic REAL,
  t50_rel_err REAL,
  t90_rel_err REAL,
  predictive_rmse REAL,
  iterations INTEGER NOT NULL,
  wall_time_s REAL NOT NULL,
  fitted_at REAL NOT NULL,
  UNIQUE (run_id, scope, model)
) STRICT;

-- One row per run: results next to the job's key scene parameters (scene JSON keys of
-- jobs/scene_json: variant objects carry a "type" keyword; angles in degrees).
-- throw_number = A (2 pi f)^2 sin(beta) / (g cos(alpha)) for linear motion (screening-models.md).
CREATE VIEW v_runs AS
SELECT
  r.id AS run_id, j.id AS job_id, s.id AS sweep_id, s.name AS sweep_name, j.case_key, j.seed,
  r.attempt, r.solver_version, r.git_hash, r.stop_reason, r.n_classes, r.n_particles,
  r.wall_time_s, r.cpu_time_s, r.settle_wall_s, r.vibrate_wall_s, r.n_steps, r.dt_s,
  r.particle_steps_per_s, r.min_contact_time_s, r.max_overlap_ratio, r.pass_plane_z_m,
  r.instability_cause, r.created_at,
  json_extract(j.params_json, '$.name') AS scene_name,
  json_extract(j.params_json, '$.gravity_m_s2') AS gravity_m_s2,
  json_extract(j.params_json, '$.particles.density_kg_m3') AS density_kg_m3,
  json_extract(j.params_json, '$.particles.total_mass_kg') AS total_mass_kg,
  json_extract(j.params_json, '$.material.particle_particle.restitution') AS pp_restitution,
  json_extract(j.params_json, '$.material.particle_particle.friction') AS pp_friction,
  json_extract(j.params_json, '$.material.particle_particle.rolling_friction') AS pp_rolling_friction,
  json_extract(j.params_json, '$.material.particle_wall.restitution') AS pw_restitution,
  json_extract(j.params_json, '$.material.particle_wall.friction') AS pw_friction,
  json_extract(j.params_json, '$.material.particle_wall.rolling_friction') AS pw_rolling_friction,
  json_extract(j.params_json, '$.deck.length_m') AS deck_length_m,
  json_extract(j.params_json, '$.deck.width_m') AS deck_width_m,
  json_extract(j.params_json, '$.deck.thickness_m') AS deck_thickness_m,
  json_extract(j.params_json, '$.deck.inclination_deg') AS inclination_deg,
  json_extract(j.params_json, '$.deck.surface.type') AS deck_surface,
  json_extract(j.params_json, '$.deck.surface.aperture_m') AS aperture_m,
  json_extract(j.params_json, '$.deck.surface.bar_width_m') AS bar_width_m,
  json_extract(j.params_json, '$.deck.surface.hole') AS hole,
  json_extract(j.params_json, '$.deck.surface.wire_diameter_m') AS wire_diameter_m,
  json_extract(j.params_json, '$.motion.type') AS motion_type,
  json_extract(j.params_json, '$.motion.frequency_hz') AS frequency_hz,
  json_extract(j.params_json, '$.motion.amplitude_m') AS amplitude_m,
  json_extract(j.params_json, '$.motion.stroke_angle_deg') AS stroke_angle_deg,
  json_extract(j.params_json, '$.motion.radius_m') AS radius_m,
  json_extract(j.params_json, '$.motion.major_amplitude_m') AS major_amplitude_m,
  json_extract(j.params_json, '$.motion.minor_amplitude_m') AS minor_amplitude_m,
  json_extract(j.params_json, '$.motion.angle_deg') AS motion_angle_deg,
  json_extract(j.params_json, '$.motion.amplitude_m')
    * power(2 * pi() * json_extract(j.params_json, '$.motion.frequency_hz'), 2)
    * sin(radians(json_extract(j.params_json, '$.motion.stroke_angle_deg')))
    / (coalesce(json_extract(j.params_json, '$.gravity_m_s2'), 9.81)
       * cos(radians(coalesce(json_extract(j.params_json, '$.deck.inclination_deg'), 0)))) AS throw_number,
  json_extract(j.params_json, '$.run.settle_time_s') AS settle_time_s,
  json_extract(j.params_json, '$.run.simulated_time_s') AS simulated_time_s,
  json_extract(j.params_json, '$.run.output_interval_s') AS output_interval_s,
  j.axes_json, j.params_json
FROM runs r
JOIN jobs j ON j.id = r.job_id
JOIN sweeps s ON s.id = j.sweep_id;

-- Long format: one row per job and swept JSON pointer (axis_value keeps its JSON type).
CREATE VIEW v_run_axes AS
SELECT j.id AS job_id, r.id AS run_id, j.sweep_id, s.name AS sweep_name, j.state, j.seed,
       a.key AS axis_path, a.value AS axis_value
FROM jobs j
JOIN sweeps s ON s.id = j.sweep_id
LEFT JOIN runs r ON r.job_id = j.id
JOIN json_each(j.axes_json) a;

CREATE VIEW v_residuals AS
SELECT rs.run_id, r.job_id, rs.size_class, c.name AS class_name, c.diameter_m, rs.t_s,
       rs.mass_kg, rs.count, c.initial_mass_kg, c.initial_count,
       CASE WHEN c.initial_mass_kg > 0 THEN rs.mass_kg / c.initial_mass_kg END AS remaining_fraction,
       CASE WHEN c.initial_count > 0 THEN CAST(rs.count AS REAL) / c.initial_count END AS remaining_count_fraction,
       e.kinetic_energy_j
FROM residual_samples rs
JOIN size_classes c ON c.run_id = rs.run_id AND c.size_class = rs.size_class
JOIN runs r ON r.id = rs.run_id
LEFT JOIN run_energy e ON e.run_id = rs.run_id AND e.t_s = rs.t_s;

CREATE VIEW v_fits AS
SELECT f.id AS fit_id, f.run_id, r.job_id, j.sweep_id, s.name AS sweep_name, j.case_key, j.seed,
       f.scope, c.name AS class_name, c.diameter_m, f.model, f.status, f.message,
       f.params_json, f.std_errors_json, f.se_method, f.n_points, f.sse, f.rmse, f.max_abs_err, f.r2,
       f.aicc, f.bic, f.t50_rel_err, f.t90_rel_err, f.predictive_rmse, f.iterations, f.wall_time_s,
       f.fitted_at, j.axes_json
FROM fits f
JOIN runs r ON r.id = f.run_id
JOIN jobs j ON j.id = r.job_id
JOIN sweeps s ON s.id = j.sweep_id
LEFT JOIN size_classes c ON c.run_id = f.run_id AND c.size_class = f.scope;

-- Long format of fitted parameters: one row per fit and parameter, with its standard error.
CREATE VIEW v_fit_params AS
SELECT f.id AS fit_id, f.run_id, f.scope, f.model, f.status, p.key AS param, p.value AS value,
       json_extract(f.std_errors_json, '$."' || p.key || '"') AS std_error
FROM fits f
JOIN json_each(f.params_json) p;

-- Failed jobs with their reason, one row per attempt (history kept across reruns).
CREATE VIEW v_failures AS
SELECT j.id AS job_id, j.sweep_id, s.name AS sweep_name, j.case_key, j.axes_json,
       j.failure_class AS job_failure_class, j.last_error, j.attempt AS attempts_used, j.max_attempts,
       j.finished_at, a.n AS attempt, a.outcome, a.failure_class AS attempt_failure_class,
       a.message AS attempt_message, a.exit_code, a.signal, a.backend, a.external_id, a.worker_id,
       a.host, a.started_at, a.ended_at
FROM jobs j
JOIN sweeps s ON s.id = j.sweep_id
LEFT JOIN attempts a ON a.job_id = j.id
WHERE j.state = 'failed';
)sql";

// Hardening: fitting is part of finishing a job. db::complete marks the new run fits_pending and
// leases its fitting to the completing worker (fit_leased_by/_until, the job's lease); the fitting
// stage clears the mark once the sweep's models are written. A worker killed in between leaves the
// mark: another worker claims it after the fit lease (db::claim_pending_fit) and fits the run.
// Runs of older databases that have no fit row at all are pending from here on.
constexpr std::string_view kHardening = R"sql(
ALTER TABLE runs ADD COLUMN fits_pending INTEGER NOT NULL DEFAULT 0 CHECK (fits_pending IN (0, 1));
ALTER TABLE runs ADD COLUMN fit_leased_by TEXT;
ALTER TABLE runs ADD COLUMN fit_leased_until REAL;
UPDATE runs SET fits_pending = 1 WHERE NOT EXISTS (SELECT 1 FROM fits f WHERE f.run_id = runs.id);
CREATE INDEX runs_fits_pending ON runs (fit_leased_until) WHERE fits_pending = 1;
)sql";

// Parameter spread over replicates: runs whose scenes differ only in /run/seed are one operating point
// (json_remove of the seed from the canonical scene text). Per (sweep, point, scope, model, parameter)
// over the usable fits (ok, at_bound, ambiguous): the mean over seeds, the seed-to-seed sample
// standard deviation, and the mean Wald standard error the fits report. seed_sd well above
// mean_wald_se says the Wald SE understates the real uncertainty (cumulative-count residuals are
// autocorrelated). `sievebench rank` shows the same with the median SE.
constexpr std::string_view kParameterSpreadView = R"sql(
CREATE VIEW v_parameter_spread AS
SELECT j.sweep_id, s.name AS sweep_name, min(j.axes_json) AS axes_json, f.scope, f.model, p.key AS param,
       count(*) AS n_seeds, avg(p.value) AS mean,
       CASE WHEN count(*) >= 2
            THEN sqrt(max(0.0, (sum(p.value * p.value) - sum(p.value) * sum(p.value) / count(*)) / (count(*) - 1)))
       END AS seed_sd,
       avg(json_extract(f.std_errors_json, '$."' || p.key || '"')) AS mean_wald_se,
       json_remove(j.params_json, '$.run.seed') AS point_json
FROM fits f
JOIN runs r ON r.id = f.run_id
JOIN jobs j ON j.id = r.job_id
JOIN sweeps s ON s.id = j.sweep_id
JOIN json_each(f.params_json) p
WHERE f.status IN ('ok', 'at_bound', 'ambiguous') AND p.type IN ('real', 'integer')
GROUP BY j.sweep_id, json_remove(j.params_json, '$.run.seed'), f.scope, f.model, p.key;
)sql";

// Failure vocabulary: the failure_classes rows are generated from db/records.h kFailureClasses (the
// one definition of the classes every backend records), with each class's meaning as a column. An
// upsert, so the rows of version 1 get their meaning and the table's retry policy (timeout is not
// retried: a deterministic run without checkpoints would stop at the same limit again).
std::string failure_vocabulary_sql() {
  auto quoted = [](std::string_view text) {
    std::string out = "'";
    for (char ch : text) out += ch == '\'' ? std::string("''") : std::string(1, ch);
    return out + "'";
  };
  std::string sql =
      "ALTER TABLE failure_classes ADD COLUMN meaning TEXT NOT NULL DEFAULT '';\n"
      "INSERT INTO failure_classes (name, retryable_default, meaning) VALUES\n";
  for (std::size_t i = 0; i < kFailureClasses.size(); ++i) {
    const FailureClassInfo& f = kFailureClasses[i];
    sql += "  (" + quoted(f.name) + ", " + (f.retryable ? "1" : "0") + ", " + quoted(f.meaning) + ")" +
           (i + 1 < kFailureClasses.size() ? ",\n" : "\n");
  }
  sql += "ON CONFLICT (name) DO UPDATE SET retryable_default = excluded.retryable_default, meaning = excluded.meaning;\n";
  return sql;
}

// Shared settle (jobs/documents/settle_group.h, docs/shared-settle.md): a sweep with "settle": "shared"
// settles once per packing group. A settles row is the settle of one group (group_hash: the hash of
// the scene without the fields the settle does not read), a unit of work with its own lease, attempts
// and failure like a job; its bed (solver/saved_state.h text) is stored here once it is done. A job of
// such a sweep names its settle (jobs.settle_id) and is not claimable before the bed exists; its run
// records the group it started from (runs.settle_group, NULL for a job that settled itself).
constexpr std::string_view kSharedSettle = R"sql(
CREATE TABLE settles (
  id INTEGER PRIMARY KEY,
  group_hash TEXT NOT NULL UNIQUE CHECK (length(group_hash) > 0),
  scene_json TEXT NOT NULL CHECK (json_valid(scene_json)),
  state TEXT NOT NULL DEFAULT 'queued' CHECK (state IN ('queued', 'running', 'done', 'failed')),
  attempt INTEGER NOT NULL DEFAULT 0 CHECK (attempt >= 0),
  max_attempts INTEGER NOT NULL DEFAULT 3 CHECK (max_attempts >= 1),
  time_limit_s REAL CHECK (time_limit_s IS NULL OR time_limit_s > 0),
  run_after REAL NOT NULL DEFAULT 0,
  leased_by TEXT,
  leased_until REAL,
  heartbeat_at REAL,
  failure_class TEXT REFERENCES failure_classes(name),
  last_error TEXT,
  bed_text TEXT,
  bed_sha TEXT,
  solver_version TEXT,
  settle_wall_s REAL,
  settle_cpu_s REAL,
  settle_steps INTEGER,
  created_at REAL NOT NULL,
  finished_at REAL,
  CHECK ((state = 'done') = (bed_text IS NOT NULL))
) STRICT;
CREATE INDEX settles_ready ON settles (state, run_after);
CREATE INDEX settles_lease ON settles (leased_until) WHERE state = 'running';
ALTER TABLE jobs ADD COLUMN settle_id INTEGER REFERENCES settles(id);
CREATE INDEX jobs_settle ON jobs (settle_id, state) WHERE settle_id IS NOT NULL;
ALTER TABLE runs ADD COLUMN settle_group TEXT;
)sql";

// Sieve intervals (docs/size-distributions.md): with /output/sieve_intervals_m a run reports the
// residual of each (class, interval [lower_m, upper_m)); they are stored next to the class curves,
// written in the same transaction as the run, and add up to their class's residual at every sample
// (db::validate_run_record). sieve_intervals.interval is the index in the run's class-major list.
//
// Their fits live in their own table, interval_fits, keyed (run_id, interval, model), rather than in
// fits: fits.scope is a class index or -1 under UNIQUE (run_id, scope, model) and CHECK (scope >= -1),
// so an interval fit there would need a scope range of its own (colliding with class indices one
// day) or a rebuild of fits and of the views on it. A separate table can never collide with a class
// scope, and every query of class fits (list_fits, v_fits, v_parameter_spread, runs_missing_fits)
// keeps its result. Same columns as fits; interval = -1 (db::kIntervalJoint) is a joint fit over all
// intervals of the run (gaudin_trials), so it references runs only.
constexpr std::string_view kSieveIntervals = R"sql(
CREATE TABLE sieve_intervals (
  run_id INTEGER NOT NULL,
  interval INTEGER NOT NULL CHECK (interval >= 0),
  size_class INTEGER NOT NULL,
  lower_m REAL NOT NULL CHECK (lower_m >= 0),
  upper_m REAL NOT NULL,
  initial_count INTEGER NOT NULL CHECK (initial_count >= 0),
  initial_mass_kg REAL NOT NULL CHECK (initial_mass_kg >= 0),
  PRIMARY KEY (run_id, interval),
  CHECK (upper_m > lower_m),
  FOREIGN KEY (run_id, size_class) REFERENCES size_classes(run_id, size_class) ON DELETE CASCADE
) STRICT, WITHOUT ROWID;
CREATE INDEX sieve_intervals_class ON sieve_intervals (run_id, size_class);

-- remaining mass and count of the interval's particles at t_s (as residual_samples for a class)
CREATE TABLE interval_samples (
  run_id INTEGER NOT NULL,
  interval INTEGER NOT NULL,
  t_s REAL NOT NULL,
  mass_kg REAL NOT NULL CHECK (mass_kg >= 0),
  count INTEGER NOT NULL CHECK (count >= 0),
  PRIMARY KEY (run_id, interval, t_s),
  FOREIGN KEY (run_id, interval) REFERENCES sieve_intervals(run_id, interval) ON DELETE CASCADE
) STRICT, WITHOUT ROWID;

CREATE TABLE interval_fits (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  interval INTEGER NOT NULL CHECK (interval >= -1),
  model TEXT NOT NULL,
  status TEXT NOT NULL,
  message TEXT NOT NULL DEFAULT '',
  params_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(params_json)),
  std_errors_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(std_errors_json)),
  se_method TEXT NOT NULL DEFAULT '',
  extra_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(extra_json)),
  n_points INTEGER NOT NULL,
  sse REAL,
  rmse REAL,
  max_abs_err REAL,
  r2 REAL,
  aicc REAL,
  bic REAL,
  t50_rel_err REAL,
  t90_rel_err REAL,
  predictive_rmse REAL,
  iterations INTEGER NOT NULL,
  wall_time_s REAL NOT NULL,
  fitted_at REAL NOT NULL,
  UNIQUE (run_id, interval, model)
) STRICT;

CREATE VIEW v_interval_residuals AS
SELECT s.run_id, r.job_id, s.interval, i.size_class, c.name AS class_name, i.lower_m, i.upper_m, s.t_s,
       s.mass_kg, s.count, i.initial_mass_kg, i.initial_count,
       CASE WHEN i.initial_mass_kg > 0 THEN s.mass_kg / i.initial_mass_kg END AS remaining_fraction,
       CASE WHEN i.initial_count > 0 THEN CAST(s.count AS REAL) / i.initial_count END AS remaining_count_fraction
FROM interval_samples s
JOIN sieve_intervals i ON i.run_id = s.run_id AND i.interval = s.interval
JOIN size_classes c ON c.run_id = i.run_id AND c.size_class = i.size_class
JOIN runs r ON r.id = s.run_id;

CREATE VIEW v_interval_fits AS
SELECT f.id AS fit_id, f.run_id, r.job_id, j.sweep_id, s.name AS sweep_name, j.case_key, j.seed,
       f.interval, i.size_class, c.name AS class_name, i.lower_m, i.upper_m, f.model, f.status, f.message,
       f.params_json, f.std_errors_json, f.se_method, f.n_points, f.sse, f.rmse, f.max_abs_err, f.r2,
       f.aicc, f.bic, f.t50_rel_err, f.t90_rel_err, f.predictive_rmse, f.iterations, f.wall_time_s,
       f.fitted_at, j.axes_json
FROM interval_fits f
JOIN runs r ON r.id = f.run_id
JOIN jobs j ON j.id = r.job_id
JOIN sweeps s ON s.id = j.sweep_id
LEFT JOIN sieve_intervals i ON i.run_id = f.run_id AND i.interval = f.interval
LEFT JOIN size_classes c ON c.run_id = i.run_id AND c.size_class = i.size_class;
)sql";

const std::vector<std::string_view>& scripts() {
  static const std::string failure_vocabulary = failure_vocabulary_sql();
  static const std::vector<std::string_view> all{kV1, kHardening, kParameterSpreadView, failure_vocabulary,
                                                     kSharedSettle, kSieveIntervals};
  return all;
}

}  // namespace

const std::vector<std::string_view>& migration_scripts() { return scripts(); }

int latest_schema_version() { return static_cast<int>(scripts().size()); }

int schema_version(Connection& c) {
  auto st = c.cached("PRAGMA user_version");
  st->step();
  return st->column_int(0);
}

int migrate(Connection& c) {
  const int latest = latest_schema_version();
  for (;;) {
    ImmediateTransaction tx(c);  // re-read under the write lock: concurrent migrators serialise here
    const int v = schema_version(c);
    if (v > latest) {
      throw DbError(1, "database schema version " + std::to_string(v) + " is newer than this build (" +
                           std::to_string(latest) + ")");
    }
    if (v == latest) {
      tx.commit();
      return v;
    }
    c.exec(scripts()[static_cast<std::size_t>(v)]);
    c.exec("PRAGMA user_version = " + std::to_string(v + 1));
    tx.commit();
  }
}

}  // namespace sievebench::db
