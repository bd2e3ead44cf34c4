// Finished (and running) tasks from sacct: the accounting database's view, the one to trust after a
// job left squeue, when the cluster runs slurmdbd.
#pragma once

#include <string_view>
#include <vector>

#include "jobs/execution/slurm/task_record.h"

namespace sievebench::jobs::slurm {

// The --format used by sacct_argv (slurm_commands.h) and expected by parse_sacct.
inline constexpr std::string_view kSacctFormat = "JobID,JobIDRaw,State,ExitCode,Reason";

// Parses `sacct --noheader --parsable2 --format=<kSacctFormat>` output (with or without -X).
// JobID forms: "12" (plain job), "12_3" (array task), "12_[4-9%2]" (pending tasks not yet split off,
// expanded, raw_job_id 0), "12+0" (heterogeneous component, kept as job 12) and steps
// "12_3.batch" / "12_3.extern" / "12_3.0". Steps are folded into their allocation: when the
// allocation reports 0:0 but the batch step ended by a signal or non-zero code (a CANCELLED job
// reports 0:0, its batch step 0:15), the step's status is used. A step line without its allocation
// line yields no record. Lines in the "--parsable" form (trailing '|') are accepted too.
// Throws std::invalid_argument naming the line for a malformed line.
std::vector<TaskRecord> parse_sacct(std::string_view text);

// True for sacct's answer on a cluster without accounting ("Slurm accounting storage is disabled");
// the caller then falls back to the jobcomp log or scontrol (jobcomp_parse.h).
bool is_sacct_disabled_error(std::string_view stderr_text);

}  // namespace sievebench::jobs::slurm
