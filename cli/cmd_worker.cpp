// `sievebench worker` (internal, hidden from the main help): one worker process, started by
// `sievebench work`; can also be started by hand to add capacity to a running queue.
// Stops gracefully on SIGINT/SIGTERM (the running job is released) and then exits with 128 + the
// signal number (130, 143), so that a supervisor sees a worker stopped by someone else as an
// abnormal end. Exit 0 when drained or --max-jobs reached; 1 if the database cannot be used.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/stop_signals.h"
#include "cli/table.h"
#include "jobs/execution/fake_run.h"
#include "jobs/execution/worker.h"
#include "solver/simulation.h"

namespace sievebench::cli {

Action setup_worker(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db";
    double lease_s = 60.0;
    std::int64_t max_jobs = 0;
    double time_limit_s = 0.0;
    double retry_delay_s = 5.0;
    double idle_poll_s = 0.25;
    bool verbose = false;
  };
  auto o = std::make_shared<Options>();
  app.group("");  // internal: not listed in `sievebench --help`
  add_db_option(app, o->db);
  app.add_option("--lease-s", o->lease_s, "lease length in seconds (heartbeat every lease/3)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-jobs", o->max_jobs, "stop after this many jobs (0 = until the queue is drained)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--time-limit-s", o->time_limit_s,
                 "wall-time limit per job for sweeps without time_limit_s (0 = none)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--retry-delay-s", o->retry_delay_s, "delay before a retried (error) job may run again")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--idle-poll-s", o->idle_poll_s, "wait between claims when nothing is ready")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--verbose", o->verbose, "one line per job on stderr");
  return [o]() {
    if (!std::filesystem::exists(o->db)) throw std::runtime_error("no database at " + o->db);
    StopSignals& signals = install_stop_handlers();
    jobs::WorkerOptions w;
    w.identity = jobs::local_worker_info(static_cast<long>(::getpid()));
    w.lease_s = o->lease_s;
    w.max_jobs = o->max_jobs;
    w.retry_delay_s = o->retry_delay_s;
    w.idle_poll_s = o->idle_poll_s;
    if (o->time_limit_s > 0) w.default_time_limit_s = o->time_limit_s;
    jobs::RunFunction run = [](const solver::Scene& s, const solver::RunHooks& h) { return solver::run(s, h); };
    if (const char* fake = std::getenv(std::string(jobs::kFakeSolverEnv).c_str()); fake && *fake && *fake != '0') {
      run = jobs::fake_run;
      w.solver_name = "fake";
    }
    const bool verbose = o->verbose;
    const std::string id = w.identity.worker_id;
    const jobs::WorkerSummary sum = jobs::run_worker(o->db, run, w, &signals.requested, [verbose, id](const jobs::JobReport& r) {
      if (!verbose && r.outcome != jobs::JobOutcome::abandoned) return;
      std::cerr << "worker " << id << ": job " << r.job.value << " attempt " << r.attempt << " "
                << jobs::to_string(r.outcome) << (r.message.empty() ? "" : ": " + r.message) << "\n";
    });
    if (sum.stopped) return 128 + signals.last.load();
    return kExitOk;
  };
}

}  // namespace sievebench::cli
