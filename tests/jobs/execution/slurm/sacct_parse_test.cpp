#include "jobs/execution/slurm/sacct_parse.h"

#include <gtest/gtest.h>

namespace sievebench::jobs::slurm {
namespace {

// sacct --noheader --parsable2 --format=JobID,JobIDRaw,State,ExitCode,Reason as slurmdbd answers it
// (Slurm 22.05). Built from measured records (docs/queue-and-slurm.md §4.7: array
// 1 = 0-5 with task 3 doing `exit 3` -> "1_3|5|FAILED|3:0"; scancel -> job "CANCELLED by 0", its batch
// step "CANCELLED 0:15") plus the Reason column; the loopback cluster of this repo has no slurmdbd,
// so this text is not a capture.
constexpr const char* kArray =
    "1_0|2|COMPLETED|0:0|None\n"
    "1_0.batch|2.batch|COMPLETED|0:0|\n"
    "1_3|5|FAILED|3:0|NonZeroExitCode\n"
    "1_3.batch|5.batch|FAILED|3:0|\n"
    "1_4|6|CANCELLED by 0|0:0|None\n"
    "1_4.batch|6.batch|CANCELLED|0:15|\n"
    "1_5|1|TIMEOUT|0:0|TimeLimit\n"
    "1_5.batch|1.batch|CANCELLED|0:15|\n"
    "1_5.extern|1.extern|COMPLETED|0:0|\n"
    "1_[6-8%2]|1|PENDING|0:0|JobArrayTaskLimit\n"
    "7|7|OUT_OF_MEMORY|0:125|OutOfMemory\n"
    "7.batch|7.batch|OUT_OF_MEMORY|0:125|\n";

// Captured: `sacct -c --parsable2 --noheader --format=JobID,JobIDRaw,State,ExitCode` on the jobcomp
// log of the loopback cluster, with a Reason column appended ("" as jobcomp has none). sacct -c
// prints raw ids only, so array tasks look like plain jobs: use parse_jobcomp_log instead.
constexpr const char* kFromJobcomp =
    "4|4|COMPLETED|0:0|\n"
    "5|5|FAILED|3:0|\n"
    "7|7|FAILED|0:9|\n"
    "6|6|CANCELLED|0:0|\n";

TEST(SlurmSacctParse, ArrayTasksWithStepsFolded) {
  const auto r = parse_sacct(kArray);
  ASSERT_EQ(r.size(), 8u);  // 1_0, 1_3, 1_4, 1_5, three pending, 7
  EXPECT_EQ(r[0].label(), "1_0");
  EXPECT_EQ(r[0].raw_job_id, 2);
  EXPECT_EQ(r[0].state, SlurmState::completed);

  EXPECT_EQ(r[1].label(), "1_3");
  EXPECT_EQ(r[1].state, SlurmState::failed);
  EXPECT_EQ(r[1].exit_code, 3);
  EXPECT_EQ(r[1].reason, "NonZeroExitCode");

  EXPECT_EQ(r[2].state, SlurmState::cancelled);
  EXPECT_EQ(r[2].state_text, "CANCELLED by 0");
  EXPECT_EQ(r[2].signal, 15);  // from the batch step: the allocation says 0:0

  EXPECT_EQ(r[3].state, SlurmState::timeout);
  EXPECT_EQ(r[3].signal, 15);

  for (int i = 4; i < 7; ++i) {
    EXPECT_EQ(r[i].task_id, i + 2);
    EXPECT_EQ(r[i].state, SlurmState::pending);
    EXPECT_EQ(r[i].raw_job_id, 0);
  }
  EXPECT_EQ(r[7].label(), "7");
  EXPECT_EQ(r[7].state, SlurmState::out_of_memory);
  EXPECT_EQ(r[7].signal, 125);
}

TEST(SlurmSacctParse, JobcompBackedOutputHasRawIdsOnly) {
  const auto r = parse_sacct(kFromJobcomp);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[2].task_id, -1);
  EXPECT_EQ(r[2].signal, 9);
  EXPECT_EQ(r[3].exit_code, 0);
  EXPECT_EQ(r[3].signal, 0);  // jobcomp loses scancel's signal
}

TEST(SlurmSacctParse, AcceptsParsableTrailingBarAndHetJobs) {
  const auto r = parse_sacct("12+0|12|COMPLETED|0:0|None|\n12+1|13|FAILED|1:0|None|\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].array_job_id, 12);
  EXPECT_EQ(r[1].exit_code, 1);
}

TEST(SlurmSacctParse, StepWithoutAllocationIsIgnored) {
  EXPECT_TRUE(parse_sacct("9.batch|9.batch|FAILED|1:0|\n").empty());
}

TEST(SlurmSacctParse, MalformedLinesNameTheLine) {
  try {
    parse_sacct("1_3|5|FAILED|3|None\n");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1_3|5|FAILED|3|None"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_sacct("1_3|5|FAILED\n"), std::invalid_argument);
  EXPECT_THROW(parse_sacct("x_3|5|FAILED|3:0|\n"), std::invalid_argument);
  EXPECT_TRUE(is_sacct_disabled_error("Slurm accounting storage is disabled\n"));
  EXPECT_FALSE(is_sacct_disabled_error("sacct: error: Problem talking to the database"));
}

}  // namespace
}  // namespace sievebench::jobs::slurm
