// Command lines for the Slurm client tools, as argv vectors for run_process (never a shell string),
// and the parsing of what sbatch and scontrol print back.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sievebench::jobs::slurm {

// Indices first..last of one array submission, at most `max_parallel` running at once (0 = no cap).
struct ArrayRange {
  int first = 0;
  int last = 0;
  int max_parallel = 0;
};

// "0-9%4"; "0-9" without a cap; "3" for a single index.
std::string format_array_spec(const ArrayRange& range);

struct SbatchRequest {
  std::string program = "sbatch";
  std::string script_path;          // batch script run for every array task
  std::vector<std::string> script_args;
  std::string job_name;             // --job-name (the run/batch id, so sacct --name finds it)
  std::string partition;            // --partition; empty = the cluster's default
  ArrayRange array;
  double time_limit_s = 0.0;        // > 0; Slurm counts whole minutes, so it is rounded up to one
  int signal_ahead_s = 0;           // > 0: --signal=B:<signal_name>@<s> (Slurm may send it up to 60 s earlier)
  std::string signal_name = "USR1";
  std::string output_path;          // --output, may use %A (array job id) and %a (task id)
  std::string error_path;           // --error; empty = into output_path
  std::string working_dir;          // --chdir; empty = sbatch's working directory
  std::vector<std::string> extra_args;  // placed before the script, e.g. "--mem=2G", "--oversubscribe"
};

// Throws std::invalid_argument naming the field for: empty script_path/job_name/output_path, an
// invalid array range, time_limit_s <= 0 or non-finite, signal_ahead_s < 0 or not shorter than the
// rounded limit, a signal name other than letters/digits, a field with a newline.
std::vector<std::string> build_sbatch_argv(const SbatchRequest& request);

// --time value: seconds rounded up to whole minutes, as "D-HH:MM:SS" (e.g. 61 s -> "0-00:02:00").
std::string format_time_limit(double seconds);

struct SubmittedJob {
  std::int64_t job_id = 0;
  std::string cluster;  // empty unless sbatch printed "id;cluster"
};

// `sbatch --parsable` output: the last non-empty line is "1234" or "1234;cluster".
// Throws std::invalid_argument quoting the text otherwise.
SubmittedJob parse_sbatch_parsable(std::string_view stdout_text);

// squeue for the given (array) job ids, one line per task (kSqueueFormat, squeue_parse.h).
std::vector<std::string> squeue_argv(const std::vector<std::int64_t>& job_ids);

// sacct for the given array job ids (all their tasks and batch steps, kSacctFormat, sacct_parse.h).
// `start_time` is passed to --starttime (e.g. "2024-05-01T10:00:00" or "now-2days"): without it sacct
// only looks at jobs since midnight.
std::vector<std::string> sacct_argv(const std::vector<std::int64_t>& job_ids, const std::string& start_time);

// scontrol --oneliner show job <id> (one id per call: scontrol accepts only one).
std::vector<std::string> scontrol_show_job_argv(std::int64_t job_id);

// scancel of whole arrays ("12") or single tasks ("12_3"). With `signal_name` the jobs get that
// signal instead of being cancelled; `batch_shell_only` (--batch) sends it to the batch shell only,
// as --signal=B: does.
std::vector<std::string> scancel_argv(const std::vector<std::string>& job_labels,
                                      const std::string& signal_name = "", bool batch_shell_only = false);

// scontrol show config (for MaxArraySize).
std::vector<std::string> scontrol_show_config_argv();

// MaxArraySize from `scontrol show config` ("MaxArraySize           = 1001"); the largest index is
// MaxArraySize - 1. Throws std::invalid_argument when the line is missing.
int parse_max_array_size(std::string_view show_config_text);

// A sweep of n_tasks array tasks cut into submissions whose indices stay below max_array_size:
// chunk k covers tasks [offset, offset + count) and is submitted as --array=0-(count-1), so the
// batch script maps SLURM_ARRAY_TASK_ID to task offset + SLURM_ARRAY_TASK_ID.
struct ArrayChunk {
  int offset = 0;
  int count = 0;
};
std::vector<ArrayChunk> split_array(int n_tasks, int max_array_size);

}  // namespace sievebench::jobs::slurm
