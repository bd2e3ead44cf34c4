#include "jobs/execution/slurm/task_record.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <map>
#include <stdexcept>
#include <utility>

#include "jobs/execution/slurm/text_fields.h"

namespace sievebench::jobs::slurm {
namespace {

struct StateName {
  SlurmState state;
  std::string_view name;
};

constexpr std::array kStateNames{
    StateName{SlurmState::pending, "PENDING"},       StateName{SlurmState::running, "RUNNING"},
    StateName{SlurmState::suspended, "SUSPENDED"},   StateName{SlurmState::completing, "COMPLETING"},
    StateName{SlurmState::configuring, "CONFIGURING"}, StateName{SlurmState::requeued, "REQUEUED"},
    StateName{SlurmState::requeued, "REQUEUE_FED"},  StateName{SlurmState::requeued, "REQUEUE_HOLD"},
    StateName{SlurmState::resizing, "RESIZING"},     StateName{SlurmState::stopped, "STOPPED"},
    StateName{SlurmState::signaling, "SIGNALING"},   StateName{SlurmState::stage_out, "STAGE_OUT"},
    StateName{SlurmState::completed, "COMPLETED"},   StateName{SlurmState::failed, "FAILED"},
    StateName{SlurmState::timeout, "TIMEOUT"},       StateName{SlurmState::out_of_memory, "OUT_OF_MEMORY"},
    StateName{SlurmState::cancelled, "CANCELLED"},   StateName{SlurmState::node_fail, "NODE_FAIL"},
    StateName{SlurmState::preempted, "PREEMPTED"},   StateName{SlurmState::boot_fail, "BOOT_FAIL"},
    StateName{SlurmState::deadline, "DEADLINE"},     StateName{SlurmState::revoked, "REVOKED"},
    StateName{SlurmState::special_exit, "SPECIAL_EXIT"}, StateName{SlurmState::unknown, "UNKNOWN"},
};

}  // namespace

SlurmState parse_slurm_state(std::string_view text) {
  text = trim(text);
  std::size_t end = 0;
  while (end < text.size() && (std::isupper(static_cast<unsigned char>(text[end])) || text[end] == '_')) {
    ++end;
  }
  const std::string_view word = text.substr(0, end);
  for (const auto& entry : kStateNames) {
    if (entry.name == word) return entry.state;
  }
  return SlurmState::unknown;
}

std::string_view to_string(SlurmState state) {
  for (const auto& entry : kStateNames) {
    if (entry.state == state) return entry.name;
  }
  return "UNKNOWN";
}

bool is_terminal(SlurmState state) {
  switch (state) {
    case SlurmState::completed: case SlurmState::failed: case SlurmState::timeout:
    case SlurmState::out_of_memory: case SlurmState::cancelled: case SlurmState::node_fail:
    case SlurmState::preempted: case SlurmState::boot_fail: case SlurmState::deadline:
    case SlurmState::revoked: case SlurmState::special_exit:
      return true;
    default:
      return false;
  }
}

ExitStatus parse_exit_status(std::string_view text) {
  text = trim(text);
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) {
    throw std::invalid_argument("exit status '" + std::string(text) + "' is not 'exit:signal'");
  }
  const auto code = parse_int(text.substr(0, colon));
  const auto sig = parse_int(text.substr(colon + 1));
  if (!code || !sig) {
    throw std::invalid_argument("exit status '" + std::string(text) + "' is not 'exit:signal'");
  }
  return {static_cast<int>(*code), static_cast<int>(*sig)};
}

std::vector<int> expand_index_expression(std::string_view text) {
  const std::string original(text);
  auto fail = [&]() -> std::vector<int> {
    throw std::invalid_argument("array index expression '" + original + "' is not understood");
  };
  text = trim(text);
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string_view::npos) return fail();
    const std::string_view rest = text.substr(close + 1);
    if (!rest.empty() && rest.front() != '%') return fail();
    text = text.substr(1, close - 1);
  }
  if (const auto pct = text.find('%'); pct != std::string_view::npos) {
    if (!parse_int(text.substr(pct + 1))) return fail();
    text = text.substr(0, pct);
  }
  std::vector<int> out;
  for (std::string_view part : split(text, ',')) {
    std::int64_t step = 1;
    if (const auto colon = part.find(':'); colon != std::string_view::npos) {
      const auto s = parse_int(part.substr(colon + 1));
      if (!s || *s <= 0) return fail();
      step = *s;
      part = part.substr(0, colon);
    }
    const auto dash = part.find('-');
    const auto first = parse_int(part.substr(0, dash));
    const auto last = dash == std::string_view::npos ? first : parse_int(part.substr(dash + 1));
    if (!first || !last || *first < 0 || *last < *first) return fail();
    for (std::int64_t i = *first; i <= *last; i += step) out.push_back(static_cast<int>(i));
  }
  if (out.empty()) return fail();
  return out;
}

std::string TaskRecord::label() const {
  std::string s = std::to_string(array_job_id);
  if (task_id >= 0) {
    s += '_';
    s += std::to_string(task_id);
  }
  return s;
}

std::vector<TaskRecord> latest_per_task(const std::vector<TaskRecord>& records) {
  std::map<std::pair<std::int64_t, int>, std::size_t> last;
  for (std::size_t i = 0; i < records.size(); ++i) {
    last[{records[i].array_job_id, records[i].task_id}] = i;
  }
  std::vector<TaskRecord> out;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (last[{records[i].array_job_id, records[i].task_id}] == i) out.push_back(records[i]);
  }
  return out;
}

std::optional<TaskRecord> find_task(const std::vector<TaskRecord>& records, std::int64_t array_job_id,
                                    int task_id) {
  std::optional<TaskRecord> found;
  for (const auto& r : records) {
    if (r.array_job_id == array_job_id && r.task_id == task_id) found = r;
  }
  return found;
}

std::vector<std::optional<TaskRecord>> tasks_of_array(const std::vector<TaskRecord>& records,
                                                      std::int64_t array_job_id, int task_count) {
  std::vector<std::optional<TaskRecord>> out(static_cast<std::size_t>(std::max(task_count, 0)));
  std::optional<TaskRecord> whole;
  for (const auto& r : records) {
    if (r.array_job_id != array_job_id) continue;
    if (r.task_id < 0) {
      whole = r;
    } else if (r.task_id < task_count) {
      out[static_cast<std::size_t>(r.task_id)] = r;
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i] || !whole) continue;
    out[i] = *whole;
    out[i]->task_id = static_cast<int>(i);
    out[i]->raw_job_id = 0;
  }
  return out;
}

}  // namespace sievebench::jobs::slurm
