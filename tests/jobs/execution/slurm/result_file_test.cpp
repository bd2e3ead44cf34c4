#include "jobs/execution/slurm/result_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "jobs/execution/slurm/case_file_names.h"
#include "tests/jobs/execution/slurm/sample_run_result.h"

namespace sievebench::jobs::slurm {
namespace {

class SlurmResultFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("sb_result_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    result_.case_key = std::string(64, 'c');
    result_.attempt = 2;
    result_.job_id = 41;
    result_.solver_git_hash = "0123abcd";
    result_.solver = "fake";
    result_.run = testing::sample_run_result();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path result_path() const { return dir_ / result_file_name(result_.case_key, result_.attempt); }
  std::string slurp(const std::filesystem::path& p) const {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  void overwrite(const std::filesystem::path& p, const std::string& bytes) const {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  }
  ResultRead read() const { return read_case_result(dir_, result_.case_key, result_.attempt); }

  std::filesystem::path dir_;
  CaseResult result_;
};

TEST_F(SlurmResultFile, WriteThenReadVerifies) {
  write_case_result(dir_, result_);
  EXPECT_TRUE(std::filesystem::exists(dir_ / done_file_name(result_.case_key, 2)));
  std::set<std::string> files;  // the result and its marker, no temporary left
  for (const auto& e : std::filesystem::directory_iterator(dir_)) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{result_file_name(result_.case_key, 2), done_file_name(result_.case_key, 2)}));
  const ResultRead r = read();
  ASSERT_EQ(r.status, ResultStatus::ok) << r.message;
  ASSERT_TRUE(r.result.has_value());
  EXPECT_EQ(r.result->job_id, 41);
  EXPECT_EQ(r.result->solver_git_hash, "0123abcd");
  EXPECT_EQ(r.result->solver, "fake");
  EXPECT_EQ(r.result->run.passages.size(), 3u);
  EXPECT_EQ(r.result->run.samples[3].mass_kg[0], result_.run.samples[3].mass_kg[0]);
  EXPECT_EQ(r.result->run.instability->cause, "overlap 0.31 of radius > 0.25");
}

TEST_F(SlurmResultFile, NothingWrittenIsNotDone) {
  const ResultRead r = read();
  EXPECT_EQ(r.status, ResultStatus::not_done);
  EXPECT_NE(r.message.find(".done"), std::string::npos) << r.message;
}

TEST_F(SlurmResultFile, ResultWithoutMarkerIsNotDone) {
  write_case_result(dir_, result_);
  std::filesystem::remove(dir_ / done_file_name(result_.case_key, 2));
  const ResultRead r = read();
  EXPECT_EQ(r.status, ResultStatus::not_done);
  EXPECT_NE(r.message.find("no done marker"), std::string::npos) << r.message;
}

TEST_F(SlurmResultFile, MissingResultBehindMarker) {
  write_case_result(dir_, result_);
  std::filesystem::remove(result_path());
  EXPECT_EQ(read().status, ResultStatus::missing_result);
}

TEST_F(SlurmResultFile, TruncatedResult) {
  write_case_result(dir_, result_);
  const std::string bytes = slurp(result_path());
  overwrite(result_path(), bytes.substr(0, bytes.size() / 2));
  const ResultRead r = read();
  EXPECT_EQ(r.status, ResultStatus::truncated);
  EXPECT_NE(r.message.find(std::to_string(bytes.size())), std::string::npos) << r.message;
}

TEST_F(SlurmResultFile, FlippedByteIsAChecksumMismatch) {
  write_case_result(dir_, result_);
  std::string bytes = slurp(result_path());
  const auto pos = bytes.find("0123abcd");
  ASSERT_NE(pos, std::string::npos);
  bytes[pos] = '9';  // same size, still valid JSON: only the checksum can tell
  overwrite(result_path(), bytes);
  EXPECT_EQ(read().status, ResultStatus::checksum_mismatch);
  overwrite(result_path(), slurp(result_path()) + " ");
  EXPECT_EQ(read().status, ResultStatus::checksum_mismatch);
}

TEST_F(SlurmResultFile, CorruptMarker) {
  write_case_result(dir_, result_);
  overwrite(dir_ / done_file_name(result_.case_key, 2), "{\"format_version\":1,\"sha256\":");
  const ResultRead r = read();
  EXPECT_EQ(r.status, ResultStatus::corrupt);
  EXPECT_NE(r.message.find("done marker"), std::string::npos) << r.message;
}

TEST_F(SlurmResultFile, FileOfAnotherAttemptIsWrongCase) {
  CaseResult other = result_;
  other.attempt = 1;
  write_case_result(dir_, other);
  // Move attempt 1's pair under attempt 2's names: checksum fine, identity wrong.
  std::filesystem::rename(dir_ / result_file_name(other.case_key, 1), result_path());
  const std::string marker = slurp(dir_ / done_file_name(other.case_key, 1));
  std::string fixed = marker;
  const std::string from = result_file_name(other.case_key, 1), to = result_file_name(other.case_key, 2);
  fixed.replace(fixed.find(from), from.size(), to);
  overwrite(dir_ / done_file_name(other.case_key, 2), fixed);
  EXPECT_EQ(read().status, ResultStatus::wrong_case);
}

TEST_F(SlurmResultFile, RecordedFailure) {
  write_case_failure(dir_, {result_.case_key, 2, 41, db::FailureClass::timeout, "stopped 30 s before the limit"});
  const ResultRead r = read();
  ASSERT_EQ(r.status, ResultStatus::recorded_failure) << r.message;
  ASSERT_TRUE(r.failure.has_value());
  EXPECT_EQ(r.failure->failure_class, db::FailureClass::timeout);
  EXPECT_EQ(r.failure->message, "stopped 30 s before the limit");
  overwrite(dir_ / failure_file_name(result_.case_key, 2), "{\"format_version\":1}");
  EXPECT_EQ(read().status, ResultStatus::corrupt);
}

TEST_F(SlurmResultFile, ResolutionRecordAndRetryFlagRoundTrip) {
  result_.resolution = nlohmann::json{{"mode", "auto"}, {"source", "pilot"}, {"pilot_runs", 4}};
  write_case_result(dir_, result_);
  const ResultRead ok = read();
  ASSERT_EQ(ok.status, ResultStatus::ok) << ok.message;
  EXPECT_EQ(ok.result->resolution, result_.resolution);

  write_case_failure(dir_, {"other", 1, 7, db::FailureClass::error, "resolution failed: no study", false});
  const ResultRead f = read_case_result(dir_, "other", 1);
  ASSERT_EQ(f.status, ResultStatus::recorded_failure) << f.message;
  EXPECT_FALSE(f.failure->retryable);  // as written, although error is retried by default
  // A record without the flag (an older run-task) takes the class's default.
  overwrite(dir_ / failure_file_name("other", 1),
            R"({"format_version":1,"case_key":"other","attempt":1,"job_id":7,"failure_class":"error","message":"m"})");
  EXPECT_TRUE(read_case_result(dir_, "other", 1).failure->retryable);
  overwrite(dir_ / failure_file_name("other", 1),
            R"({"format_version":1,"case_key":"other","attempt":1,"job_id":7,"failure_class":"error","message":"m",)"
            R"("retryable":"no"})");
  EXPECT_EQ(read_case_result(dir_, "other", 1).status, ResultStatus::corrupt);
}

TEST_F(SlurmResultFile, InvalidIdentityIsRejectedBeforeWriting) {
  result_.case_key = "../../etc/passwd";
  EXPECT_THROW(write_case_result(dir_, result_), std::invalid_argument);
  EXPECT_TRUE(std::filesystem::is_empty(dir_));
}

}  // namespace
}  // namespace sievebench::jobs::slurm
