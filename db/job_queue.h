// The job queue state machine on the `jobs` and `attempts` tables (docs/queue-and-slurm.md §1).
//
//   queued --claim_next--> running --complete--> done
//                             |--fail(retryable, attempts left)--> queued (run_after = now + delay)
//                             |--fail(otherwise)--> failed
//                             |--lease expired (reaped), attempts left--> queued
//                             |--lease expired, attempts exhausted--> failed (lease_expired)
//                             |--release--> queued (attempt budget given back)
//   queued|running --cancel--> cancelled
//   failed|cancelled|done --requeue--> queued (new attempts; history kept)
//
// Fencing: every call made by a worker on a claimed job carries (job id, attempt, worker id) and
// changes nothing unless the job is still `running` under exactly that lease. A stale worker (its
// lease expired and the job was re-claimed, or the job was cancelled) gets false / nullopt and must
// stop; semantics are at-least-once, so execution must be idempotent.
//
// Every write is one BEGIN IMMEDIATE transaction. `now` (REAL Unix seconds) is always passed in.
#pragma once

#include <optional>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// Reaps expired leases (see reap_expired), then atomically claims the queued job with the highest
// priority (ties: lowest id) whose run_after <= now, increments its attempt, leases it to
// `worker.worker_id` until now + lease_s and opens its attempts row. nullopt if nothing is ready.
// Jobs that start from a shared bed (jobs.settle_id, db/settle_store.h) are not claimed here: this is
// the claim of backends that do not run shared settles (Slurm).
std::optional<ClaimedJob> claim_next(Connection& c, const WorkerInfo& worker, double lease_s, double now);

// The claim of a local worker, in one transaction: reaps expired job and settle leases, then claims
// a queued shared settle that a queued job waits for (db/settle_store.h) if there is one, else the
// next job as claim_next does, including jobs whose shared settle is done (ClaimedJob::bed carries
// the bed). A job whose settle is not done is never claimed: it waits (queued) for its bed, or fails
// with its settle.
std::optional<ClaimedWork> claim_work(Connection& c, const WorkerInfo& worker, double lease_s, double now);

// Jobs running with leased_until < now: the open attempt is closed as failed/lease_expired; the job
// goes back to queued if attempt < max_attempts, else to failed (failure_class lease_expired).
std::vector<ReapedJob> reap_expired(Connection& c, double now);

// Renews the lease to now + lease_s and records progress in [0, 1] (clamped). false: lease lost.
bool heartbeat(Connection& c, JobId job, int attempt, std::string_view worker_id, double lease_s,
               std::optional<double> progress, double now);

// Stores the run (runs, size_classes, residual_samples, run_energy, passage_events), closes the
// attempt as done and sets the job done, all in one transaction. The run is marked fits_pending,
// its fitting leased to `worker_id` until the job's lease ends (db/fit_store.h: the fitting stage
// clears the mark; another worker claims it if this one dies). nullopt (nothing stored) if the
// fence fails. A previous run of the same job (a rerun of a done job) is replaced, with its fits.
// std::invalid_argument if the record is inconsistent (per-sample vectors not one entry per class,
// passage size_class out of range); DbError on constraint violations (transaction rolled back).
std::optional<RunId> complete(Connection& c, JobId job, int attempt, std::string_view worker_id,
                              const RunRecord& run, double now);

// Closes the attempt as failed with the report; the job is requeued (run_after = now +
// retry_delay_s) if report.retryable and attempt < max_attempts, else set failed. Returns the new
// job state, or nullopt if the fence fails.
std::optional<JobState> fail(Connection& c, JobId job, int attempt, std::string_view worker_id,
                             const FailureReport& report, double now);

// Clean shutdown of a worker before the job finished: back to queued at once; the attempt row is
// closed as `released` and max_attempts is raised by one, so the budget is not consumed (attempt
// numbers stay unique and increasing). false if the fence fails.
bool release(Connection& c, JobId job, int attempt, std::string_view worker_id, double now);

// Re-queues jobs matching the filter (states failed/cancelled/done only; running and queued jobs
// are never touched). Each gets a fresh budget: max_attempts = attempt + budget, failure fields
// cleared, run_after = now. Attempt rows stay; a done job's run stays until its rerun completes.
// A requeued job whose shared settle failed queues that settle again (budget as for the jobs).
// Returns the number of jobs requeued. std::invalid_argument for a state outside the allowed set.
std::int64_t requeue(Connection& c, const RequeueFilter& filter, double now);

// queued -> cancelled; running -> cancelled with the lease cleared and the open attempt closed as
// cancelled, so the worker's next heartbeat/complete fails its fence. Returns the number of jobs
// cancelled. std::invalid_argument if neither sweep nor ids is given.
std::int64_t cancel(Connection& c, const CancelFilter& filter, double now);

StateCounts counts_by_state(Connection& c, std::optional<SweepId> sweep = std::nullopt);
std::vector<RunningJob> list_running(Connection& c, std::optional<SweepId> sweep = std::nullopt);
std::vector<FailedJob> list_failed(Connection& c, std::optional<SweepId> sweep = std::nullopt);
std::optional<JobDetail> job_detail(Connection& c, JobId job);

}  // namespace sievebench::db
