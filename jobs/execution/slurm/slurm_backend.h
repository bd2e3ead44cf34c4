// Slurm behind the jobs::Backend interface (docs/queue-and-slurm.md §3).
//
// One execution = one *batch*: submit() claims ready queued jobs on the service host (the database
// never leaves it), packs them `cases_per_task` to an array task, writes one manifest per task
// (the scene JSON of each case, manifest.h) and a batch script into
// <shared_dir>/<batch id>/, and submits the tasks as job arrays (`sbatch --parsable`), split so
// that no array exceeds min(array_max, the cluster's MaxArraySize). The batch holds the leases of
// its jobs under worker id "slurm:<batch id>" and renews them at every poll; each attempt row gets
// backend "slurm" and external_id "<array job id>_<task>".
//
// poll() is the single writer that brings results back. For every case not yet resolved it reads
// the task's result directory (result_file.h) and
//   * ingests a verified result with store_attempt (jobs/execution/attempt.h: db::complete, one
//     fenced transaction, then the fitting stage on the stored run, with the automatic resolution
//     record the task wrote) - a valid result wins whatever Slurm says about its task (a task
//     killed later keeps the cases it finished);
//   * records a failure the task wrote itself (invalid_scene, unstable, timeout, ...);
//   * once the task is terminal (sacct, else the jobcomp log, else scontrol show job; squeue only
//     tells that it is still active) without a file for the case: the task's cause via classify()
//     (non-zero exit -> error, signal -> crash, TIMEOUT or a clean timeout -> timeout,
//     OUT_OF_MEMORY, CANCELLED, NODE_FAIL/BOOT_FAIL/PREEMPTED -> node_failure) and COMPLETED 0:0 without a
//     valid result -> missing_result (the problem with the file in the message);
//   * a task no source knows for longer than lost_grace_s -> missing_result ("lost").
// Failures follow the retry policy of the one failure table (db/records.h kFailureClasses: invalid_scene,
// unstable, timeout and cancelled are final; the rest is requeued after retry_delay_s while attempts
// remain), as on the local backend. A
// fence that fails (the job was cancelled or its lease expired) makes the case resolved without a
// write. The batch ends when all its cases are resolved: finished if none failed, failed (with
// failed_jobs) otherwise, cancelled after cancel().
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"
#include "jobs/execution/backend.h"
#include "jobs/io/clock.h"
#include "jobs/execution/slurm/failure_class.h"
#include "jobs/execution/slurm/result_file.h"
#include "jobs/execution/slurm/slurm_client.h"

namespace sievebench::jobs::slurm {

// Jobs of a sweep with "settle": "shared" (db/settle_store.h) are run by local workers only: the
// backend claims with db::claim_next, which leaves them queued, and submit_ready throws this when
// any is queued, so that they are not left waiting without a word.
inline constexpr std::string_view kSharedSettleUnsupported = "settle: shared is not supported with the slurm backend yet";
class SharedSettleUnsupported : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SlurmBackendOptions {
  std::string db_path;
  std::filesystem::path shared_dir;    // absolute; the same path on the compute nodes
  std::string executable;              // sievebench binary the tasks run (same path on the nodes)
  std::string partition;               // --partition; empty = the cluster's default
  int array_max = 0;                   // tasks per sbatch call; 0 = the cluster's MaxArraySize
  int cases_per_task = 1;              // cases packed into one array task
  std::optional<double> time_limit_s;  // --time of every task; default: task_time_limit_s()
  std::optional<int> signal_ahead_s;   // --signal=B:USR1@<s>; default: default_signal_ahead_s()
  std::vector<std::string> sbatch_args;  // extra sbatch options, e.g. "--mem=2G", "--account=x"
  double lease_s = 60.0;               // lease of every claimed job, renewed at every poll
  double retry_delay_s = 5.0;          // run_after delay of a retried attempt
  double lost_grace_s = 120.0;         // a task unknown to every source this long is lost
};

// Default --time of a task: the sum of its cases' limits + 120 s when every case has one (the
// sweep's time_limit_s), else 24 h.
double task_time_limit_s(const std::vector<std::optional<double>>& case_limits_s);

// Default --signal lead: min(120 s, 5/6 of the limit rounded up to whole minutes). Slurm may send
// it up to 60 s early; for the 1-minute minimum that is 50 s (warning due 10 s after the start).
int default_signal_ahead_s(double time_limit_s);

class SlurmBackend final : public Backend {
 public:
  SlurmBackend(SlurmBackendOptions options, SlurmClient& client, const Clock& clock);

  std::string_view name() const override { return "slurm"; }
  // Claims up to request.max_jobs ready jobs (0 = every ready job) and submits them; returns the
  // batch id. Throws std::runtime_error when no job was ready or nothing could be submitted.
  std::string submit(const ExecutionRequest& request) override;
  // As submit(), nullopt when no job is ready. request.lease_s is ignored (options.lease_s).
  // SharedSettleUnsupported when a queued job starts from a shared bed (nothing claimed).
  std::optional<std::string> submit_ready(const ExecutionRequest& request);
  std::vector<ExecutionStatus> poll(const std::vector<std::string>& batch_ids) override;
  // scancel of the batch's arrays (force makes no difference: Slurm signals, then kills).
  void cancel(const std::vector<std::string>& batch_ids, bool force) override;

  // Takes over the batches of open "slurm" attempts whose batch file is in shared_dir and whose
  // leases nobody renewed for lease_s / 2 (their driver was stopped; a live driver renews at every
  // poll, at least every lease_s / 3); returns their ids.
  std::vector<std::string> adopt();

  // Lines describing what happened since the last call (submissions, ingests, failures).
  std::vector<std::string> take_events();
  std::int64_t claimed() const { return claimed_; }

 private:
  struct CaseSlot {
    db::JobId job;
    int attempt = 0;
    std::string case_key;
    std::int64_t seed = 0;
    bool resolved = false;
  };
  struct TaskSlot {
    int index = 0;
    std::int64_t array_job_id = 0;  // 0 = never submitted
    int array_task = -1;
    std::vector<CaseSlot> cases;
    std::optional<double> unknown_since;
    bool resolved() const;
    std::string label() const;
  };
  struct ArrayChunkInfo {
    std::int64_t array_job_id = 0;
    int offset = 0;
    int count = 0;
  };
  struct Batch {
    std::string id, worker_id;
    std::filesystem::path dir;
    double submitted_at = 0.0;
    std::vector<ArrayChunkInfo> arrays;
    std::vector<TaskSlot> tasks;
    bool cancelled = false;
    bool all_completed = true;  // every task ended COMPLETED 0:0
    int done = 0, failed = 0, stale = 0;
    std::vector<db::JobId> failed_jobs;
  };

  void write_batch_file(const Batch& batch) const;
  void resolve_task(Batch& batch, TaskSlot& task, const std::optional<TaskRecord>& record, double now);
  void ingest_result(Batch& batch, CaseSlot& c, const CaseResult& result, double now);
  void record_failure(Batch& batch, CaseSlot& c, db::FailureClass cls, const std::string& message,
                      std::optional<int> exit_code, std::optional<int> signal, double now,
                      std::optional<bool> retryable = std::nullopt);  // default: the class's policy
  int effective_array_max();

  SlurmBackendOptions o_;
  SlurmClient& client_;
  const Clock& clock_;
  db::Connection c_;
  std::map<std::string, Batch> batches_;
  std::vector<std::string> events_;
  std::optional<int> cluster_max_array_;
  std::int64_t claimed_ = 0;
  int counter_ = 0;
};

}  // namespace sievebench::jobs::slurm
