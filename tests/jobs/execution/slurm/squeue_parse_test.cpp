#include "jobs/execution/slurm/squeue_parse.h"

#include <gtest/gtest.h>

namespace sievebench::jobs::slurm {
namespace {

// Captured from the loopback cluster (Slurm 22.05.8): array 8 = --array=0-5%1, task 0 running.
constexpr const char* kWithArrayFlag =
    "8_1|8|8|1|PENDING|JobArrayTaskLimit\n"
    "8_2|8|8|2|PENDING|JobArrayTaskLimit\n"
    "8_3|8|8|3|PENDING|JobArrayTaskLimit\n"
    "8_4|8|8|4|PENDING|JobArrayTaskLimit\n"
    "8_5|8|8|5|PENDING|JobArrayTaskLimit\n"
    "8_0|9|8|0|RUNNING|None\n";
// Same moment without --array: the pending tasks come as one range.
constexpr const char* kWithoutArrayFlag =
    "8_[1-5%1]|8|8|1-5%1|PENDING|JobArrayTaskLimit\n"
    "8_0|9|8|0|RUNNING|None\n";
// A plain (non-array) job and array tasks side by side.
constexpr const char* kMixed =
    "1_2|6|1|2|RUNNING|None\n"
    "1_4|1|1|4|RUNNING|None\n"
    "2|2|2|N/A|RUNNING|None\n";

TEST(SlurmSqueueParse, OneRecordPerTask) {
  const auto r = parse_squeue(kWithArrayFlag);
  ASSERT_EQ(r.size(), 6u);
  EXPECT_EQ(r[0].array_job_id, 8);
  EXPECT_EQ(r[0].task_id, 1);
  EXPECT_EQ(r[0].raw_job_id, 8);
  EXPECT_EQ(r[0].state, SlurmState::pending);
  EXPECT_EQ(r[0].reason, "JobArrayTaskLimit");
  EXPECT_EQ(r[5].task_id, 0);
  EXPECT_EQ(r[5].raw_job_id, 9);
  EXPECT_EQ(r[5].state, SlurmState::running);
}

TEST(SlurmSqueueParse, ExpandsPendingRanges) {
  const auto r = parse_squeue(kWithoutArrayFlag);
  ASSERT_EQ(r.size(), 6u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(r[i].task_id, i + 1);
    EXPECT_EQ(r[i].raw_job_id, 0);  // not known for tasks not yet split off
    EXPECT_EQ(r[i].state, SlurmState::pending);
  }
}

TEST(SlurmSqueueParse, NonArrayJobHasTaskMinusOne) {
  const auto r = parse_squeue(kMixed);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[1].raw_job_id, 1);  // the array's own id goes to a task (here task 4)
  EXPECT_EQ(r[1].task_id, 4);
  EXPECT_EQ(r[2].array_job_id, 2);
  EXPECT_EQ(r[2].task_id, -1);
}

TEST(SlurmSqueueParse, EmptyAndMalformed) {
  EXPECT_TRUE(parse_squeue("").empty());
  EXPECT_TRUE(parse_squeue("\n\n").empty());
  EXPECT_THROW(parse_squeue("8_1|8|8|1|PENDING\n"), std::invalid_argument);
  EXPECT_THROW(parse_squeue("8_1|x|8|1|PENDING|None\n"), std::invalid_argument);
  EXPECT_THROW(parse_squeue("8_1|8|8|[1-|PENDING|None\n"), std::invalid_argument);
  EXPECT_TRUE(is_squeue_unknown_job_error("slurm_load_jobs error: Invalid job id specified\n"));
  EXPECT_FALSE(is_squeue_unknown_job_error("slurm_load_jobs error: Unable to contact slurm controller"));
}

}  // namespace
}  // namespace sievebench::jobs::slurm
