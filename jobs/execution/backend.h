// Backend: where the attempts of queued jobs are executed (local processes now; Slurm later).
//
// The queue database owns every job's state; a backend only starts *executions* (a local worker
// process, a Slurm array task), tells how they end, and cancels them. The contract that keeps the
// queue consistent:
//   * an execution records its own results and failures through the fenced db calls (local
//     workers do that directly; a Slurm task returns result files that the service ingests);
//   * when an execution ends abnormally (signal, non-zero exit, node lost), the backend closes
//     every attempt that execution still held as failed (class crash / node_failure / ...) before
//     poll() reports it, and lists those jobs in ExecutionStatus::failed_jobs; whatever it cannot
//     attribute is left to the lease reaper (db::reap_expired), so nothing is ever lost.
// submit/poll/cancel are not thread-safe; one supervisor drives a backend (jobs/execution/pool.h drive()).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/records.h"

namespace sievebench::jobs {

struct ExecutionRequest {
  std::int64_t max_jobs = 0;  // jobs this execution may claim; 0 = until the queue is drained
  double lease_s = 60.0;      // lease of every claimed job (heartbeat every lease_s / 3)
};

enum class ExecutionState {
  running,
  finished,   // ended normally (local: exit code 0)
  failed,     // ended abnormally: exit_code != 0 or a signal
  cancelled,  // ended after cancel()
};

struct ExecutionStatus {
  std::string external_id;  // local: the worker's pid; Slurm: "<array job id>_<task>"
  ExecutionState state = ExecutionState::running;
  std::optional<int> exit_code;
  std::optional<int> signal;
  std::string message;                 // e.g. "worker host:1234 killed by signal 9 (Killed)"
  std::vector<db::JobId> failed_jobs;  // attempts closed as failed because the execution died
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string_view name() const = 0;
  // Starts one execution; returns its external id. Throws std::runtime_error if it cannot start.
  virtual std::string submit(const ExecutionRequest& request) = 0;
  // Current status of each given execution, in the order given (unknown ids: state failed).
  virtual std::vector<ExecutionStatus> poll(const std::vector<std::string>& external_ids) = 0;
  // Asks the executions to stop: graceful (local: SIGTERM; running jobs are released) or, with
  // force, immediate (local: SIGKILL; their leases expire or poll() records them as crashed).
  virtual void cancel(const std::vector<std::string>& external_ids, bool force) = 0;
};

}  // namespace sievebench::jobs
