// `sievebench run-task MANIFEST`: what one Slurm array task does on its compute node. Never opens
// the database; everything goes through files in the task's result directory (result_file.h).
//
// For each case of the manifest, in order:
//   * a case that already has a verified result or a failure record (the task was started again)
//     is skipped;
//   * the case is one run_attempt (jobs/execution/attempt.h: parse, automatic resolution with a
//     pilot shared by the task's cases of one scene family, the run, the case's time_limit_s) and
//     every outcome is one file, written atomically: a result + done marker (with the resolution
//     record), or a .failed record with run_attempt's failure class, message and retry flag, the
//     same as a local worker records;
//   * when `time_warning` is set (the handler of the --signal=B:USR1@T warning that sbatch asks
//     for ahead of the time limit), the running case stops at its next progress call, is recorded
//     as a clean timeout, the remaining cases are not started, and the task ends with
//     kCleanTimeoutExitCode (124). The service then attributes the unstarted cases to the task's
//     timeout.
// SIGTERM (scancel, or the hard limit without a warning) is not handled: the process dies and the
// service takes the cause from Slurm (CANCELLED / TIMEOUT) for every case without a file.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "jobs/analysis/auto_resolution.h"

namespace sievebench::jobs::slurm {

struct RunTaskOptions {
  // The shared directory of the service (`run-task --shared-dir`): every file is written below it,
  // in the manifest's result_dir (manifest.h confined_result_dir); anything else is refused.
  std::filesystem::path shared_dir;
  RunFunction run;                          // solver::run, or a test double
  std::string solver_name = "dem";          // written into each result file (jobs/documents/convert.h)
  std::string git_hash;                     // sievebench::kGitHash of this build
  const std::atomic<bool>* time_warning = nullptr;
  std::int64_t progress_every_steps = 200;  // RunHooks::progress_every_steps
};

struct RunTaskSummary {
  int cases = 0, done = 0, failed = 0, skipped = 0;
  bool timed_out = false;             // stopped by time_warning
  std::vector<std::string> messages;  // one line per case
  // 0 when every case has its file, kCleanTimeoutExitCode after a time warning.
  int exit_code() const;
};

// Throws FormatError / std::runtime_error when the manifest cannot be read or its result_dir is not
// inside options.shared_dir (nothing is written), std::runtime_error when a result file cannot be
// written.
RunTaskSummary run_task(const std::filesystem::path& manifest_path, const RunTaskOptions& options);

}  // namespace sievebench::jobs::slurm
