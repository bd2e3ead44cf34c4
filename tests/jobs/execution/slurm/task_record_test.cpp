#include "jobs/execution/slurm/task_record.h"

#include <gtest/gtest.h>

namespace sievebench::jobs::slurm {
namespace {

TEST(SlurmTaskRecord, ParsesStatesByFirstWord) {
  EXPECT_EQ(parse_slurm_state("COMPLETED"), SlurmState::completed);
  EXPECT_EQ(parse_slurm_state("CANCELLED by 0"), SlurmState::cancelled);
  EXPECT_EQ(parse_slurm_state("CANCELLED+"), SlurmState::cancelled);
  EXPECT_EQ(parse_slurm_state(" OUT_OF_MEMORY "), SlurmState::out_of_memory);
  EXPECT_EQ(parse_slurm_state("NODE_FAIL"), SlurmState::node_fail);
  EXPECT_EQ(parse_slurm_state("PREEMPTED"), SlurmState::preempted);
  EXPECT_EQ(parse_slurm_state("REQUEUE_HOLD"), SlurmState::requeued);
  EXPECT_EQ(parse_slurm_state("PENDING"), SlurmState::pending);
  EXPECT_EQ(parse_slurm_state("COMPLETING"), SlurmState::completing);
  EXPECT_EQ(parse_slurm_state("SOMETHING_NEW"), SlurmState::unknown);
  EXPECT_EQ(parse_slurm_state(""), SlurmState::unknown);
  EXPECT_EQ(parse_slurm_state("COMPLETEDX"), SlurmState::unknown);
}

TEST(SlurmTaskRecord, TerminalStates) {
  for (auto s : {SlurmState::completed, SlurmState::failed, SlurmState::timeout, SlurmState::out_of_memory,
                 SlurmState::cancelled, SlurmState::node_fail, SlurmState::preempted, SlurmState::deadline}) {
    EXPECT_TRUE(is_terminal(s)) << to_string(s);
  }
  for (auto s : {SlurmState::pending, SlurmState::running, SlurmState::completing, SlurmState::requeued,
                 SlurmState::suspended, SlurmState::unknown}) {
    EXPECT_FALSE(is_terminal(s)) << to_string(s);
  }
}

TEST(SlurmTaskRecord, ParsesExitStatus) {
  EXPECT_EQ(parse_exit_status("3:0").exit_code, 3);
  EXPECT_EQ(parse_exit_status("0:15").signal, 15);
  EXPECT_EQ(parse_exit_status("0:15").exit_code, 0);
  EXPECT_THROW(parse_exit_status("3"), std::invalid_argument);
  EXPECT_THROW(parse_exit_status("a:b"), std::invalid_argument);
  EXPECT_THROW(parse_exit_status(""), std::invalid_argument);
}

TEST(SlurmTaskRecord, ExpandsIndexExpressions) {
  EXPECT_EQ(expand_index_expression("7"), (std::vector<int>{7}));
  EXPECT_EQ(expand_index_expression("[1-3,7]"), (std::vector<int>{1, 2, 3, 7}));
  EXPECT_EQ(expand_index_expression("1-5%1"), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(expand_index_expression("[0-9%2]").size(), 10u);
  EXPECT_EQ(expand_index_expression("[0-8:4]"), (std::vector<int>{0, 4, 8}));
  EXPECT_THROW(expand_index_expression("[1-3"), std::invalid_argument);
  EXPECT_THROW(expand_index_expression("5-3"), std::invalid_argument);
  EXPECT_THROW(expand_index_expression("x"), std::invalid_argument);
  EXPECT_THROW(expand_index_expression(""), std::invalid_argument);
}

TaskRecord rec(std::int64_t array, int task, SlurmState state) {
  TaskRecord r;
  r.array_job_id = array;
  r.task_id = task;
  r.state = state;
  return r;
}

TEST(SlurmTaskRecord, LatestPerTaskKeepsTheLastRecord) {
  const auto out = latest_per_task({rec(5, 0, SlurmState::failed), rec(5, 1, SlurmState::completed),
                                    rec(5, 0, SlurmState::completed)});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].task_id, 1);
  EXPECT_EQ(out[1].task_id, 0);
  EXPECT_EQ(out[1].state, SlurmState::completed);
  EXPECT_EQ(out[1].label(), "5_0");
  EXPECT_EQ(rec(9, -1, SlurmState::failed).label(), "9");
}

TEST(SlurmTaskRecord, TasksOfArrayFillsPendingRemainderFromTheArrayRecord) {
  // Measured (jobcomp, array 8 = 0-5%1 cancelled while task 0 ran): task 0 has its own record,
  // tasks 1-5 only the record "JobId=8" without array fields.
  const auto tasks = tasks_of_array({rec(8, 0, SlurmState::cancelled), rec(8, -1, SlurmState::cancelled),
                                     rec(3, 2, SlurmState::completed)},
                                    8, 6);
  ASSERT_EQ(tasks.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(tasks[i].has_value()) << i;
    EXPECT_EQ(tasks[i]->task_id, i);
    EXPECT_EQ(tasks[i]->state, SlurmState::cancelled);
  }
  const auto partial = tasks_of_array({rec(8, 1, SlurmState::completed)}, 8, 3);
  EXPECT_FALSE(partial[0].has_value());
  EXPECT_TRUE(partial[1].has_value());
  EXPECT_FALSE(partial[2].has_value());
  EXPECT_FALSE(find_task({rec(8, 1, SlurmState::completed)}, 8, 2).has_value());
  EXPECT_TRUE(find_task({rec(8, 1, SlurmState::completed)}, 8, 1).has_value());
}

}  // namespace
}  // namespace sievebench::jobs::slurm
