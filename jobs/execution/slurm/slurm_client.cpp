#include "jobs/execution/slurm/slurm_client.h"

#include <ctime>
#include <fstream>
#include <stdexcept>

#include "jobs/execution/slurm/jobcomp_parse.h"
#include "jobs/execution/slurm/sacct_parse.h"
#include "jobs/execution/slurm/squeue_parse.h"
#include "jobs/execution/slurm/text_fields.h"

namespace sievebench::jobs::slurm {

std::optional<std::string> config_value(std::string_view text, std::string_view key) {
  for (std::string_view line : lines(text)) {
    const auto eq = line.find('=');
    if (eq == std::string_view::npos || trim(line.substr(0, eq)) != key) continue;
    return std::string(trim(line.substr(eq + 1)));
  }
  return std::nullopt;
}

std::string sacct_time(double unix_s) {
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

CommandSlurmClient::CommandSlurmClient(ProcessOptions options) : options_(std::move(options)) {}

ProcessResult CommandSlurmClient::run(const std::vector<std::string>& argv) { return run_process(argv, options_); }

std::int64_t CommandSlurmClient::submit(const SbatchRequest& request) {
  const auto argv = build_sbatch_argv(request);
  const ProcessResult r = run(argv);
  if (!r.ok()) throw std::runtime_error(describe_failure(argv, r));
  return parse_sbatch_parsable(r.stdout_text).job_id;
}

std::string CommandSlurmClient::config_text() {
  const auto argv = scontrol_show_config_argv();
  const ProcessResult r = run(argv);
  if (!r.ok()) throw std::runtime_error(describe_failure(argv, r));
  return r.stdout_text;
}

int CommandSlurmClient::max_array_size() { return parse_max_array_size(config_text()); }

std::vector<TaskRecord> CommandSlurmClient::active(const std::vector<std::int64_t>& array_ids) {
  if (array_ids.empty()) return {};
  const auto argv = squeue_argv(array_ids);
  const ProcessResult r = run(argv);
  if (!r.ok()) {
    if (is_squeue_unknown_job_error(r.stderr_text)) return {};
    throw std::runtime_error(describe_failure(argv, r));
  }
  return parse_squeue(r.stdout_text);
}

std::vector<TaskRecord> CommandSlurmClient::from_jobcomp(const std::vector<std::int64_t>& array_ids) {
  std::ifstream in(jobcomp_path_, std::ios::binary);
  if (!in) {
    problem_ = "cannot read the jobcomp log " + jobcomp_path_;
  } else {
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::size_t>(in.tellg());
    if (size < jobcomp_offset_) {  // rotated: read again from the start
      jobcomp_offset_ = 0;
      jobcomp_records_.clear();
    }
    in.seekg(static_cast<std::streamoff>(jobcomp_offset_));
    std::string text(size - jobcomp_offset_, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    const JobcompChunk chunk = parse_jobcomp_log(text);
    jobcomp_offset_ += chunk.consumed;
    for (const TaskRecord& rec : chunk.records) {
      if (watched_.count(rec.array_job_id)) jobcomp_records_[rec.array_job_id].push_back(rec);
    }
  }
  std::vector<TaskRecord> out;
  for (std::int64_t id : array_ids) {
    const auto it = jobcomp_records_.find(id);
    if (it != jobcomp_records_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
  }
  return out;
}

std::vector<TaskRecord> CommandSlurmClient::finished(const std::vector<std::int64_t>& array_ids, double since_unix_s) {
  problem_.clear();
  if (array_ids.empty()) return {};
  watched_.insert(array_ids.begin(), array_ids.end());
  if (accounting_ == Accounting::unknown || accounting_ == Accounting::sacct) {
    const auto argv = sacct_argv(array_ids, sacct_time(since_unix_s - 60.0));
    const ProcessResult r = run(argv);
    if (r.ok()) {
      accounting_ = Accounting::sacct;
      return parse_sacct(r.stdout_text);
    }
    if (!is_sacct_disabled_error(r.stderr_text + r.stdout_text)) {
      problem_ = describe_failure(argv, r);
      return {};
    }
    // No accounting: the jobcomp/filetxt log if the cluster writes one, else only scontrol.
    accounting_ = Accounting::none;
    const std::string config = config_text();
    const auto type = config_value(config, "JobCompType");
    const auto loc = config_value(config, "JobCompLoc");
    if (type && type->find("filetxt") != std::string::npos && loc && !loc->empty()) {
      accounting_ = Accounting::jobcomp;
      jobcomp_path_ = *loc;
    }
  }
  if (accounting_ == Accounting::jobcomp) return from_jobcomp(array_ids);
  return {};
}

std::vector<TaskRecord> CommandSlurmClient::shown(std::int64_t array_id) {
  const auto argv = scontrol_show_job_argv(array_id);
  const ProcessResult r = run(argv);
  if (!r.ok()) return {};  // "Invalid job id specified" once slurmctld forgot the job (MinJobAge)
  return parse_scontrol_jobs(r.stdout_text);
}

void CommandSlurmClient::cancel(const std::vector<std::string>& labels) {
  if (labels.empty()) return;
  const auto argv = scancel_argv(labels);
  const ProcessResult r = run(argv);
  if (!r.ok()) throw std::runtime_error(describe_failure(argv, r));
}

}  // namespace sievebench::jobs::slurm
