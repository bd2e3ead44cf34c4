// `sievebench work -j N`: N worker processes of our own binary behind the Backend interface, and
// the supervision loop (drive) that any Backend can use.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "jobs/execution/backend.h"

namespace sievebench::jobs {

// Each execution is `<executable> worker --db <db_path> --lease-s <lease> [--max-jobs M] <extra>`,
// started with fork + execv, sharing the supervisor's stdout/stderr, environment and process group
// (so a terminal's Ctrl-C reaches the workers too; they stop gracefully on SIGINT and SIGTERM).
// A worker registers as local_worker_id(pid) (jobs/execution/worker.h); when it dies from a signal or exits
// non-zero, poll() fails the attempt it still held: class crash (signal) or error (exit code), and
// frees its fit leases (db::release_fit_leases) so that another worker fits its pending runs now.
// A worker stopped by a signal the supervisor did not send exits with 128 + the signal after
// releasing its job (cli/cmd_worker): an abnormal end, restarted while work remains.
class LocalProcessBackend final : public Backend {
 public:
  explicit LocalProcessBackend(std::string db_path, std::string executable = "/proc/self/exe",
                               std::vector<std::string> extra_worker_args = {});
  ~LocalProcessBackend() override;
  std::string_view name() const override { return "local"; }
  std::string submit(const ExecutionRequest& request) override;
  std::vector<ExecutionStatus> poll(const std::vector<std::string>& external_ids) override;
  void cancel(const std::vector<std::string>& external_ids, bool force) override;
  // local_worker_id of every worker process started so far (restarts included).
  std::vector<std::string> worker_ids() const;

 private:
  struct Child {
    pid_t pid = 0;
    bool cancelled = false;
    std::optional<ExecutionStatus> ended;
  };
  ExecutionStatus on_exit(Child& child, int wait_status);

  std::string db_path_;
  std::string executable_;
  std::vector<std::string> extra_args_;
  std::map<std::string, Child> children_;
};

struct PoolOptions {
  int executions = 1;           // concurrent executions (worker processes)
  double lease_s = 60.0;
  std::int64_t max_jobs = 0;    // total over all executions (split evenly); 0 = until drained
  int max_restarts = -1;        // restarts of abnormally ended executions; -1 = 2 x executions
  double poll_interval_s = 0.2;
  // Graceful-stop grace period: after it (or a second signal) the executions are killed.
  double stop_grace_s = 60.0;
};

struct PoolSummary {
  int started = 0, finished = 0, failed = 0, cancelled = 0, restarted = 0;
  bool interrupted = false;           // a stop signal was received
  bool forced = false;                // executions were killed (second signal or grace period over)
  std::int64_t jobs_recorded = 0;     // jobs of ended executions that the backend recorded as failed
  std::vector<std::string> messages;  // one per abnormally ended execution
};

// Supervises executions until all have ended: starts `executions`, polls every poll_interval_s,
// restarts an abnormally ended one while restarts remain and `has_work()` says the queue still has
// work (queued or running jobs, pending fits). `stop_signals` counts received SIGINT/SIGTERM (written by the caller's
// signal handler): the first cancels gracefully, a second (or the grace period) forcefully.
// `on_tick` is called after every poll (progress display).
PoolSummary drive(Backend& backend, const PoolOptions& options, const std::atomic<int>& stop_signals,
                  const std::function<bool()>& has_work, const std::function<void()>& on_tick = {});

}  // namespace sievebench::jobs
