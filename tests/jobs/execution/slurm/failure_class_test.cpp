#include "jobs/execution/slurm/failure_class.h"

#include <gtest/gtest.h>

namespace sievebench::jobs::slurm {
namespace {

TaskRecord rec(SlurmState state, int exit_code, int signal, std::string text = {}) {
  TaskRecord r;
  r.array_job_id = 12;
  r.task_id = 3;
  r.raw_job_id = 15;
  r.state = state;
  r.state_text = std::move(text);
  r.exit_code = exit_code;
  r.signal = signal;
  return r;
}

TEST(SlurmFailureClass, MapsSchedulerStates) {
  struct Row {
    TaskRecord record;
    TaskVerdict::Kind kind;
    std::optional<db::FailureClass> failure;
  };
  const std::vector<Row> rows{
      {rec(SlurmState::completed, 0, 0), TaskVerdict::Kind::finished, std::nullopt},
      {rec(SlurmState::completed, 1, 0), TaskVerdict::Kind::failed, db::FailureClass::error},
      {rec(SlurmState::failed, 3, 0), TaskVerdict::Kind::failed, db::FailureClass::error},
      {rec(SlurmState::failed, 0, 9), TaskVerdict::Kind::failed, db::FailureClass::crash},
      {rec(SlurmState::failed, kCleanTimeoutExitCode, 0), TaskVerdict::Kind::failed, db::FailureClass::timeout},
      {rec(SlurmState::timeout, 0, 0), TaskVerdict::Kind::failed, db::FailureClass::timeout},
      {rec(SlurmState::deadline, 0, 0), TaskVerdict::Kind::failed, db::FailureClass::timeout},
      {rec(SlurmState::out_of_memory, 0, 125), TaskVerdict::Kind::failed, db::FailureClass::out_of_memory},
      {rec(SlurmState::cancelled, 0, 15, "CANCELLED by 0"), TaskVerdict::Kind::failed, db::FailureClass::cancelled},
      {rec(SlurmState::node_fail, 0, 0), TaskVerdict::Kind::failed, db::FailureClass::node_failure},
      {rec(SlurmState::boot_fail, 0, 0), TaskVerdict::Kind::failed, db::FailureClass::node_failure},
      {rec(SlurmState::preempted, 0, 0), TaskVerdict::Kind::failed, db::FailureClass::node_failure},
      {rec(SlurmState::special_exit, 0, 0), TaskVerdict::Kind::failed, db::FailureClass::error},
      {rec(SlurmState::unknown, 0, 0), TaskVerdict::Kind::failed, db::FailureClass::error},
      {rec(SlurmState::pending, 0, 0), TaskVerdict::Kind::active, std::nullopt},
      {rec(SlurmState::running, 0, 0), TaskVerdict::Kind::active, std::nullopt},
      {rec(SlurmState::requeued, 0, 0), TaskVerdict::Kind::active, std::nullopt},
  };
  for (const auto& row : rows) {
    const TaskVerdict v = classify(row.record);
    EXPECT_EQ(v.kind, row.kind) << v.message;
    EXPECT_EQ(v.failure, row.failure) << v.message;
  }
}

TEST(SlurmFailureClass, MessageNamesStateCodeAndIds) {
  const TaskVerdict v = classify(rec(SlurmState::failed, 3, 0, "FAILED"));
  EXPECT_NE(v.message.find("FAILED"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("exit code 3"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("12_3"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("raw 15"), std::string::npos) << v.message;
  EXPECT_NE(classify(rec(SlurmState::failed, 0, 9)).message.find("signal 9"), std::string::npos);
}

TEST(SlurmFailureClass, ResolveCaseNeedsAValidResult) {
  const TaskVerdict ok = classify(rec(SlurmState::completed, 0, 0));
  EXPECT_TRUE(resolve_case(ok, true, "").succeeded);
  const CaseOutcome missing = resolve_case(ok, false, "no done marker");
  EXPECT_FALSE(missing.succeeded);
  EXPECT_EQ(missing.failure, db::FailureClass::missing_result);
  EXPECT_NE(missing.message.find("no done marker"), std::string::npos);

  const TaskVerdict timeout = classify(rec(SlurmState::timeout, 0, 0));
  EXPECT_TRUE(resolve_case(timeout, true, "").succeeded);  // finished before the limit
  EXPECT_EQ(resolve_case(timeout, false, "").failure, db::FailureClass::timeout);

  const CaseOutcome active = resolve_case(classify(rec(SlurmState::running, 0, 0)), false, "");
  EXPECT_FALSE(active.succeeded);
  EXPECT_FALSE(active.failure.has_value());
}

}  // namespace
}  // namespace sievebench::jobs::slurm
