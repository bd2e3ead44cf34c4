// `sievebench work --backend slurm`: the service-side loop over a SlurmBackend. Each round it
// submits one batch with every ready queued job (while --max-jobs allows), polls all live batches
// (ingesting results, recording failures, renewing leases), and ends when no batch is live and no
// job is queued. Jobs requeued for a retry, or by `rerun` while the loop runs, are picked up.
// At start it adopts the batches of a previous driver whose attempts are still open (same
// shared directory). A stop signal ends the loop at once WITHOUT cancelling anything: the Slurm
// tasks keep running and a later `work --backend slurm` (within the lease) collects them.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "jobs/execution/slurm/process_runner.h"
#include "jobs/execution/slurm/slurm_backend.h"

namespace sievebench::jobs::slurm {

struct SlurmWorkOptions {
  SlurmBackendOptions backend;
  ProcessOptions slurm_process;  // environment and timeout of the Slurm client tools
  double poll_interval_s = 10.0;
  std::int64_t max_jobs = 0;     // jobs claimed in total; 0 = until the queue is drained
};

struct SlurmWorkSummary {
  int batches = 0, adopted = 0;
  std::int64_t claimed = 0;
  bool interrupted = false;
};

// Drives `backend` until done; `on_event` gets every event line of the backend. Throws if the
// database cannot be used, and SharedSettleUnsupported when queued jobs start from a shared bed.
SlurmWorkSummary drive_slurm(SlurmBackend& backend, const SlurmWorkOptions& options, const std::string& db_path,
                             const std::atomic<int>& stop_signals, const std::function<void(const std::string&)>& on_event);

// The whole command: CommandSlurmClient + SlurmBackend + drive_slurm, event lines to `out`, a
// summary line at the end. Returns the exit code (0; 1 when interrupted).
int run_slurm_work(const SlurmWorkOptions& options, const std::atomic<int>& stop_signals, std::ostream& out,
                   std::ostream& err);

}  // namespace sievebench::jobs::slurm
