// Starting a program as a child process: the one fork/exec of the project (worker processes of the
// local pool, gnuplot for charts, the Slurm client tools).
//
// Contract:
// * argv only, never a shell: argv[0] is a path, or looked up in PATH with search_path; no argument
//   is ever interpreted (user text cannot become code).
// * Descriptor hygiene: the child gets stdin from /dev/null, stdout/stderr as chosen by `output`,
//   and no other descriptor of the parent (every descriptor >= 3 is made close-on-exec in the child
//   before exec, whatever flags the parent opened it with, e.g. database files and sockets).
// * Environment: the parent's, with `env` entries set or replaced.
// * Failure to start (no such program, not executable, a work_dir that cannot be entered, fork or
//   pipe failure) throws ChildProcessError naming the program and errno's text; nothing is left
//   running. A started child's end is an exit code or a terminating signal, never both.
// * No allocation between fork and exec (argv and environment are built before fork).
#pragma once

#include <sys/types.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sievebench::jobs {

struct ChildOptions {
  // Variables set (or replaced) in the child's environment, e.g. {"SLURM_CONF", "/x/slurm.conf"}.
  std::vector<std::pair<std::string, std::string>> env;
  std::string work_dir;            // directory the child starts in; empty: the parent's
  bool search_path = false;        // argv[0] looked up in PATH (execvpe) instead of taken as a path
  bool own_process_group = false;  // setpgid(0, 0): a timeout kills the child's own children too
  enum class Output {
    separate,   // run_child: stdout and stderr captured apart
    merged,     // run_child: stderr into the same pipe as stdout, interleaved as written
    inherited,  // the parent's stdout and stderr (spawn_child)
  };
  Output output = Output::separate;
  // run_child: wall-clock limit; on expiry SIGKILL (to the process group with own_process_group).
  // <= 0: no limit.
  double timeout_s = 0.0;
};

struct ChildResult {
  int exit_code = -1;  // exit status when the child exited (signal == 0), else -1
  int signal = 0;      // terminating signal, 0 when the child exited
  bool timed_out = false;
  std::string stdout_text;  // Output::merged: stdout and stderr together
  std::string stderr_text;
  bool ok() const { return !timed_out && signal == 0 && exit_code == 0; }
};

// The program could not be started at all.
class ChildProcessError : public std::runtime_error {
 public:
  enum class Stage {
    setup,     // empty argv, pipe or fork failure: nothing was started
    work_dir,  // the child could not enter options.work_dir
    exec,      // the program does not exist or cannot be executed
  };
  ChildProcessError(Stage stage, const std::string& message) : std::runtime_error(message), stage_(stage) {}
  Stage stage() const { return stage_; }

 private:
  Stage stage_;
};

// Runs argv to its end (or its timeout), draining both pipes concurrently so that large output
// cannot deadlock. Output::inherited is allowed (nothing captured).
ChildResult run_child(const std::vector<std::string>& argv, const ChildOptions& options = {});

// Starts argv and returns its pid without waiting: the caller reaps it (waitpid) and may signal it.
// Output must be Output::inherited (no one would drain a pipe); timeout_s is ignored.
pid_t spawn_child(const std::vector<std::string>& argv, const ChildOptions& options = {});

// The end of a reaped child from its waitpid status: exit code (or -1) and signal (or 0).
struct ChildEnd {
  int exit_code = -1;
  int signal = 0;
};
ChildEnd decode_wait_status(int wait_status);

// "sbatch exited with 1: <first stderr line>" / "... killed by signal 9" / "... timed out".
std::string describe_failure(const std::vector<std::string>& argv, const ChildResult& result);

}  // namespace sievebench::jobs
