// One attempt of one case, the same on every backend (docs/attempt-pipeline.md): scene JSON ->
// scene (parse + validation) -> automatic resolution when the scene asks for it -> the run -> a run
// to store, or a classified failure, or a stop that the backend asked for.
//
// The backends keep only what is theirs: the local worker (worker.h) claims, fences (heartbeats in
// its stop probe) and stores; `run-task` on a Slurm node (slurm/run_task.h) writes the outcome as
// files that the service ingests with store_attempt like the worker does.
//
// Shared settle (docs/shared-settle.md): run_settle_attempt is the attempt of a group's settle; a
// job with AttemptContext::bed starts its vibrated stage from that bed instead of settling.
//
// Failure classes (db/records.h kFailureClasses) and messages, identical on every backend:
//   invalid_scene  the scene was rejected by parse/validation, by the solver (SceneError: its problems
//                  one per line), or by the resolution ("resolution: ..."); not retried
//   unstable       StopReason::unstable: instability_message (cause, time, particle); not retried
//   timeout        limits.time_limit_s exceeded ("wall-time limit <limit> exceeded after <s> at <p>% of
//                  the run"), or a stop probe's timeout ("<reason> after <s> at <p>% of the run"); the
//                  limit covers the resolution pilot and the run; not retried
//   out_of_memory  std::bad_alloc while parsing, in the pilot or in the run; retried
//   error          any other exception in the run ("run failed: ..."), a run that stopped without a
//                  request (retried); an exception in the resolution ("resolution failed: ...", not
//                  retried: the same scene fails the same way)
// Automatic resolution ("run": {"resolution": "auto"}, jobs/analysis/auto_resolution.h): the first
// scene of a family (resolution_family_key: the scene without its seed) chooses a setting (pilot
// study, or the stored study named in the request, read from AttemptContext::db_path); later scenes
// of the family in the same ResolutionCache reuse the setting without a pilot. The choice goes into
// the run record's diagnostics_json["resolution"] (attempt_run_record).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "db/records.h"
#include "db/sqlite.h"
#include "jobs/analysis/auto_resolution.h"
#include "jobs/documents/convert.h"
#include "jobs/io/clock.h"
#include "solver/simulation.h"

namespace sievebench::jobs {

// A request of the backend's stop probe, evaluated at every progress call of the run (and of the
// resolution pilot's runs).
struct StopRequest {
  enum class Kind {
    release,     // shutdown: give the job back (the local worker's SIGINT/SIGTERM)
    lease_lost,  // the fence failed: stop and write nothing
    timeout,     // a time limit outside the attempt (Slurm's --signal warning): a timeout failure
  };
  Kind kind = Kind::release;
  std::string reason;  // for timeout: the cause, e.g. "Slurm time-limit warning (SIGUSR1 from --signal)"
};
using StopProbe = std::function<std::optional<StopRequest>(const solver::Progress&)>;

// Resolutions chosen so far, by resolution_family_key: one pilot per family and cache owner (a worker
// process, a Slurm task).
using ResolutionCache = std::map<std::string, ResolutionChoice>;

struct AttemptContext {
  RunFunction run;                          // solver::run, or a test double
  StopProbe stop;                           // may be empty
  const Clock* clock = nullptr;             // times the limit; required
  std::optional<double> time_limit_s;       // wall-time limit of the attempt (pilot + run)
  std::int64_t progress_every_steps = 200;  // RunHooks::progress_every_steps
  std::string db_path;                      // for a stored study; empty where the database is out of reach
  ResolutionCache* resolutions = nullptr;   // null: no reuse between attempts
  // Shared settle: the bed the job starts from (with_shared_bed, jobs/execution/shared_settle.h);
  // null: the job settles itself.
  const db::ClaimedJob::Bed* bed = nullptr;
};

struct AttemptRun {
  solver::RunResult result;
  std::optional<ResolutionChoice> resolution;  // set when the scene asked for "resolution": "auto"
  double wall_time_s = 0.0;                    // of the attempt (pilot included), by the context's clock
};
struct AttemptFailure {
  db::FailureClass failure_class = db::FailureClass::error;
  std::string message;
  bool retryable = false;
};
struct AttemptStopped {
  StopRequest::Kind kind = StopRequest::Kind::release;  // release or lease_lost
};
using AttemptOutcome = std::variant<AttemptRun, AttemptFailure, AttemptStopped>;

// Runs one attempt. Never throws (every exception is a classified failure).
AttemptOutcome run_attempt(std::string_view scene_json, const AttemptContext& context);

// One attempt of a shared settle (db/settle_store.h): the scene's settle stage, its bed taken when
// settling ends (solver::RunHooks::on_state), the run stopped one vibrated step later. Failures and
// stops as for run_attempt, plus: invalid_scene for a scene that cannot share its settle
// (shared_settle_problems), unstable "during the settle: ...", and error (not retried) for a bed
// that cannot be shared (unshareable_bed). Never throws.
struct SettleRun {
  std::string text;  // the bed, solver/saved_state.h format
  double wall_s = 0.0, cpu_s = 0.0;  // of the settle stage (solver Diagnostics)
  std::int64_t steps = 0;
};
using SettleOutcome = std::variant<SettleRun, AttemptFailure, AttemptStopped>;
SettleOutcome run_settle_attempt(std::string_view scene_json, const AttemptContext& context);

// The run record to store: to_run_record (jobs/documents/convert.h) with the resolution record, if
// any, as diagnostics_json["resolution"].
db::RunRecord attempt_run_record(const solver::RunResult& result, const RunProvenance& provenance,
                                 const std::optional<nlohmann::json>& resolution);

// The fence of an attempt: db::complete / db::fail succeed only for this (job, attempt, owner).
struct AttemptFence {
  db::JobId job;
  int attempt = 0;
  std::string worker_id;
};

struct StoredAttempt {
  std::optional<db::RunId> run;  // nullopt: the fence failed, nothing stored
  int n_fits = 0;                // fit rows written
  double fit_wall_time_s = 0.0;
  std::string fit_error;         // why fitting stopped (the run stays fits_pending); empty when fitted
};

// What the fitting stage needs of the job: its scene JSON (deck geometry) and its sweep's fit_models_json.
struct FitInputs {
  std::string_view scene_json, fit_models_json;
};

// Every ingest path stores through here: db::complete (one transaction, fenced), then the fitting
// stage on the stored run (jobs/analysis/fit_stage.h, the sweep's fit_models) unless `fit` is false;
// `inputs` when the caller has them (a claimed job), else they are read from the database.
// A fitting problem never undoes the store: it is StoredAttempt::fit_error and the run stays
// fits_pending (a worker or `sievebench fit` completes it). Throws what db::complete throws.
StoredAttempt store_attempt(db::Connection& c, const AttemptFence& fence, const db::RunRecord& record, double now_s,
                            bool fit = true, const std::optional<FitInputs>& inputs = std::nullopt);

}  // namespace sievebench::jobs
