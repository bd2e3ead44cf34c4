// `sievebench run-task --shared-dir DIR MANIFEST` (internal, hidden from the main help): runs on a
// Slurm compute node as the batch shell of one array task (jobs/execution/slurm/run_task.h); writes only below
// DIR (the service's --shared-dir), where the manifest's result_dir names. Never opens the database. SIGUSR1
// (the --signal warning ahead of the time limit) records a clean timeout and exits 124.
// Exit 0 when every case has its result or failure file; 1 if the manifest cannot be read or a
// file cannot be written.
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "jobs/execution/fake_run.h"
#include "jobs/execution/slurm/run_task.h"
#include "sievebench/version.h"
#include "solver/simulation.h"

namespace sievebench::cli {
namespace {

std::atomic<bool> g_time_warning{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free atomic");

void on_time_warning(int) { g_time_warning.store(true); }

}  // namespace

Action setup_run_task(CLI::App& app) {
  auto manifest = std::make_shared<std::string>();
  auto shared_dir = std::make_shared<std::string>();
  app.group("");  // internal: started by the batch script of `work --backend slurm`
  app.add_option("MANIFEST", *manifest, "task manifest written by `work --backend slurm`")->required();
  app.add_option("--shared-dir", *shared_dir,
                 "the service's shared directory: results are written only below it, where the manifest says")
      ->required();
  return [manifest, shared_dir]() {
    struct sigaction sa {};
    sa.sa_handler = on_time_warning;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGUSR1, &sa, nullptr);
    jobs::slurm::RunTaskOptions o;
    o.shared_dir = *shared_dir;
    o.run = [](const solver::Scene& s, const solver::RunHooks& h) { return solver::run(s, h); };
    if (const char* fake = std::getenv(std::string(jobs::kFakeSolverEnv).c_str()); fake && *fake && *fake != '0') {
      o.run = jobs::fake_run;
      o.solver_name = "fake";
    }
    o.git_hash = kGitHash;
    o.time_warning = &g_time_warning;
    const jobs::slurm::RunTaskSummary sum = jobs::slurm::run_task(*manifest, o);
    // Slurm keeps stdout in the task's log file: one line per case, always.
    for (const std::string& m : sum.messages) std::cout << "run-task: " << m << "\n";
    if (sum.timed_out) std::cout << "run-task: stopped by the time-limit warning\n";
    return sum.exit_code();
  };
}

}  // namespace sievebench::cli
