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

// Why an attempt ended unsuccessfully.
enum class FailureClass {
  invalid_scene,   // scene rejected by validation (not retryable)
  unstable,        // solver instability / divergence (not retryable)
  timeout,         // wall-time limit hit
  crash,           // worker process died from a signal
  out_of_memory,
  lease_expired,   // no heartbeat within the lease (worker lost, hung or killed)
  node_failure,    // cluster node lost / preempted
  missing_result,  // the task ended but its result manifest is absent or unreadable
  cancelled,
  error,           // anything else (exception, non-zero exit)
};
inline constexpr std::array<std::string_view, 10> kFailureClassNames{
    "invalid_scene", "unstable", "timeout", "crash", "out_of_memory", "lease_expired",
    "node_failure", "missing_result", "cancelled", "error"};

// Outcome of one attempt row; `running` while the attempt is open (ended_at IS NULL).
enum class AttemptOutcome { running, done, failed, released, cancelled };
inline constexpr std::array<std::string_view, 5> kAttemptOutcomeNames{"running", "done", "failed", "released",
                                                                      "cancelled"};

constexpr std::string_view to_string(JobState s) { return kJobStateNames[static_cast<std::size_t>(s)]; }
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
constexpr std::optional<FailureClass> parse_failure_class(std::string_view t) {
  return detail::parse_enum<FailureClass>(kFailureClassNames, t);
}
constexpr std::optional<AttemptOutcome> parse_attempt_outcome(std::string_view t) {
  return detail::parse_enum<AttemptOutcome>(kAttemptOutcomeNames, t);
}

// Default retry policy (docs/queue-and-slurm.md §1.5): transient infrastructure failures retry; bad
// input, solver divergence and user cancellation never do. Callers of db::fail may override.
constexpr bool default_retryable(FailureClass f) {
  switch (f) {
    case FailureClass::timeout:
    case FailureClass::crash:
    case FailureClass::out_of_memory:
    case FailureClass::lease_expired:
    case FailureClass::node_failure:
    case FailureClass::missing_result:
    case FailureClass::error:
      return true;
    case FailureClass::invalid_scene:
    case FailureClass::unstable:
    case FailureClass::cancelled:
      return false;
  }
  return false;
}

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
};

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

// One output time; mass_kg/count have one entry per class (same order as RunRecord::classes).
struct SampleRecord {
  double t_s = 0.0;
  std::vector<double> mass_kg;
  std::vector<int> count;
  double kinetic_energy_j = 0.0;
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
  std::vector<ClassRecord> classes;
  std::vector<SampleRecord> samples;
  std::vector<PassageRecord> passages;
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

// ---- fits -----------------------------------------------------------------------------------------

inline constexpr int kScopeAllUndersize = -1;  // fits.scope for the whole undersize

struct FitRecord {
  FitId id;  // set by upsert/list; ignored on upsert input
  RunId run_id;
  int scope = kScopeAllUndersize;  // size class index, or -1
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
