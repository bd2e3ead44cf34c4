#include "jobs/execution/slurm/result_file.h"

#include <utility>

#include <nlohmann/json.hpp>

#include "jobs/io/atomic_file.h"
#include "jobs/io/canonical.h"
#include "jobs/io/input_file.h"
#include "jobs/io/json_text.h"
#include "jobs/execution/slurm/case_file_names.h"
#include "jobs/io/json_reader.h"
#include "jobs/execution/slurm/run_result_json.h"

namespace sievebench::jobs::slurm {
namespace {

using json = nlohmann::json;

ResultRead problem(ResultStatus status, std::string message) {
  ResultRead r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

std::optional<std::string> read_shared(const std::filesystem::path& path, std::string_view kind) {
  return read_input_file_if_exists(path, kind, kMaxSharedFileBytes);
}

void check_version(const JsonReader& root) {
  const JsonReader v = root.at("format_version");
  if (v.as_int() != kResultFormatVersion) v.fail("unsupported format " + std::to_string(v.as_int()));
}

}  // namespace

void write_case_result(const std::filesystem::path& dir, const CaseResult& result) {
  validate_case_identity(result.case_key, result.attempt);
  const json doc = {{"format_version", kResultFormatVersion},
                    {"case_key", result.case_key},
                    {"attempt", result.attempt},
                    {"job_id", result.job_id},
                    {"solver_git_hash", result.solver_git_hash},
                    {"solver", result.solver},
                    {"result", run_result_to_json(result.run)}};
  json full = doc;
  if (result.resolution) full["resolution"] = *result.resolution;
  const std::string bytes = full.dump() + "\n";
  const std::string name = result_file_name(result.case_key, result.attempt);
  write_file_atomic(dir / name, bytes);
  const json marker = {{"format_version", kResultFormatVersion},
                       {"result_file", name},
                       {"size_bytes", bytes.size()},
                       {"sha256", sha256_hex(bytes)}};
  write_file_atomic(dir / done_file_name(result.case_key, result.attempt), marker.dump() + "\n");
}

void write_case_failure(const std::filesystem::path& dir, const RecordedFailure& f) {
  validate_case_identity(f.case_key, f.attempt);
  const json doc = {{"format_version", kResultFormatVersion},
                    {"case_key", f.case_key},
                    {"attempt", f.attempt},
                    {"job_id", f.job_id},
                    {"failure_class", std::string(to_string(f.failure_class))},
                    {"message", f.message},
                    {"retryable", f.retryable}};
  write_file_atomic(dir / failure_file_name(f.case_key, f.attempt), doc.dump() + "\n");
}

std::string_view to_string(ResultStatus status) {
  switch (status) {
    case ResultStatus::ok: return "ok";
    case ResultStatus::recorded_failure: return "recorded_failure";
    case ResultStatus::not_done: return "not_done";
    case ResultStatus::missing_result: return "missing_result";
    case ResultStatus::truncated: return "truncated";
    case ResultStatus::checksum_mismatch: return "checksum_mismatch";
    case ResultStatus::corrupt: return "corrupt";
    case ResultStatus::wrong_case: return "wrong_case";
  }
  return "corrupt";
}

namespace {

ResultRead read_case_files(const std::filesystem::path& dir, std::string_view case_key, int attempt) {
  const std::filesystem::path done_path = dir / done_file_name(case_key, attempt);
  const std::filesystem::path result_path = dir / result_file_name(case_key, attempt);
  const std::filesystem::path failed_path = dir / failure_file_name(case_key, attempt);

  const auto marker_text = read_shared(done_path, "done marker");
  if (!marker_text) {
    const auto failed_text = read_shared(failed_path, "failure record");
    if (!failed_text) {
      const bool orphan = read_shared(result_path, "result file").has_value();
      return problem(ResultStatus::not_done,
                     orphan ? "result '" + result_path.string() + "' has no done marker (task ended before writing it)"
                            : "no done marker '" + done_path.string() + "'");
    }
    try {
      const json doc = parse_json_file_text(*failed_text, "JSON");
      const JsonReader root(doc, "");
      root.expect_object({"format_version", "case_key", "attempt", "job_id", "failure_class", "message", "retryable"});
      check_version(root);
      RecordedFailure f;
      f.case_key = root.at("case_key").as_string();
      f.attempt = root.at("attempt").as_int();
      f.job_id = root.at("job_id").as_int64();
      const auto cls = db::parse_failure_class(root.at("failure_class").as_string());
      if (!cls) root.at("failure_class").fail("unknown failure class");
      f.failure_class = *cls;
      f.message = root.at("message").as_string();
      f.retryable = db::default_retryable(*cls);
      if (root.has("retryable")) {
        if (!root.at("retryable").raw().is_boolean()) root.at("retryable").fail("must be true or false");
        f.retryable = root.at("retryable").raw().get<bool>();
      }
      if (f.case_key != case_key || f.attempt != attempt) {
        return problem(ResultStatus::wrong_case, "'" + failed_path.string() + "' is for case " + f.case_key +
                                                     " attempt " + std::to_string(f.attempt));
      }
      ResultRead r;
      r.status = ResultStatus::recorded_failure;
      r.message = std::string(to_string(f.failure_class)) + ": " + f.message;
      r.failure = std::move(f);
      return r;
    } catch (const std::exception& e) {
      return problem(ResultStatus::corrupt, "failure record '" + failed_path.string() + "': " + e.what());
    }
  }

  std::size_t size_bytes = 0;
  std::string expected_sha;
  try {
    const json doc = parse_json_file_text(*marker_text, "JSON");
    const JsonReader root(doc, "");
    root.expect_object({"format_version", "result_file", "size_bytes", "sha256"});
    check_version(root);
    if (root.at("result_file").as_string() != result_path.filename().string()) {
      root.at("result_file").fail("names another file than " + result_path.filename().string());
    }
    const std::int64_t size = root.at("size_bytes").as_int64();
    if (size < 0) root.at("size_bytes").fail("is negative");
    size_bytes = static_cast<std::size_t>(size);
    expected_sha = root.at("sha256").as_string();
    if (expected_sha.size() != 64) root.at("sha256").fail("is not 64 hex digits");
  } catch (const std::exception& e) {
    return problem(ResultStatus::corrupt, "done marker '" + done_path.string() + "': " + e.what());
  }

  const auto bytes = read_shared(result_path, "result file");
  if (!bytes) return problem(ResultStatus::missing_result, "result '" + result_path.string() + "' is missing");
  if (bytes->size() < size_bytes) {
    return problem(ResultStatus::truncated, "result '" + result_path.string() + "' has " +
                                                std::to_string(bytes->size()) + " bytes, the done marker says " +
                                                std::to_string(size_bytes));
  }
  const std::string actual_sha = sha256_hex(*bytes);
  if (bytes->size() != size_bytes || actual_sha != expected_sha) {
    return problem(ResultStatus::checksum_mismatch, "result '" + result_path.string() + "': SHA-256 " + actual_sha +
                                                        " over " + std::to_string(bytes->size()) +
                                                        " bytes, done marker says " + expected_sha + " over " +
                                                        std::to_string(size_bytes));
  }
  CaseResult out;
  try {
    const json doc = parse_json_file_text(*bytes, "JSON");
    const JsonReader root(doc, "");
    root.expect_object(
        {"format_version", "case_key", "attempt", "job_id", "solver_git_hash", "solver", "result", "resolution"});
    check_version(root);
    out.case_key = root.at("case_key").as_string();
    out.attempt = root.at("attempt").as_int();
    out.job_id = root.at("job_id").as_int64();
    out.solver_git_hash = root.at("solver_git_hash").as_string();
    out.solver = root.at("solver").as_string();
    if (root.has("resolution")) {
      if (!root.at("resolution").raw().is_object()) root.at("resolution").fail("must be an object");
      out.resolution = root.at("resolution").raw();
    }
    try {
      out.run = jobs::run_result_from_json(doc.at("result"));
    } catch (const FormatError& e) {
      throw FormatError("/result" + e.pointer(), e.detail());
    }
  } catch (const std::exception& e) {
    return problem(ResultStatus::corrupt, "result '" + result_path.string() + "': " + e.what());
  }
  if (out.case_key != case_key || out.attempt != attempt) {
    return problem(ResultStatus::wrong_case, "result '" + result_path.string() + "' is for case " + out.case_key +
                                                 " attempt " + std::to_string(out.attempt));
  }
  ResultRead r;
  r.status = ResultStatus::ok;
  r.result = std::move(out);
  return r;
}

}  // namespace

ResultRead read_case_result(const std::filesystem::path& dir, std::string_view case_key, int attempt) {
  try {
    return read_case_files(dir, case_key, attempt);
  } catch (const InputFileError& e) {  // a directory, FIFO or oversized file where a case file belongs
    return problem(ResultStatus::corrupt, e.what());
  }
}

}  // namespace sievebench::jobs::slurm
