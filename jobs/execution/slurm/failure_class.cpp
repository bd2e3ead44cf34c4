#include "jobs/execution/slurm/failure_class.h"

#include <array>
#include <sstream>
#include <utility>

namespace sievebench::jobs::slurm {
namespace {

constexpr std::array<std::pair<FailureClass, std::string_view>, 11> kNames{{
    {FailureClass::timeout, "timeout"},
    {FailureClass::out_of_memory, "out_of_memory"},
    {FailureClass::cancelled, "cancelled"},
    {FailureClass::crash, "crash"},
    {FailureClass::error, "error"},
    {FailureClass::node_fail, "node_fail"},
    {FailureClass::preempted, "preempted"},
    {FailureClass::missing_result, "missing_result"},
    {FailureClass::lost, "lost"},
    {FailureClass::invalid_scene, "invalid_scene"},
    {FailureClass::unstable, "unstable"},
}};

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

std::string_view to_string(FailureClass failure) {
  for (const auto& [value, name] : kNames) {
    if (value == failure) return name;
  }
  return "error";
}

std::optional<FailureClass> parse_failure_class(std::string_view text) {
  for (const auto& [value, name] : kNames) {
    if (name == text) return value;
  }
  return std::nullopt;
}

bool is_retryable(FailureClass failure) {
  switch (failure) {
    case FailureClass::timeout: case FailureClass::node_fail: case FailureClass::preempted:
    case FailureClass::lost: case FailureClass::missing_result:
      return true;
    default:
      return false;
  }
}

TaskVerdict classify(const TaskRecord& record, int clean_timeout_exit_code) {
  TaskVerdict v;
  v.message = describe(record);
  if (!is_terminal(record.state)) {
    v.kind = record.state == SlurmState::unknown ? TaskVerdict::Kind::failed : TaskVerdict::Kind::active;
    if (v.kind == TaskVerdict::Kind::failed) v.failure = FailureClass::error;
    return v;
  }
  v.kind = TaskVerdict::Kind::failed;
  const bool clean_timeout = record.signal == 0 && record.exit_code == clean_timeout_exit_code;
  switch (record.state) {
    case SlurmState::completed:
      if (record.signal != 0) {
        v.failure = FailureClass::crash;
      } else if (record.exit_code == 0) {
        v.kind = TaskVerdict::Kind::finished;
      } else {
        v.failure = clean_timeout ? FailureClass::timeout : FailureClass::error;
      }
      break;
    case SlurmState::timeout: case SlurmState::deadline:
      v.failure = FailureClass::timeout;
      break;
    case SlurmState::out_of_memory:
      v.failure = FailureClass::out_of_memory;
      break;
    case SlurmState::cancelled: case SlurmState::revoked:
      v.failure = FailureClass::cancelled;
      break;
    case SlurmState::node_fail: case SlurmState::boot_fail:
      v.failure = FailureClass::node_fail;
      break;
    case SlurmState::preempted:
      v.failure = FailureClass::preempted;
      break;
    case SlurmState::failed:
      if (record.signal != 0) {
        v.failure = FailureClass::crash;
      } else {
        v.failure = clean_timeout ? FailureClass::timeout : FailureClass::error;
      }
      break;
    default:
      v.failure = FailureClass::error;
      break;
  }
  if (clean_timeout && v.failure == FailureClass::timeout && record.state != SlurmState::timeout) {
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
    out.failure = FailureClass::missing_result;
    out.message = task.message;
  }
  if (!result_problem.empty()) out.message += "; " + std::string(result_problem);
  return out;
}

}  // namespace sievebench::jobs::slurm
