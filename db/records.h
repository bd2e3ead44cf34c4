// Plain row structs of the results database and job queue, with the enum <-> text mappings the
// schema's CHECK constraints use. No SQLite types: cli/ includes this header for printing.
//
// Units: times are REAL Unix seconds (`*_at`, `run_after`, `leased_until`) or durations in seconds
// (`*_s`); masses kg; lengths m. JSON columns are TEXT (scene JSON as canonicalised by jobs/).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sievebench::db {

// Strong ids: a JobId cannot be passed where a RunId is expected.
struct SweepId {
  std::int64_t value = 0;
  auto operator<=>(const SweepId&) const = default;
};
struct JobId {
  std::int64_t value = 0;
  auto operator<=>(const JobId&) const = default;
};
struct RunId {
  std::int64_t value = 0;
  auto operator<=>(const RunId&) const = default;
};
struct FitId {
  std::int64_t value = 0;
  auto operator<=>(const FitId&) const = default;
};

// ---- enums <-> text (the text is what the DB stores) --------------------------------------------

// queued -> running -> done | failed | cancelled; failed/cancelled/done -> queued by requeue.
enum class JobState { queued, running, done, failed, cancelled };
inline constexpr std::array<std::string_view, 5> kJobStateNames{"queued", "running", "done", "failed",
                                                                "cancelled"};

// A shared settle (db/settle_store.h): queued -> running -> done | failed (the group's jobs fail with it); failed -> queued when a
// dependent job is requeued or submitted again.
enum class SettleState { queued, running, done, failed };
inline constexpr std::array<std::string_view, 4> kSettleStateNames{"queued", "running", "done", "failed"};

// Why an attempt ended unsuccessfully: the one failure vocabulary of every backend (local workers,
// the process pool, Slurm). kFailureClasses is its only definition: the names the database stores,
// what each means, and whether a failure of that class is retried automatically while attempts
// remain. The failure_classes table (db/migrations.cpp) is generated from it.
enum class FailureClass {
  invalid_scene,
  unstable,
  timeout,
  crash,
  out_of_memory,
  lease_expired,
  node_failure,
  missing_result,
  cancelled,
  error,
};

struct FailureClassInfo {
  FailureClass value;
  std::string_view name;     // stored text (jobs.failure_class, attempts.failure_class)
  bool retryable;            // retried by default (callers of db::fail may override)
  std::string_view meaning;  // one sentence, also stored in failure_classes.meaning
};

// Retry policy (queue-and-slurm.md §1.5): transient infrastructure failures retry; bad input,
// solver divergence, user cancellation and time limits do not (a DEM run is deterministic and has
// no checkpoints, so a rerun would stop at the same limit again).
inline constexpr std::array<FailureClassInfo, 10> kFailureClasses{{
    {FailureClass::invalid_scene, "invalid_scene", false, "the scene was rejected by parsing or validation"},
    {FailureClass::unstable, "unstable", false, "the solver reported an instability (overlap or divergence)"},
    {FailureClass::timeout, "timeout", false,
     "the wall-time limit was reached (the case's time_limit_s, a Slurm TIMEOUT/DEADLINE or its --signal warning)"},
    {FailureClass::crash, "crash", true, "the process running the attempt was ended by a signal"},
    {FailureClass::out_of_memory, "out_of_memory", true, "std::bad_alloc, or Slurm OUT_OF_MEMORY"},
    {FailureClass::lease_expired, "lease_expired", true,
     "no heartbeat within the lease: the worker was lost, hung or killed"},
    {FailureClass::node_failure, "node_failure", true,
     "the cluster node failed, did not boot or the task was preempted (Slurm NODE_FAIL, BOOT_FAIL, PREEMPTED)"},
    {FailureClass::missing_result, "missing_result", true,
     "the task ended without a valid result file (COMPLETED without one, or lost to every Slurm source)"},
    {FailureClass::cancelled, "cancelled", false, "cancelled by a user (sievebench cancel, scancel)"},
    {FailureClass::error, "error", true, "anything else: an exception, a non-zero exit code, an unknown state"},
}};

namespace detail {
constexpr std::array<std::string_view, kFailureClasses.size()> failure_class_names() {
  std::array<std::string_view, kFailureClasses.size()> out{};
  for (std::size_t i = 0; i < kFailureClasses.size(); ++i) out[i] = kFailureClasses[i].name;
  return out;
}
constexpr bool failure_table_in_enum_order() {
  for (std::size_t i = 0; i < kFailureClasses.size(); ++i) {
    if (static_cast<std::size_t>(kFailureClasses[i].value) != i) return false;
  }
  return true;
}
}  // namespace detail
static_assert(detail::failure_table_in_enum_order(), "kFailureClasses rows must follow the enum order");
inline constexpr std::array<std::string_view, kFailureClasses.size()> kFailureClassNames =
    detail::failure_class_names();

// Outcome of one attempt row; `running` while the attempt is open (ended_at IS NULL).
enum class AttemptOutcome { running, done, failed, released, cancelled };
inline constexpr std::array<std::string_view, 5> kAttemptOutcomeNames{"running", "done", "failed", "released",
                                                                      "cancelled"};

constexpr std::string_view to_string(JobState s) { return kJobStateNames[static_cast<std::size_t>(s)]; }
constexpr std::string_view to_string(SettleState s) { return kSettleStateNames[static_cast<std::size_t>(s)]; }
constexpr std::string_view to_string(FailureClass f) { return kFailureClassNames[static_cast<std::size_t>(f)]; }
constexpr std::string_view to_string(AttemptOutcome o) {
  return kAttemptOutcomeNames[static_cast<std::size_t>(o)];
}

namespace detail {
template <class E, std::size_t N>
constexpr std::optional<E> parse_enum(const std::array<std::string_view, N>& names, std::string_view text) {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == text) return static_cast<E>(i);
  }
  return std::nullopt;
}
}  // namespace detail

constexpr std::optional<JobState> parse_job_state(std::string_view t) {
  return detail::parse_enum<JobState>(kJobStateNames, t);
}
constexpr std::optional<SettleState> parse_settle_state(std::string_view t) {
  return detail::parse_enum<SettleState>(kSettleStateNames, t);
}
constexpr std::optional<FailureClass> parse_failure_class(std::string_view t) {
  return detail::parse_enum<FailureClass>(kFailureClassNames, t);
}
constexpr std::optional<AttemptOutcome> parse_attempt_outcome(std::string_view t) {
  return detail::parse_enum<AttemptOutcome>(kAttemptOutcomeNames, t);
}

// The table's retry policy of a class.
constexpr bool default_retryable(FailureClass f) { return kFailureClasses[static_cast<std::size_t>(f)].retryable; }

// ---- submit ---------------------------------------------------------------------------------------

struct SweepSpec {
  std::string name;                    // identity of the sweep (UNIQUE)
  std::string spec_json = "{}";        // the sweep file as given
  std::string spec_sha;                // hash of spec_json (provenance only)
  int priority = 0;                    // default priority of its jobs; higher runs first
  int max_attempts = 3;                // per job, >= 1
  std::optional<double> time_limit_s;  // per attempt wall-time limit
  std::string fit_models_json = "[]";  // JSON array of model keywords, e.g. ["first_order","weibull"]
};

struct NewJob {
  std::string case_key;          // content hash of the canonical scene (+ whatever jobs/ puts in it)
  std::string params_json;       // full canonical scene JSON
  std::string axes_json = "{}";  // {"<json pointer>": value} of the swept values
  std::int64_t seed = 0;         // the scene's run.seed (stored as signed 64-bit)
  std::optional<int> priority;   // default: the sweep's priority
  // Shared settle: the packing group whose bed the job starts from (a NewSettle of the same submit,
  // or a settles row already stored); empty: the job settles itself.
  std::string settle_group;
};

// The settle of one packing group (db/settle_store.h): `scene_json` is the canonical scene the
// settle runs (one member of the group, jobs/documents/settle_group.h).
struct NewSettle {
  std::string group_hash;
  std::string scene_json;
};

struct SubmitResult {
  SweepId sweep_id;
  bool sweep_created = false;   // false: a sweep of that name existed; its row was left unchanged
  std::int64_t n_new = 0;       // jobs inserted
  std::int64_t n_existing = 0;  // jobs whose case_key was already in the sweep
};

struct SweepRow {
  SweepId id;
  std::string name, spec_json, spec_sha;
  int priority = 0;
  int max_attempts = 3;
  std::optional<double> time_limit_s;
  std::string fit_models_json;
  double created_at = 0.0;
};

// ---- queue ----------------------------------------------------------------------------------------

// Who runs an attempt; stored in the attempts row.
struct WorkerInfo {
  std::string worker_id;                 // unique per worker process/thread, e.g. "host:pid:slot"
  std::string backend = "local";         // "local", "slurm", ...
  std::optional<std::string> external_id;  // e.g. Slurm "1234_7"
  std::optional<std::string> host;
  std::optional<std::int64_t> pid;
};

struct ClaimedJob {
  JobId id;
  SweepId sweep_id;
  int attempt = 0;  // 1-based number of this attempt; the fence token with worker_id
  int max_attempts = 0;
  std::string case_key, params_json, axes_json;
  std::int64_t seed = 0;
  std::optional<double> time_limit_s;
  double leased_until = 0.0;
  std::string fit_models_json;  // from the sweep
  // Shared settle: the bed the run starts from (the group's settles row, done); nullopt: the job
  // settles itself.
  struct Bed {
    std::string group_hash;
    std::string text;  // solver/saved_state.h format, phase settle
  };
  std::optional<Bed> bed;
};

// ---- shared settle (db/settle_store.h) ------------------------------------------------------------

struct SettleId {
  std::int64_t value = 0;
  auto operator<=>(const SettleId&) const = default;
};


struct ClaimedSettle {
  SettleId id;
  std::string group_hash, scene_json;
  int attempt = 0;  // the fence token with worker_id, as for jobs
  int max_attempts = 0;
  std::optional<double> time_limit_s;
  double leased_until = 0.0;
};

// What a finished settle stores.
struct SettleBed {
  std::string text;  // the saved bed (solver/saved_state.h)
  std::string sha;   // SHA-256 of text (hex)
  std::string solver_version;
  double wall_s = 0.0, cpu_s = 0.0;
  std::int64_t steps = 0;
};

struct SettleRow {
  SettleId id;
  std::string group_hash, scene_json;
  SettleState state = SettleState::queued;
  int attempt = 0, max_attempts = 0;
  std::optional<std::string> leased_by, failure_class, last_error, bed_sha;
  std::optional<double> leased_until, settle_wall_s, settle_cpu_s, finished_at;
  std::optional<std::int64_t> settle_steps;
  std::int64_t n_jobs = 0;  // jobs that start from this bed
};

// A claim of a worker: a job or a settle (db::claim_work).
using ClaimedWork = std::variant<ClaimedJob, ClaimedSettle>;

struct ReapedJob {
  JobId id;
  int attempt = 0;
  JobState new_state = JobState::queued;  // queued (retry) or failed (attempts exhausted)
};

struct FailureReport {
  FailureClass failure_class = FailureClass::error;
  std::string message;
  std::optional<int> exit_code;
  std::optional<int> signal;
  bool retryable = false;        // requeue if attempts remain
  double retry_delay_s = 0.0;    // run_after = now + retry_delay_s when requeued
};

// Selects jobs for requeue. Empty optional / empty vector = no restriction on that field; all given
// restrictions must hold. `states` may contain failed, cancelled and done only.
struct RequeueFilter {
  std::vector<JobState> states{JobState::failed};
  std::optional<SweepId> sweep;
  std::optional<FailureClass> failure_class;
  std::vector<JobId> ids;
  // New attempt budget; default: the sweep's max_attempts. max_attempts becomes attempt + budget.
  std::optional<int> attempts_budget;
};

// At least one of sweep / ids must be given.
struct CancelFilter {
  std::optional<SweepId> sweep;
  std::vector<JobId> ids;
};

struct StateCounts {
  std::int64_t queued = 0, running = 0, done = 0, failed = 0, cancelled = 0;
  std::int64_t total() const { return queued + running + done + failed + cancelled; }
  std::int64_t of(JobState s) const {
    switch (s) {
      case JobState::queued: return queued;
      case JobState::running: return running;
      case JobState::done: return done;
      case JobState::failed: return failed;
      case JobState::cancelled: return cancelled;
    }
    return 0;
  }
};

struct RunningJob {
  JobId id;
  SweepId sweep_id;
  std::string sweep_name, case_key, leased_by;
  int attempt = 0;
  double leased_until = 0.0;
  std::optional<double> heartbeat_at, progress, started_at;
  std::optional<std::string> host;
};

struct FailedJob {
  JobId id;
  SweepId sweep_id;
  std::string sweep_name, case_key, axes_json;
  int attempt = 0, max_attempts = 0;
  std::optional<std::string> failure_class, last_error;
  std::optional<double> finished_at;
};

struct JobRow {
  JobId id;
  SweepId sweep_id;
  std::string sweep_name, case_key, params_json, axes_json;
  std::int64_t seed = 0;
  int priority = 0;
  JobState state = JobState::queued;
  int attempt = 0, max_attempts = 0;
  std::optional<double> time_limit_s;
  double run_after = 0.0;
  std::optional<std::string> leased_by;
  std::optional<double> leased_until, heartbeat_at, progress;
  std::optional<std::string> last_error, failure_class;
  double created_at = 0.0;
  std::optional<double> finished_at;
};

struct AttemptRow {
  JobId job_id;
  int n = 0;
  std::string backend;
  std::optional<std::string> external_id;
  std::string worker_id;
  std::optional<std::string> host;
  std::optional<std::int64_t> pid;
  double started_at = 0.0;
  std::optional<double> ended_at;
  AttemptOutcome outcome = AttemptOutcome::running;
  std::optional<std::string> failure_class, message;
  std::optional<int> exit_code, signal;
};

struct RunSummary {
  RunId id;
  int attempt = 0;
  std::string stop_reason, git_hash;
  double wall_time_s = 0.0;
  std::int64_t n_steps = 0;
  std::int64_t n_fits = 0;
  // runs.diagnostics_json -> resolution (JSON text) of an automatically resolved run, "" otherwise.
  std::string resolution_json;
};

struct JobDetail {
  JobRow job;
  std::vector<AttemptRow> attempts;  // ordered by n
  std::optional<RunSummary> run;
};

// ---- results --------------------------------------------------------------------------------------

struct ClassRecord {
  std::string name;
  double diameter_m = 0.0;
  double particle_mass_kg = 0.0;
  int initial_count = 0;
  double initial_mass_kg = 0.0;
};

// One sieve interval of one class (scene /output/sieve_intervals_m; solver::IntervalSummary): the
// particles of class `size_class` whose (sieve) diameter d satisfies lower_m <= d < upper_m.
struct IntervalRecord {
  int size_class = 0;
  double lower_m = 0.0;
  double upper_m = 0.0;
  int initial_count = 0;
  double initial_mass_kg = 0.0;
};

// One output time; mass_kg/count have one entry per class (same order as RunRecord::classes),
// interval_mass_kg/interval_count one per RunRecord::intervals entry (empty without intervals).
struct SampleRecord {
  double t_s = 0.0;
  std::vector<double> mass_kg;
  std::vector<int> count;
  double kinetic_energy_j = 0.0;
  std::vector<double> interval_mass_kg;
  std::vector<int> interval_count;
};

struct PassageRecord {
  int particle_id = 0;
  int size_class = 0;
  double t_s = 0.0;
  std::optional<int> deck_contacts;
};

// What a successful attempt stores (mirror of solver::RunResult plus provenance; jobs/convert maps).
struct RunRecord {
  std::string solver_version;
  std::string git_hash;
  std::string stop_reason = "completed";  // completed | unstable | stopped_by_hook
  double settle_wall_s = 0.0, settle_cpu_s = 0.0;
  double vibrate_wall_s = 0.0, vibrate_cpu_s = 0.0;
  double wall_time_s = 0.0, cpu_time_s = 0.0;
  std::int64_t particle_steps = 0;
  double particle_steps_per_s = 0.0;
  std::int64_t n_steps = 0, settle_steps = 0;
  double dt_s = 0.0;
  double min_contact_time_s = 0.0;
  double max_overlap_ratio = 0.0;
  double pass_plane_z_m = 0.0;
  std::int64_t neighbor_rebuilds = 0;
  double neighbor_skin_m = 0.0;
  std::optional<double> instability_t_s;
  std::optional<int> instability_particle_id;
  std::optional<std::string> instability_cause;
  std::string diagnostics_json = "{}";  // anything else, free-form object
  std::optional<std::string> settle_group;  // shared settle: the group whose bed the run started from
  std::vector<ClassRecord> classes;
  std::vector<SampleRecord> samples;
  std::vector<PassageRecord> passages;
  // Sieve intervals (empty without /output/sieve_intervals_m), class-major like the solver's; the
  // index in this vector is the interval's number in the database (sieve_intervals.interval).
  std::vector<IntervalRecord> intervals;
};

// Stored residual series of one size class of one run.
struct ResidualCurve {
  int size_class = 0;
  std::string name;
  double diameter_m = 0.0;
  double particle_mass_kg = 0.0;
  int initial_count = 0;
  double initial_mass_kg = 0.0;
  std::vector<double> t_s, mass_kg;
  std::vector<int> count;
};

// Stored residual series of one sieve interval of one run (db::load_interval_curves).
struct IntervalCurve {
  int interval = 0;    // index in the run's interval list (RunRecord::intervals)
  int size_class = 0;
  std::string class_name;
  double lower_m = 0.0, upper_m = 0.0;
  int initial_count = 0;
  double initial_mass_kg = 0.0;
  std::vector<double> t_s, mass_kg;
  std::vector<int> count;
};

// ---- fits -----------------------------------------------------------------------------------------

inline constexpr int kScopeAllUndersize = -1;  // fits.scope for the whole undersize
// interval_fits.interval of a joint fit (gaudin_trials) over all interval curves of a run.
inline constexpr int kIntervalJoint = -1;

struct FitRecord {
  FitId id;  // set by upsert/list; ignored on upsert input
  RunId run_id;
  // fits rows: size class index, or -1. interval_fits rows (db::upsert_interval_fit): the interval
  // index (sieve_intervals.interval), or kIntervalJoint.
  int scope = kScopeAllUndersize;
  std::string model;               // registry keyword, e.g. "first_order"
  std::string status;              // fitting module's status keyword, e.g. "converged"
  std::string message;
  std::string params_json = "{}";      // {"k_per_s": 1.2, ...}
  std::string std_errors_json = "{}";  // same keys
  std::string se_method;
  std::string extra_json = "{}";       // further fit diagnostics (correlations, starts, ...)
  std::int64_t n_points = 0;
  std::optional<double> sse, rmse, max_abs_err, r2, aicc, bic;
  std::optional<double> t50_rel_err, t90_rel_err, predictive_rmse;
  std::int64_t iterations = 0;
  double wall_time_s = 0.0;
  double fitted_at = 0.0;
};

struct FitFilter {
  std::optional<RunId> run_id;
  std::optional<SweepId> sweep;
  std::optional<std::string> model;
};

// One row of a residual-history export (sample joined with its class, run, job and sweep).
struct ResidualExportRow {
  RunId run_id;
  JobId job_id;
  std::string sweep_name, case_key, axes_json;
  std::int64_t seed = 0;
  int size_class = 0;
  std::string class_name;
  double diameter_m = 0.0;
  double t_s = 0.0, mass_kg = 0.0;
  int count = 0;
  std::optional<double> remaining_fraction;  // mass_kg / initial_mass_kg; null if initial mass is 0
};

// ---- read-only ad-hoc query ---------------------------------------------------------------------

using Value = std::variant<std::monostate, std::int64_t, double, std::string>;  // NULL, INTEGER, REAL, TEXT/BLOB

struct QueryResult {
  std::vector<std::string> columns;
  std::vector<std::vector<Value>> rows;
  bool truncated = false;  // more rows than max_rows existed
};

}  // namespace sievebench::db
