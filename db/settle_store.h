// Shared settles (docs/shared-settle.md): the `settles` table, one row per packing group, a unit of
// work with the queue semantics of a job (db/job_queue.h): claimed under a lease by one worker,
// heartbeated, fenced by (settle id, attempt, worker id), reaped after its lease expires (re-queued
// while attempts remain), released on shutdown. A done settle holds its bed (bed_text, the
// solver/saved_state.h text, and its SHA-256); the jobs naming it (jobs.settle_id) are claimable
// only then (db::claim_work). A settle that fails for good fails its queued jobs in the same
// transaction, each with "shared settle of group <hash> failed: <reason>", so that no queued job
// waits on a bed that will never exist; requeueing such a job (db::requeue) or submitting new jobs
// of the group queues the settle again with a fresh budget.
//
// Every write is one BEGIN IMMEDIATE transaction unless the name says "in_transaction" (then the
// caller holds one). `now` (REAL Unix seconds) is always passed in.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// The job message of a settle failure: "shared settle of group <first 12 hex digits> failed: <reason>".
std::string settle_failure_message(std::string_view group_hash, std::string_view reason);

// Inside the caller's transaction: inserts the groups not stored yet (budget and time limit of the
// submitting sweep); a stored group whose settle failed is queued again with that budget. Returns
// nothing; jobs find their settle by group hash (settle_id_in_transaction).
void upsert_settles_in_transaction(Connection& c, const std::vector<NewSettle>& settles, int max_attempts,
                                   std::optional<double> time_limit_s, double now);
std::optional<SettleId> settle_id_in_transaction(Connection& c, std::string_view group_hash);

// Inside the caller's transaction: running settles whose lease expired go back to queued (attempts
// left) or to failed with their queued jobs (class lease_expired).
void reap_expired_settles_in_transaction(Connection& c, double now);

// Inside the caller's transaction: claims the queued settle (lowest id, run_after <= now) that a
// queued job waits for; nullopt if none.
std::optional<ClaimedSettle> claim_settle_in_transaction(Connection& c, const WorkerInfo& worker, double lease_s,
                                                         double now);

// Renews the lease to now + lease_s. false: the lease is lost (reaped and re-claimed).
bool heartbeat_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id, double lease_s,
                      double now);

// Stores the bed and sets the settle done (fenced). false: nothing stored.
bool complete_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id, const SettleBed& bed,
                     double now);

// Records the failure: queued again after retry_delay_s if report.retryable and attempts remain,
// else failed together with its queued jobs. The new state, or nullopt if the fence fails.
std::optional<SettleState> fail_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id,
                                       const FailureReport& report, double now);

// Shutdown before the settle finished: back to queued at once, the attempt budget given back.
bool release_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id, double now);

struct SettleLease {
  SettleId id;
  int attempt = 0;
};
// Running settles leased to `worker_id` (a dead worker's, for its supervisor to fail).
std::vector<SettleLease> settles_leased_by(Connection& c, std::string_view worker_id);

std::vector<SettleRow> list_settles(Connection& c);
std::optional<SettleRow> find_settle(Connection& c, std::string_view group_hash);
// The stored bed of a done settle.
std::optional<std::string> settle_bed_text(Connection& c, SettleId id);

// Jobs in state `state` that start from a shared bed (the Slurm backend refuses them).
std::int64_t count_shared_settle_jobs(Connection& c, JobState state);

}  // namespace sievebench::db
