// Result of one case of a task, as files in the task's result directory (shared filesystem):
//   <key>.<attempt>.json    {"format_version": 1, "case_key", "attempt", "job_id", "solver_git_hash",
//                            "solver", "result": {run_result_json.h layout},
//                            "resolution": {ResolutionChoice::to_json} only for "resolution": "auto"}
//                           written atomically (jobs/io/atomic_file.h);
//   <key>.<attempt>.done    written last (atomically): {"format_version": 1, "result_file",
//                           "size_bytes", "sha256"} of the result file's bytes;
//   <key>.<attempt>.failed  instead of both when the task itself recorded why the case failed
//                           (clean timeout, bad scene, solver exception): {"format_version": 1,
//                           "case_key", "attempt", "job_id", "failure_class", "message", "retryable"}
//                           ("retryable" may be absent: the class's default, db/records.h).
// The service reads the .done marker first, so a result is only ever seen complete and verified.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "jobs/execution/slurm/failure_class.h"
#include "solver/result.h"

namespace sievebench::jobs::slurm {

inline constexpr int kResultFormatVersion = 1;

struct CaseResult {
  std::string case_key;
  int attempt = 1;
  std::int64_t job_id = 0;
  std::string solver_git_hash;   // sievebench::kGitHash of the build that ran the case
  std::string solver = "dem";    // run function: "dem" (solver::run) or a test double (jobs/documents/convert.h)
  solver::RunResult run;
  // The automatic resolution chosen for the case (jobs/execution/attempt.h), stored by the service in
  // runs.diagnostics_json["resolution"] like the local worker's.
  std::optional<nlohmann::json> resolution = std::nullopt;
};

struct RecordedFailure {
  std::string case_key;
  int attempt = 1;
  std::int64_t job_id = 0;
  db::FailureClass failure_class = db::FailureClass::error;
  std::string message;
  bool retryable = false;  // run_attempt's verdict (jobs/execution/attempt.h)
};

// Writes the result file then its done marker (both atomic). Throws std::invalid_argument for an
// invalid case key/attempt, std::system_error for I/O errors.
void write_case_result(const std::filesystem::path& dir, const CaseResult& result);

// Writes <key>.<attempt>.failed atomically.
void write_case_failure(const std::filesystem::path& dir, const RecordedFailure& failure);

enum class ResultStatus {
  ok,                 // verified result
  recorded_failure,   // the task wrote a .failed record
  not_done,           // neither .done nor .failed (not finished, or the task died first)
  missing_result,     // .done exists but the result file does not
  truncated,          // result file shorter than the size in .done
  checksum_mismatch,  // result file longer than recorded, or same size with another SHA-256
  corrupt,            // unreadable marker / failure record, or verified bytes that do not parse
  wrong_case,         // the file names another case_key or attempt than its name
};
std::string_view to_string(ResultStatus status);

struct ResultRead {
  ResultStatus status = ResultStatus::not_done;
  std::string message;                     // what is wrong (empty when ok)
  std::optional<CaseResult> result;        // set when ok
  std::optional<RecordedFailure> failure;  // set when recorded_failure
};

// Never throws for bad content: every problem is a status with a message naming the file (a
// directory, FIFO or oversized file in place of a case file is `corrupt`, jobs/io/input_file.h).
// Throws std::invalid_argument for an invalid case key/attempt.
ResultRead read_case_result(const std::filesystem::path& dir, std::string_view case_key, int attempt);

}  // namespace sievebench::jobs::slurm
