// Runs a program with an argv vector (fork + execvpe, never a shell) and captures its output.
// Used for sbatch, squeue, sacct, scancel and scontrol, whose exit status matters as much as stdout.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sievebench::jobs::slurm {

struct ProcessOptions {
  // Variables set (or replaced) in the child's environment, e.g. {"SLURM_CONF", "/x/slurm.conf"}.
  std::vector<std::pair<std::string, std::string>> env;
  // Wall-clock limit; on expiry the child's process group gets SIGKILL. <= 0: no limit.
  double timeout_s = 120.0;
};

struct ProcessResult {
  int exit_code = -1;    // exit status when the child exited (signal == 0), else -1
  int signal = 0;        // terminating signal, 0 when the child exited
  bool timed_out = false;
  std::string stdout_text;
  std::string stderr_text;
  bool ok() const { return !timed_out && signal == 0 && exit_code == 0; }
};

// Thrown when the program cannot be started at all (not found, not executable, fork failure).
class ProcessError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// argv[0] is looked up in PATH. The child gets its own process group and stdin from /dev/null.
// Returns after the child has exited and both output pipes are closed.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {});

// "sbatch exited with 1: <first stderr line>" / "... killed by signal 9" / "... timed out after 5 s".
std::string describe_failure(const std::vector<std::string>& argv, const ProcessResult& result);

}  // namespace sievebench::jobs::slurm
