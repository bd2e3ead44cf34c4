#include "jobs/execution/slurm/squeue_parse.h"

#include <stdexcept>

#include "jobs/execution/slurm/text_fields.h"

namespace sievebench::jobs::slurm {

std::vector<TaskRecord> parse_squeue(std::string_view text) {
  std::vector<TaskRecord> out;
  for (std::string_view line : lines(text)) {
    const auto f = split(line, '|');
    auto fail = [&](const std::string& why) {
      throw std::invalid_argument("squeue line '" + std::string(line) + "': " + why);
    };
    if (f.size() != 6) fail("expected 6 '|'-separated fields (format " + std::string(kSqueueFormat) + ")");
    const auto raw = parse_int(f[1]);
    const auto array_id = parse_int(f[2]);
    if (!raw || !array_id) fail("job ids are not integers");
    TaskRecord base;
    base.array_job_id = *array_id;
    base.raw_job_id = *raw;
    base.state_text = std::string(trim(f[4]));
    base.state = parse_slurm_state(base.state_text);
    base.reason = std::string(trim(f[5]));
    const std::string_view task = trim(f[3]);
    if (task == "N/A") {
      out.push_back(base);
      continue;
    }
    std::vector<int> ids;
    try {
      ids = expand_index_expression(task);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    if (ids.size() > 1) base.raw_job_id = 0;
    for (int id : ids) {
      TaskRecord r = base;
      r.task_id = id;
      out.push_back(r);
    }
  }
  return out;
}

bool is_squeue_unknown_job_error(std::string_view stderr_text) {
  return stderr_text.find("Invalid job id specified") != std::string_view::npos;
}

}  // namespace sievebench::jobs::slurm
