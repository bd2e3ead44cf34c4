// One Slurm array task as seen by squeue, sacct, scontrol or the jobcomp log, and the vocabulary
// those tools share: job states, "exit:signal" exit codes, array index expressions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sievebench::jobs::slurm {

// Job states of Slurm 22.05 (squeue %T / sacct State / scontrol JobState long names).
enum class SlurmState {
  pending, running, suspended, completing, configuring, requeued, resizing, stopped, signaling,
  stage_out, completed, failed, timeout, out_of_memory, cancelled, node_fail, preempted, boot_fail,
  deadline, revoked, special_exit, unknown
};

// Parses a long state name; matches on the first word, so "CANCELLED by 0" and "CANCELLED+" work.
// Unrecognised text gives SlurmState::unknown (never throws: new Slurm versions add states).
SlurmState parse_slurm_state(std::string_view text);
std::string_view to_string(SlurmState state);

// A terminal state will not change any more (REQUEUED and the active states are not terminal).
bool is_terminal(SlurmState state);

struct ExitStatus {
  int exit_code = 0;
  int signal = 0;
};

// "3:0" -> {3, 0}; "0:15" -> {0, 15}. Throws std::invalid_argument otherwise.
ExitStatus parse_exit_status(std::string_view text);

// Array index expression as printed by Slurm: "7", "[1-3,7]", "1-3,7", "[0-9%2]", "[0-8:2]".
// Returns the indices in the order written; the "%N" throttle suffix is ignored.
// Throws std::invalid_argument for anything else.
std::vector<int> expand_index_expression(std::string_view text);

struct TaskRecord {
  std::int64_t array_job_id = 0;  // the array's job id (%A / ArrayJobId); a non-array job's own id
  int task_id = -1;               // array index; -1 for a job that is not an array
  std::int64_t raw_job_id = 0;    // JobIDRaw of the task; 0 when not known (pending range)
  SlurmState state = SlurmState::unknown;
  std::string state_text;         // as printed, e.g. "CANCELLED by 0"
  int exit_code = 0;              // from "exit:signal"
  int signal = 0;
  std::string reason;             // squeue %r / sacct Reason / scontrol Reason; may be empty

  // "1234_7" (array task) or "1234".
  std::string label() const;
};

// Keeps the last record of each (array_job_id, task_id) in input order of the records kept
// (a requeued job has several jobcomp lines; the last one is the current state).
std::vector<TaskRecord> latest_per_task(const std::vector<TaskRecord>& records);

// The record of (array_job_id, task_id), if any.
std::optional<TaskRecord> find_task(const std::vector<TaskRecord>& records, std::int64_t array_job_id,
                                    int task_id);

// Per-task view of array `array_job_id` with tasks 0..task_count-1 (latest record of each task).
// A task without its own record takes the array's own record (task_id -1, raw id = array id) when
// there is one: the jobcomp log writes tasks cancelled while still pending as a single record
// "JobId=<array id>" without ArrayTaskId. nullopt = nothing known about the task.
std::vector<std::optional<TaskRecord>> tasks_of_array(const std::vector<TaskRecord>& records,
                                                      std::int64_t array_job_id, int task_count);

}  // namespace sievebench::jobs::slurm
