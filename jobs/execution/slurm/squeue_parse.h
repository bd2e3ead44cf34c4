// Active tasks from squeue, answered by slurmctld (cheap; finished jobs leave squeue at once).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "jobs/execution/slurm/task_record.h"

namespace sievebench::jobs::slurm {

// The --format used by squeue_argv (slurm_commands.h) and expected by parse_squeue:
// %i job id as printed ("12_3"), %A raw job id, %F array job id, %K array task id ("N/A" for a
// non-array job, a range such as "4-9%2" for pending tasks printed together), %T long state, %r reason.
inline constexpr std::string_view kSqueueFormat = "%i|%A|%F|%K|%T|%r";

// Parses `squeue --noheader --array --format=<kSqueueFormat>` output, one record per task (a pending
// range is expanded, raw_job_id 0). exit_code/signal stay 0 (squeue does not report them).
// Throws std::invalid_argument naming the line for a malformed line.
std::vector<TaskRecord> parse_squeue(std::string_view text);

// squeue exits 1 with "Invalid job id specified" when none of the requested ids is known any more;
// that is an empty answer, not an error.
bool is_squeue_unknown_job_error(std::string_view stderr_text);

}  // namespace sievebench::jobs::slurm
