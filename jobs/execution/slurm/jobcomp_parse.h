// Slurm's "Key=Value ..." job records: the jobcomp/filetxt completion log (one line per finished job,
// written by slurmctld; the cluster of scripts/slurm-local-cluster.sh has no slurmdbd) and
// `scontrol --oneliner show job` (kept by slurmctld for MinJobAge after the end). Both are the
// fallback when sacct says accounting is disabled.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "jobs/execution/slurm/task_record.h"

namespace sievebench::jobs::slurm {

// Splits one record line into its fields. A space-separated word without '=' belongs to the value
// before it (values such as Command= or WorkDir= may contain spaces; a value containing " X=" cannot
// be told apart from a new field and is split there).
std::map<std::string, std::string> parse_key_values(std::string_view line);

struct JobcompChunk {
  std::vector<TaskRecord> records;  // in log order; a requeued job appears several times
  std::size_t consumed = 0;         // bytes of complete lines parsed; resume reading the file here
};

// Parses the complete lines of a jobcomp/filetxt log (an unterminated last line is left for the next
// read: slurmctld may be writing it). Uses JobId (raw), ArrayJobId, ArrayTaskId, JobState, ExitCode.
// Note: jobcomp writes ExitCode=0:0 for a CANCELLED job (the signal is lost) and has no Reason;
// tasks cancelled while pending appear as ONE record "JobId=<array id>" without ArrayJobId and
// ArrayTaskId (task_id -1): see tasks_of_array (task_record.h).
// Throws std::invalid_argument naming the line for a record without JobId or JobState.
JobcompChunk parse_jobcomp_log(std::string_view text);

// Parses `scontrol --oneliner show job [<ids>]` output (one job per line): JobId, ArrayJobId,
// ArrayTaskId (a pending range such as "4-9%2" is expanded), JobState, ExitCode, Reason.
std::vector<TaskRecord> parse_scontrol_jobs(std::string_view text);

}  // namespace sievebench::jobs::slurm
