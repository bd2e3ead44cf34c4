#include "jobs/execution/slurm/sacct_parse.h"

#include <map>
#include <stdexcept>
#include <string>

#include "jobs/execution/slurm/text_fields.h"

namespace sievebench::jobs::slurm {
namespace {

struct JobId {
  std::int64_t array_job_id = 0;
  std::vector<int> task_ids;  // empty for a plain job
  std::string step;           // "" for the allocation, else "batch", "extern", "0", ...
};

JobId parse_job_id(std::string_view text) {
  JobId id;
  text = trim(text);
  if (const auto dot = text.find('.'); dot != std::string_view::npos) {
    id.step = std::string(text.substr(dot + 1));
    text = text.substr(0, dot);
  }
  if (const auto plus = text.find('+'); plus != std::string_view::npos) text = text.substr(0, plus);
  const auto underscore = text.find('_');
  const auto base = parse_int(text.substr(0, underscore));
  if (!base) throw std::invalid_argument("JobID '" + std::string(text) + "' is not understood");
  id.array_job_id = *base;
  if (underscore != std::string_view::npos) id.task_ids = expand_index_expression(text.substr(underscore + 1));
  return id;
}

}  // namespace

std::vector<TaskRecord> parse_sacct(std::string_view text) {
  std::vector<TaskRecord> out;
  std::map<std::pair<std::int64_t, int>, std::size_t> index;
  for (std::string_view line : lines(text)) {
    auto f = split(line, '|');
    if (f.size() == 6 && f[5].empty()) f.pop_back();
    auto fail = [&](const std::string& why) {
      throw std::invalid_argument("sacct line '" + std::string(line) + "': " + why);
    };
    if (f.size() != 5) fail("expected 5 '|'-separated fields (format " + std::string(kSacctFormat) + ")");
    JobId id;
    ExitStatus status;
    try {
      id = parse_job_id(f[0]);
      status = parse_exit_status(f[3]);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    const std::vector<int> tasks = id.task_ids.empty() ? std::vector<int>{-1} : id.task_ids;
    if (!id.step.empty()) {
      if (id.step != "batch") continue;
      for (int t : tasks) {
        const auto it = index.find({id.array_job_id, t});
        if (it == index.end()) continue;
        TaskRecord& r = out[it->second];
        if (r.exit_code == 0 && r.signal == 0 && (status.exit_code != 0 || status.signal != 0)) {
          r.exit_code = status.exit_code;
          r.signal = status.signal;
        }
      }
      continue;
    }
    const std::string_view raw_text = trim(f[1]);
    const auto raw = parse_int(raw_text.substr(0, raw_text.find('.')));
    for (int t : tasks) {
      TaskRecord r;
      r.array_job_id = id.array_job_id;
      r.task_id = t;
      r.raw_job_id = tasks.size() == 1 && raw ? *raw : 0;
      r.state_text = std::string(trim(f[2]));
      r.state = parse_slurm_state(r.state_text);
      r.exit_code = status.exit_code;
      r.signal = status.signal;
      r.reason = std::string(trim(f[4]));
      index[{r.array_job_id, t}] = out.size();
      out.push_back(std::move(r));
    }
  }
  return out;
}

bool is_sacct_disabled_error(std::string_view stderr_text) {
  return stderr_text.find("accounting storage is disabled") != std::string_view::npos;
}

}  // namespace sievebench::jobs::slurm
