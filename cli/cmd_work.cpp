// `sievebench work [-j N] [--lease-s S] [--max-jobs M]`: run the queue with N worker processes
// until it is drained. SIGINT/SIGTERM: workers stop at their next step and release their jobs;
// a second signal kills them (their jobs are recorded as crashed and retried).
// `--backend slurm --shared-dir DIR [...]`: the queued jobs run as Slurm array tasks instead
// (jobs/execution/slurm/slurm_work.h); a stop signal leaves the submitted tasks running.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "cli/command.h"
#include "cli/stop_signals.h"
#include "cli/table.h"
#include "cli/work_runner.h"
#include "jobs/execution/slurm/slurm_work.h"

namespace sievebench::cli {

Action setup_work(CLI::App& app) {
  auto o = std::make_shared<WorkRequest>();
  o->db_path = "./sievebench.db";
  o->workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool quiet = false;
  auto q = std::make_shared<bool>(quiet);
  add_db_option(app, o->db_path);
  app.add_option("-j,--jobs", o->workers, "worker processes (default: number of cores)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--lease-s", o->lease_s, "job lease in seconds; a worker silent for longer loses its job")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-jobs", o->max_jobs, "stop after this many jobs in total (0 = until drained)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", *q, "no progress line");
  auto backend = std::make_shared<std::string>("local");
  auto so = std::make_shared<jobs::slurm::SlurmWorkOptions>();
  auto shared_dir = std::make_shared<std::string>();
  auto time_limit_s = std::make_shared<double>(0.0);
  auto signal_ahead_s = std::make_shared<int>(0);
  app.add_option("--backend", *backend, "where the jobs run: local worker processes or Slurm array tasks")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  const std::string g = "Slurm backend (--backend slurm)";
  app.add_option("--shared-dir", *shared_dir, "directory visible at the same path on the compute nodes")->group(g);
  app.add_option("--partition", so->backend.partition, "sbatch --partition (default: the cluster's)")->group(g);
  app.add_option("--array-max", so->backend.array_max, "at most K tasks per job array (default: MaxArraySize)")
      ->check(CLI::NonNegativeNumber)
      ->group(g);
  app.add_option("--cases-per-task", so->backend.cases_per_task, "cases packed into one array task")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str()
      ->group(g);
  app.add_option("--time-limit-s,--time-limit", *time_limit_s,
                 "sbatch --time of every task in seconds (default: sum of the cases' limits + 120 s, else 24 h)")
      ->check(CLI::PositiveNumber)
      ->group(g);
  app.add_option("--signal-ahead-s", *signal_ahead_s,
                 "USR1 warning this long before the limit (default: min(120, 5/6 of the limit))")
      ->check(CLI::PositiveNumber)
      ->group(g);
  app.add_option("--sbatch-arg", so->backend.sbatch_args, "extra sbatch option, repeatable (--sbatch-arg=--mem=2G)")
      ->group(g);
  app.add_option("--poll-s", so->poll_interval_s, "seconds between squeue/sacct polls")
      ->check(CLI::PositiveNumber)
      ->capture_default_str()
      ->group(g);
  return [o, q, backend, so, shared_dir, time_limit_s, signal_ahead_s]() {
    if (*backend == "slurm") {
      if (shared_dir->empty()) throw std::runtime_error("--backend slurm needs --shared-dir");
      so->backend.db_path = o->db_path;
      so->backend.shared_dir = std::filesystem::absolute(*shared_dir).lexically_normal();
      so->backend.executable = std::filesystem::read_symlink("/proc/self/exe").string();
      so->backend.lease_s = o->lease_s;
      if (*time_limit_s > 0) so->backend.time_limit_s = *time_limit_s;
      if (*signal_ahead_s > 0) so->backend.signal_ahead_s = *signal_ahead_s;
      so->max_jobs = o->max_jobs;
      return jobs::slurm::run_slurm_work(*so, install_stop_handlers().count, std::cout, std::cerr);
    }
    o->progress = !*q;
    // Threads of a run ("run": {"threads": N}) are capped at cores / workers, so that -j x threads does
    // not oversubscribe the machine; an OMP_THREAD_LIMIT the user set is kept (docs/threading.md).
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const std::string limit = std::to_string(std::max(1u, cores / static_cast<unsigned>(o->workers)));
    ::setenv("OMP_THREAD_LIMIT", limit.c_str(), 0);
    return run_work(*o);
  };
}

}  // namespace sievebench::cli
