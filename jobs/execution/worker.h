// The worker loop: claim -> run_attempt (jobs/execution/attempt.h; the stop probe heartbeats the
// fenced lease) -> store | fail.
//
// Contract (docs/architecture.md §6, docs/queue-and-slurm.md §1):
// * Every db call carries the fence (job id, attempt, worker id); a worker that lost its lease
//   (reaped after expiry, cancelled) stops the run at the next progress call and writes nothing.
// * A successful run is stored by db::complete in one transaction (runs + classes + samples +
//   passages + job done). Nothing is ever half-written.
// * Failure classes and messages are run_attempt's (jobs/execution/attempt.h), the same as on Slurm;
//   retried or not by the failure table's policy (db/records.h kFailureClasses), after retry_delay_s
//   while attempts remain.
// * The run's fitting follows db::complete on the same worker (store_attempt) (the run is fits_pending meanwhile);
//   a worker killed while fitting leaves it pending and an idle worker completes it (run_loop).
// * A stop request (SIGINT/SIGTERM via `stop`) ends the run at its next progress call and
//   releases the job (db::release: back to queued, the attempt budget given back).
// * No C++ exception escapes process_job(); run_loop() only throws if the database cannot be used
//   at all (e.g. it cannot be opened).
//
// Heartbeats come from the run's progress hook (every lease_s / 3 of Clock time), so a run that
// does not call its hook for longer than lease_s loses its lease; choose progress_every_steps and
// lease_s accordingly.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "db/records.h"
#include "db/sqlite.h"
#include "jobs/analysis/auto_resolution.h"
#include "jobs/execution/attempt.h"
#include "jobs/io/clock.h"
#include "solver/simulation.h"

namespace sievebench::jobs {

struct WorkerOptions {
  db::WorkerInfo identity;                  // worker_id must be unique among live workers
  double lease_s = 60.0;                    // lease length; heartbeat every lease_s / 3
  std::int64_t max_jobs = 0;                // stop after this many claimed jobs; 0 = no limit
  bool exit_when_drained = true;            // stop when no job is queued or running anywhere
  double idle_poll_s = 0.25;                // wait between claims when nothing is ready
  double retry_delay_s = 5.0;               // run_after delay of a retried (error/oom) attempt
  std::optional<double> default_time_limit_s;  // used when the job's sweep has no time_limit_s
  std::int64_t progress_every_steps = 200;  // RunHooks::progress_every_steps
  std::string solver_name = "dem";          // provenance of the run function (jobs/documents/convert.h)
  // Fit the stored run right after db::complete (jobs/analysis/fit_stage.h: the sweep's fit_models, all when
  // empty). A fit problem never fails the job: it is a fit row's status, or JobReport::fit_error.
  bool fit_after_run = true;
};

enum class JobOutcome { done, failed, requeued, released, lease_lost, abandoned };
std::string_view to_string(JobOutcome outcome);

struct JobReport {
  db::JobId job;
  int attempt = 0;
  JobOutcome outcome = JobOutcome::done;
  std::optional<db::FailureClass> failure_class;
  std::string message;  // failure text, or what went wrong with the database
  // Fitting stage of a done job (fit_after_run): rows written, its wall time, and why it stopped
  // early (e.g. a database error; the job stays done and `sievebench fit` completes it later).
  int n_fits = 0;
  double fit_wall_time_s = 0.0;
  std::string fit_error;
};

// One attempt of a shared settle (db/settle_store.h): done (bed stored), failed (for good: its
// queued jobs failed with it), requeued (retried after retry_delay_s), released, lease_lost, abandoned.
struct SettleReport {
  db::SettleId settle;
  std::string group_hash;
  int attempt = 0;
  JobOutcome outcome = JobOutcome::done;
  std::optional<db::FailureClass> failure_class;
  std::string message;
};

struct WorkerSummary {
  std::int64_t claimed = 0, done = 0, failed = 0, requeued = 0, released = 0, lease_lost = 0, abandoned = 0;
  std::int64_t settles_done = 0, settles_failed = 0;  // shared settles (not counted in claimed)
  std::int64_t pending_fits_done = 0;  // runs fitted that another (killed) worker had left fits_pending
  bool stopped = false;  // ended by the stop flag
};

// "<hostname>:<pid>": the id a local worker process registers under, computable by its supervisor.
std::string local_worker_id(long pid);
db::WorkerInfo local_worker_info(long pid);

class Worker {
 public:
  // `sleep` waits between idle polls (default: std::this_thread::sleep_for); tests inject one that
  // advances a FakeClock. `stop` may be null.
  Worker(db::Connection& connection, const Clock& clock, RunFunction run, WorkerOptions options,
         const std::atomic<bool>* stop = nullptr, std::function<void(double)> sleep = {});

  // One claimed job from start to end. Never throws.
  JobReport process_job(const db::ClaimedJob& job);
  // One claimed shared settle from start to end (run_settle_attempt, then the fenced store, failure
  // or release of db/settle_store.h). Never throws.
  SettleReport process_settle(const db::ClaimedSettle& settle);

  // Claims and processes jobs until max_jobs, the stop flag, or (exit_when_drained) an empty queue.
  // With fit_after_run, whenever no job is ready it first fits the runs left fits_pending by a
  // worker that died while fitting (db::claim_pending_fit: once their fit lease has expired); it
  // does not exit while such runs are leased to another worker (waiting for the lease like for a
  // running job), but does exit when only runs it failed to fit itself remain.
  // `on_job` is called after every job. Rethrows db::DbError after 20 consecutive failed claims
  // (each already waited out the busy timeout): the database is unusable.
  WorkerSummary run_loop(const std::function<void(const JobReport&)>& on_job = {});

 private:
  bool stop_requested() const { return stop_ != nullptr && stop_->load(); }
  // Renews the lease of what is being run (job or settle) at `now`; false: the lease is lost.
  using LeaseRenewal = std::function<bool(const solver::Progress&, double now)>;
  // The attempt context of a job or settle: the run function, limits, and the stop probe
  // (shutdown, the fenced heartbeat through `renew`).
  AttemptContext attempt_context(std::optional<double> time_limit_s, LeaseRenewal renew);
  JobReport store_run(const db::ClaimedJob& job, const AttemptRun& run);             // never throws
  JobReport finish_stopped(const db::ClaimedJob& job, StopRequest::Kind kind);       // never throws
  enum class PendingFitOutcome { none, fitted, failed };
  PendingFitOutcome fit_pending_run();  // claims and fits one pending run. Never throws.
  JobReport finish_failed(const db::ClaimedJob& job, db::FailureClass cls, const std::string& message,
                          bool retryable);

  db::Connection& c_;
  const Clock& clock_;
  RunFunction run_;
  WorkerOptions o_;
  const std::atomic<bool>* stop_;
  std::function<void(double)> sleep_;
  // Automatic resolutions chosen so far: a sweep's replicates share one pilot study per worker
  // process (jobs/execution/attempt.h).
  ResolutionCache resolutions_;
};

// A worker process's whole life on the database at `db_path` (which must exist and is migrated if
// older): opens its own connection, runs run_loop with a SystemClock. Throws only if the database
// cannot be opened.
WorkerSummary run_worker(const std::string& db_path, RunFunction run, WorkerOptions options,
                         const std::atomic<bool>* stop, const std::function<void(const JobReport&)>& on_job = {});

}  // namespace sievebench::jobs
