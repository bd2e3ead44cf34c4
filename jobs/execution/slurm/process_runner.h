// The Slurm client tools (sbatch, squeue, sacct, scancel, scontrol) as child processes
// (jobs/io/child_process.h): argv looked up in PATH, never a shell, their own process group (a
// timeout kills what they started), stdout and stderr captured apart, since the exit status matters
// as much as stdout.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "jobs/io/child_process.h"

namespace sievebench::jobs::slurm {

struct ProcessOptions {
  // Variables set (or replaced) in the child's environment, e.g. {"SLURM_CONF", "/x/slurm.conf"}.
  std::vector<std::pair<std::string, std::string>> env;
  // Wall-clock limit; on expiry the child's process group gets SIGKILL. <= 0: no limit.
  double timeout_s = 120.0;
};

using ProcessResult = ChildResult;
// Thrown when the program cannot be started at all (not found, not executable, fork failure).
using ProcessError = ChildProcessError;

// Returns after the child has exited and both output pipes are closed. describe_failure
// (jobs/io/child_process.h) gives "sbatch exited with 1: <first stderr line>".
inline ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {}) {
  ChildOptions o;
  o.env = options.env;
  o.search_path = true;
  o.own_process_group = true;
  o.timeout_s = options.timeout_s;
  return run_child(argv, o);
}

}  // namespace sievebench::jobs::slurm
