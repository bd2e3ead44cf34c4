#include "jobs/execution/slurm/failure_class.h"

#include <sstream>

namespace sievebench::jobs::slurm {
namespace {

std::string describe(const TaskRecord& r) {
  std::ostringstream s;
  s << "Slurm " << (r.state_text.empty() ? std::string(to_string(r.state)) : r.state_text);
  if (r.signal != 0) {
    s << ", signal " << r.signal;
  } else if (r.exit_code != 0) {
    s << ", exit code " << r.exit_code;
  }
  s << " (job " << r.label();
  if (r.raw_job_id != 0) s << ", raw " << r.raw_job_id;
  s << ")";
  if (!r.reason.empty() && r.reason != "None") s << ", reason " << r.reason;
  return s.str();
}

}  // namespace

TaskVerdict classify(const TaskRecord& record, int clean_timeout_exit_code) {
  TaskVerdict v;
  v.message = describe(record);
  if (!is_terminal(record.state)) {
    v.kind = record.state == SlurmState::unknown ? TaskVerdict::Kind::failed : TaskVerdict::Kind::active;
    if (v.kind == TaskVerdict::Kind::failed) v.failure = db::FailureClass::error;
    return v;
  }
  v.kind = TaskVerdict::Kind::failed;
  const bool clean_timeout = record.signal == 0 && record.exit_code == clean_timeout_exit_code;
  switch (record.state) {
    case SlurmState::completed:
      if (record.signal != 0) {
        v.failure = db::FailureClass::crash;
      } else if (record.exit_code == 0) {
        v.kind = TaskVerdict::Kind::finished;
      } else {
        v.failure = clean_timeout ? db::FailureClass::timeout : db::FailureClass::error;
      }
      break;
    case SlurmState::timeout: case SlurmState::deadline:
      v.failure = db::FailureClass::timeout;
      break;
    case SlurmState::out_of_memory:
      v.failure = db::FailureClass::out_of_memory;
      break;
    case SlurmState::cancelled: case SlurmState::revoked:
      v.failure = db::FailureClass::cancelled;
      break;
    case SlurmState::node_fail: case SlurmState::boot_fail: case SlurmState::preempted:
      v.failure = db::FailureClass::node_failure;
      break;
    case SlurmState::failed:
      if (record.signal != 0) {
        v.failure = db::FailureClass::crash;
      } else {
        v.failure = clean_timeout ? db::FailureClass::timeout : db::FailureClass::error;
      }
      break;
    default:
      v.failure = db::FailureClass::error;
      break;
  }
  if (clean_timeout && v.failure == db::FailureClass::timeout && record.state != SlurmState::timeout) {
    v.message += ": clean timeout recorded by the task";
  }
  return v;
}

CaseOutcome resolve_case(const TaskVerdict& task, bool result_valid, std::string_view result_problem) {
  CaseOutcome out;
  if (result_valid) {
    out.succeeded = true;
    return out;
  }
  if (task.kind == TaskVerdict::Kind::active) {
    out.message = "task still active: " + task.message;
    return out;
  }
  if (task.kind == TaskVerdict::Kind::failed && task.failure) {
    out.failure = task.failure;
    out.message = task.message;
  } else {
    out.failure = db::FailureClass::missing_result;
    out.message = task.message;
  }
  if (!result_problem.empty()) out.message += "; " + std::string(result_problem);
  return out;
}

}  // namespace sievebench::jobs::slurm
