// The Slurm cluster as the backend sees it: submit an array, the state of its tasks, cancel. One
// implementation runs the client tools (sbatch, squeue, sacct, scontrol, scancel); tests drive the
// backend with a scripted fake.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "jobs/execution/slurm/process_runner.h"
#include "jobs/execution/slurm/slurm_commands.h"
#include "jobs/execution/slurm/task_record.h"

namespace sievebench::jobs::slurm {

class SlurmClient {
 public:
  virtual ~SlurmClient() = default;
  // sbatch --parsable; returns the array job id. Throws std::runtime_error with sbatch's message.
  virtual std::int64_t submit(const SbatchRequest& request) = 0;
  // The cluster's MaxArraySize (the largest array index is one less).
  virtual int max_array_size() = 0;
  // Tasks of these arrays still known to slurmctld's queue (squeue), any state.
  virtual std::vector<TaskRecord> active(const std::vector<std::int64_t>& array_ids) = 0;
  // Final records of tasks of these arrays submitted at or after `since_unix_s`: from sacct, or,
  // when accounting is disabled, the jobcomp/filetxt log; a requeued task may have several.
  virtual std::vector<TaskRecord> finished(const std::vector<std::int64_t>& array_ids, double since_unix_s) = 0;
  // `scontrol show job` of one array (all its tasks slurmctld still remembers, MinJobAge).
  virtual std::vector<TaskRecord> shown(std::int64_t array_id) = 0;
  // scancel of whole arrays ("12") or tasks ("12_3"). Throws std::runtime_error on failure.
  virtual void cancel(const std::vector<std::string>& labels) = 0;
  // What the last state query could not do (e.g. "sacct: ..."), for the log; empty when fine.
  virtual std::string last_problem() const { return {}; }
};

// Runs the client tools with `options` (environment such as SLURM_CONF, timeouts).
class CommandSlurmClient final : public SlurmClient {
 public:
  explicit CommandSlurmClient(ProcessOptions options = {});
  std::int64_t submit(const SbatchRequest& request) override;
  int max_array_size() override;
  std::vector<TaskRecord> active(const std::vector<std::int64_t>& array_ids) override;
  std::vector<TaskRecord> finished(const std::vector<std::int64_t>& array_ids, double since_unix_s) override;
  std::vector<TaskRecord> shown(std::int64_t array_id) override;
  void cancel(const std::vector<std::string>& labels) override;
  std::string last_problem() const override { return problem_; }

 private:
  enum class Accounting { unknown, sacct, jobcomp, none };
  ProcessResult run(const std::vector<std::string>& argv);
  std::string config_text();
  std::vector<TaskRecord> from_jobcomp(const std::vector<std::int64_t>& array_ids);

  ProcessOptions options_;
  Accounting accounting_ = Accounting::unknown;
  std::string jobcomp_path_;
  std::size_t jobcomp_offset_ = 0;
  std::map<std::int64_t, std::vector<TaskRecord>> jobcomp_records_;  // by array job id
  std::set<std::int64_t> watched_;
  std::string problem_;
};

// Value of `Key = value` in `scontrol show config` output; nullopt when absent.
std::optional<std::string> config_value(std::string_view show_config_text, std::string_view key);

// "2024-05-01T10:00:00" in local time (sacct --starttime's format) for a Unix time.
std::string sacct_time(double unix_s);

}  // namespace sievebench::jobs::slurm
