#include "jobs/execution/slurm/jobcomp_parse.h"

#include <stdexcept>

#include "jobs/execution/slurm/text_fields.h"

namespace sievebench::jobs::slurm {
namespace {

std::vector<TaskRecord> records_from_fields(const std::map<std::string, std::string>& kv,
                                            std::string_view line, const char* source) {
  auto fail = [&](const std::string& why) -> std::vector<TaskRecord> {
    throw std::invalid_argument(std::string(source) + " line '" + std::string(line.substr(0, 120)) +
                                "': " + why);
  };
  auto get = [&](const char* key) -> const std::string* {
    const auto it = kv.find(key);
    return it == kv.end() ? nullptr : &it->second;
  };
  const std::string* job_id = get("JobId");
  const std::string* state = get("JobState");
  if (job_id == nullptr || state == nullptr) return fail("no JobId or JobState");
  const auto raw = parse_int(*job_id);
  if (!raw) return fail("JobId '" + *job_id + "' is not an integer");

  TaskRecord base;
  base.raw_job_id = *raw;
  base.array_job_id = *raw;
  base.state_text = *state;
  base.state = parse_slurm_state(*state);
  if (const std::string* exit = get("ExitCode")) {
    try {
      const ExitStatus s = parse_exit_status(*exit);
      base.exit_code = s.exit_code;
      base.signal = s.signal;
    } catch (const std::invalid_argument& e) {
      return fail(e.what());
    }
  }
  if (const std::string* reason = get("Reason")) base.reason = *reason;

  const std::string* array_job = get("ArrayJobId");
  const std::string* array_task = get("ArrayTaskId");
  if (array_job == nullptr || array_task == nullptr || *array_task == "N/A") return {base};
  const auto array_id = parse_int(*array_job);
  if (!array_id) return fail("ArrayJobId '" + *array_job + "' is not an integer");
  base.array_job_id = *array_id;
  std::vector<int> ids;
  try {
    ids = expand_index_expression(*array_task);
  } catch (const std::invalid_argument& e) {
    return fail(e.what());
  }
  std::vector<TaskRecord> out;
  for (int id : ids) {
    TaskRecord r = base;
    r.task_id = id;
    if (ids.size() > 1) r.raw_job_id = 0;
    out.push_back(r);
  }
  return out;
}

}  // namespace

std::map<std::string, std::string> parse_key_values(std::string_view line) {
  std::map<std::string, std::string> out;
  std::string* last = nullptr;
  for (std::string_view word : split(trim(line), ' ')) {
    if (word.empty()) continue;
    const auto eq = word.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      if (last != nullptr) {
        *last += ' ';
        *last += word;
      }
      continue;
    }
    last = &(out[std::string(word.substr(0, eq))] = std::string(word.substr(eq + 1)));
  }
  return out;
}

JobcompChunk parse_jobcomp_log(std::string_view text) {
  JobcompChunk chunk;
  const auto end = text.rfind('\n');
  if (end == std::string_view::npos) return chunk;
  chunk.consumed = end + 1;
  for (std::string_view line : lines(text.substr(0, end + 1))) {
    for (auto& r : records_from_fields(parse_key_values(line), line, "jobcomp")) {
      chunk.records.push_back(std::move(r));
    }
  }
  return chunk;
}

std::vector<TaskRecord> parse_scontrol_jobs(std::string_view text) {
  std::vector<TaskRecord> out;
  for (std::string_view line : lines(text)) {
    for (auto& r : records_from_fields(parse_key_values(line), line, "scontrol")) out.push_back(std::move(r));
  }
  return out;
}

}  // namespace sievebench::jobs::slurm
