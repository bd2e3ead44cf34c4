// What a finished Slurm task means for the cases it ran: the scheduler's verdict is only half of it;
// a case succeeds only with a valid result file (COMPLETED without one is a failure).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "jobs/execution/slurm/task_record.h"

namespace sievebench::jobs::slurm {

// Failure classes as stored in the queue's failure_class column (to_string gives the stored text).
enum class FailureClass {
  timeout,         // TIMEOUT / DEADLINE, or the task recorded a clean timeout (kCleanTimeoutExitCode)
  out_of_memory,   // OUT_OF_MEMORY (needs a cgroup-enforcing cluster; a bare SIGKILL is a crash)
  cancelled,       // CANCELLED [by uid], REVOKED
  crash,           // ended by a signal (exit status "0:N", N > 0)
  error,           // non-zero exit code, SPECIAL_EXIT, or a state we do not know
  node_fail,       // NODE_FAIL, BOOT_FAIL
  preempted,       // PREEMPTED
  missing_result,  // scheduler said COMPLETED 0:0 but no valid result file
  lost,            // neither the scheduler nor the result directory knows the task (decided by the poller)
  invalid_scene,   // recorded by run-task: the case's scene was rejected
  unstable,        // recorded by run-task: the solver reported an instability
};

std::string_view to_string(FailureClass failure);
std::optional<FailureClass> parse_failure_class(std::string_view text);

// Worth retrying automatically: the cause lies in the machine, not in the case.
bool is_retryable(FailureClass failure);

// Exit code with which `sievebench run-task` ends after the --signal warning ahead of the time
// limit made it record a clean timeout (124 as GNU timeout(1)).
inline constexpr int kCleanTimeoutExitCode = 124;

struct TaskVerdict {
  enum class Kind {
    active,     // not terminal yet (pending, running, requeued, ...)
    finished,   // COMPLETED 0:0: each case still needs its result file
    failed,     // terminal failure: `failure` says why
  };
  Kind kind = Kind::active;
  std::optional<FailureClass> failure;
  std::string message;  // e.g. "Slurm FAILED, exit code 3 (job 12_3, raw 15)"
};

TaskVerdict classify(const TaskRecord& record, int clean_timeout_exit_code = kCleanTimeoutExitCode);

struct CaseOutcome {
  bool succeeded = false;
  std::optional<FailureClass> failure;
  std::string message;
};

// Final outcome of one case of a terminal task. `result_valid` = its result file was read and
// verified; `result_problem` says why not otherwise. An active task gives no outcome yet
// (succeeded false, no failure). A valid result wins over the task's state (a
// task killed at its limit keeps the cases it finished); a missing one takes the task's failure,
// or missing_result when the task claims success.
CaseOutcome resolve_case(const TaskVerdict& task, bool result_valid, std::string_view result_problem);

}  // namespace sievebench::jobs::slurm
