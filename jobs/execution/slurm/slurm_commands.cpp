#include "jobs/execution/slurm/slurm_commands.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "jobs/execution/slurm/sacct_parse.h"
#include "jobs/execution/slurm/squeue_parse.h"
#include "jobs/execution/slurm/text_fields.h"

namespace sievebench::jobs::slurm {
namespace {

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument("sbatch request: " + field + ": " + why);
}

bool one_line(const std::string& s) { return s.find('\n') == std::string::npos; }

std::string join_ids(const std::vector<std::int64_t>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (i > 0) out += ',';
    out += std::to_string(ids[i]);
  }
  return out;
}

std::int64_t rounded_minutes(double seconds) {
  return static_cast<std::int64_t>(std::ceil(seconds / 60.0 - 1e-9));
}

}  // namespace

std::string format_array_spec(const ArrayRange& range) {
  std::string s = std::to_string(range.first);
  if (range.last != range.first) {
    s += '-';
    s += std::to_string(range.last);
  }
  if (range.max_parallel > 0) {
    s += '%';
    s += std::to_string(range.max_parallel);
  }
  return s;
}

std::string format_time_limit(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0) {
    throw std::invalid_argument("time limit must be a positive number of seconds");
  }
  const std::int64_t minutes = std::max<std::int64_t>(1, rounded_minutes(seconds));
  const std::int64_t days = minutes / 1440;
  const std::int64_t hours = (minutes % 1440) / 60;
  const std::int64_t mins = minutes % 60;
  std::ostringstream s;
  s << days << '-' << (hours < 10 ? "0" : "") << hours << ':' << (mins < 10 ? "0" : "") << mins << ":00";
  return s.str();
}

std::vector<std::string> build_sbatch_argv(const SbatchRequest& r) {
  require(!r.program.empty(), "program", "is empty");
  require(!r.script_path.empty() && one_line(r.script_path), "script_path", "is empty or has a newline");
  require(!r.job_name.empty() && one_line(r.job_name), "job_name", "is empty or has a newline");
  require(!r.output_path.empty() && one_line(r.output_path), "output_path", "is empty or has a newline");
  require(one_line(r.error_path) && one_line(r.partition) && one_line(r.working_dir),
          "error_path/partition/working_dir", "has a newline");
  require(r.array.first >= 0 && r.array.last >= r.array.first, "array",
          "needs 0 <= first <= last (got " + std::to_string(r.array.first) + ".." +
              std::to_string(r.array.last) + ")");
  require(r.array.max_parallel >= 0, "array.max_parallel", "is negative");
  require(std::isfinite(r.time_limit_s) && r.time_limit_s > 0, "time_limit_s", "must be > 0");
  const std::int64_t limit_s = 60 * std::max<std::int64_t>(1, rounded_minutes(r.time_limit_s));
  require(r.signal_ahead_s >= 0 && r.signal_ahead_s < limit_s && r.signal_ahead_s <= 65535,
          "signal_ahead_s", "must be in [0, rounded time limit " + std::to_string(limit_s) + " s)");
  bool signal_ok = !r.signal_name.empty();
  for (char c : r.signal_name) signal_ok = signal_ok && std::isalnum(static_cast<unsigned char>(c));
  require(signal_ok, "signal_name", "must be a signal name such as USR1");

  std::vector<std::string> argv{r.program, "--parsable", "--job-name=" + r.job_name,
                                "--array=" + format_array_spec(r.array),
                                "--time=" + format_time_limit(r.time_limit_s),
                                "--output=" + r.output_path};
  argv.push_back("--error=" + (r.error_path.empty() ? r.output_path : r.error_path));
  if (!r.partition.empty()) argv.push_back("--partition=" + r.partition);
  if (r.signal_ahead_s > 0) argv.push_back("--signal=B:" + r.signal_name + "@" + std::to_string(r.signal_ahead_s));
  if (!r.working_dir.empty()) argv.push_back("--chdir=" + r.working_dir);
  for (const auto& a : r.extra_args) argv.push_back(a);
  argv.push_back(r.script_path);
  for (const auto& a : r.script_args) argv.push_back(a);
  return argv;
}

SubmittedJob parse_sbatch_parsable(std::string_view stdout_text) {
  const auto all = lines(stdout_text);
  auto fail = [&]() -> SubmittedJob {
    throw std::invalid_argument("sbatch --parsable printed '" + std::string(trim(stdout_text)) +
                                "', expected 'jobid' or 'jobid;cluster'");
  };
  if (all.empty()) return fail();
  const std::string_view line = trim(all.back());
  const auto semi = line.find(';');
  const auto id = parse_int(line.substr(0, semi));
  if (!id || *id <= 0) return fail();
  SubmittedJob job;
  job.job_id = *id;
  if (semi != std::string_view::npos) {
    job.cluster = std::string(trim(line.substr(semi + 1)));
    if (job.cluster.empty()) return fail();
  }
  return job;
}

std::vector<std::string> squeue_argv(const std::vector<std::int64_t>& job_ids) {
  return {"squeue", "--noheader", "--array", "--format=" + std::string(kSqueueFormat),
          "--jobs=" + join_ids(job_ids)};
}

std::vector<std::string> sacct_argv(const std::vector<std::int64_t>& job_ids, const std::string& start_time) {
  std::vector<std::string> argv{"sacct", "--noheader", "--parsable2",
                                "--format=" + std::string(kSacctFormat), "--jobs=" + join_ids(job_ids)};
  if (!start_time.empty()) argv.push_back("--starttime=" + start_time);
  return argv;
}

std::vector<std::string> scontrol_show_job_argv(std::int64_t job_id) {
  return {"scontrol", "--oneliner", "show", "job", std::to_string(job_id)};
}

std::vector<std::string> scancel_argv(const std::vector<std::string>& job_labels, const std::string& signal_name,
                                      bool batch_shell_only) {
  std::vector<std::string> argv{"scancel"};
  if (!signal_name.empty()) argv.push_back("--signal=" + signal_name);
  if (batch_shell_only) argv.push_back("--batch");
  for (const auto& l : job_labels) argv.push_back(l);
  return argv;
}

std::vector<std::string> scontrol_show_config_argv() { return {"scontrol", "show", "config"}; }

int parse_max_array_size(std::string_view text) {
  for (std::string_view line : lines(text)) {
    const auto eq = line.find('=');
    if (eq == std::string_view::npos || trim(line.substr(0, eq)) != "MaxArraySize") continue;
    const auto v = parse_int(line.substr(eq + 1));
    if (!v || *v < 1) break;
    return static_cast<int>(*v);
  }
  throw std::invalid_argument("scontrol show config: no valid 'MaxArraySize = N' line");
}

std::vector<ArrayChunk> split_array(int n_tasks, int max_array_size) {
  if (n_tasks < 0) throw std::invalid_argument("split_array: n_tasks < 0");
  if (max_array_size < 1) throw std::invalid_argument("split_array: max_array_size < 1");
  std::vector<ArrayChunk> out;
  for (int offset = 0; offset < n_tasks; offset += max_array_size) {
    out.push_back({offset, std::min(max_array_size, n_tasks - offset)});
  }
  return out;
}

}  // namespace sievebench::jobs::slurm
