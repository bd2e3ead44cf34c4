// SIGINT/SIGTERM handling of the long-running commands (work, worker, demo): the handler only
// counts signals; the loops poll the counter and stop gracefully (see jobs/execution/worker.h, jobs/execution/pool.h).
#pragma once

#include <atomic>

namespace sievebench::cli {

// Installs the handlers (idempotent; no SA_RESTART) and returns the process-wide counters.
struct StopSignals {
  std::atomic<int> count{0};
  std::atomic<bool> requested{false};
  std::atomic<int> last{0};  // number of the last signal received (SIGINT or SIGTERM)
};
StopSignals& install_stop_handlers();

}  // namespace sievebench::cli
