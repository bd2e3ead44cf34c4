// What a finished Slurm task means for the cases it ran: the scheduler's verdict is only half of it;
// a case succeeds only with a valid result file (COMPLETED without one is a failure).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "db/records.h"
#include "jobs/execution/slurm/task_record.h"

namespace sievebench::jobs::slurm {

// Failures are classified in the queue's one vocabulary, db::FailureClass (db/records.h
// kFailureClasses: names, meanings, retry policy). Slurm states map to it in classify():
// TIMEOUT/DEADLINE -> timeout, OUT_OF_MEMORY -> out_of_memory, CANCELLED/REVOKED -> cancelled,
// a signal -> crash, NODE_FAIL/BOOT_FAIL/PREEMPTED -> node_failure, a non-zero exit, SPECIAL_EXIT or
// an unknown state -> error; a COMPLETED task without a valid result file -> missing_result.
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
  std::optional<db::FailureClass> failure;
  std::string message;  // e.g. "Slurm FAILED, exit code 3 (job 12_3, raw 15)"
};

TaskVerdict classify(const TaskRecord& record, int clean_timeout_exit_code = kCleanTimeoutExitCode);

struct CaseOutcome {
  bool succeeded = false;
  std::optional<db::FailureClass> failure;
  std::string message;
};

// Final outcome of one case of a terminal task. `result_valid` = its result file was read and
// verified; `result_problem` says why not otherwise. An active task gives no outcome yet
// (succeeded false, no failure). A valid result wins over the task's state (a
// task killed at its limit keeps the cases it finished); a missing one takes the task's failure,
// or missing_result when the task claims success.
CaseOutcome resolve_case(const TaskVerdict& task, bool result_valid, std::string_view result_problem);

}  // namespace sievebench::jobs::slurm
