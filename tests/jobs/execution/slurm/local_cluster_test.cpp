// A real single-node Slurm on loopback (scripts/slurm-local-cluster.sh), driven only through the
// jobs/slurm wrappers: sbatch argv builder, process runner, squeue / jobcomp / scontrol parsers and the
// failure classification. Skips when the Slurm or munge binaries are not installed; needs root.
// Slurm's own time limit (TIMEOUT, --signal ahead of it) is exercised once, in slurm_sweep_test.cpp,
// because its 1-minute minimum makes it the slowest test of the suite.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "jobs/execution/slurm/failure_class.h"
#include "jobs/execution/slurm/jobcomp_parse.h"
#include "jobs/execution/slurm/process_runner.h"
#include "jobs/execution/slurm/sacct_parse.h"
#include "jobs/execution/slurm/slurm_commands.h"
#include "jobs/execution/slurm/squeue_parse.h"
#include "tests/jobs/execution/slurm/local_cluster.h"

namespace sievebench::jobs::slurm {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using testing::slurp;

constexpr const char* kTaskScript = R"SH(#!/bin/sh
# $1 = outcomes: array task 0 exits 0, 1 exits 3, 2 sleeps until scancel'ed, 3 is killed by SIGKILL.
# $1 = trap: records a clean timeout on the --signal warning (exit 124 = kCleanTimeoutExitCode).
trap 'echo "clean timeout at $(date +%s)"; exit 124' USR1
case "$1:$SLURM_ARRAY_TASK_ID" in
  outcomes:0) echo ok; exit 0 ;;
  outcomes:1) echo "simulated solver divergence" >&2; exit 3 ;;
  outcomes:2) sleep 120 & wait ;;
  outcomes:3) kill -9 $$ ;;
  trap:*) sleep 300 & wait ;;
esac
)SH";

class SlurmLocalCluster : public testing::LocalClusterTest {
 protected:
  void SetUp() override {
    LocalClusterTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    std::ofstream(dir_ / "task.sh") << kTaskScript;
    fs::permissions(dir_ / "task.sh", fs::perms::owner_all, fs::perm_options::add);
    fs::create_directories(dir_ / "out");
  }

  std::int64_t submit(const std::string& mode, ArrayRange array, double time_limit_s, int signal_ahead_s) const {
    SbatchRequest request;
    request.script_path = (dir_ / "task.sh").string();
    request.script_args = {mode};
    request.job_name = "sb-test-" + mode;
    request.array = array;
    request.time_limit_s = time_limit_s;
    request.signal_ahead_s = signal_ahead_s;
    request.output_path = (dir_ / "out" / "%A_%a.out").string();
    request.error_path = (dir_ / "out" / "%A_%a.err").string();
    request.working_dir = dir_.string();
    request.extra_args = {"--oversubscribe"};  // all test tasks at once on a 2-core machine
    const auto argv = build_sbatch_argv(request);
    const ProcessResult r = slurm(argv);
    EXPECT_TRUE(r.ok()) << describe_failure(argv, r);
    return parse_sbatch_parsable(r.stdout_text).job_id;
  }

  std::vector<TaskRecord> active(const std::vector<std::int64_t>& ids) const {
    const ProcessResult r = slurm(squeue_argv(ids));
    if (!r.ok() && is_squeue_unknown_job_error(r.stderr_text)) return {};
    EXPECT_TRUE(r.ok()) << describe_failure(squeue_argv(ids), r);
    return parse_squeue(r.stdout_text);
  }

  // Polls squeue (and the jobcomp log) until every job left the queue and every task has a final
  // record, or the deadline passes. `on_poll` sees the active tasks.
  template <class OnPoll>
  bool wait_for(const std::vector<std::pair<std::int64_t, int>>& arrays, double deadline_s, OnPoll on_poll) const {
    std::vector<std::int64_t> ids;
    for (const auto& [id, n] : arrays) ids.push_back(id);
    const auto end = Clock::now() + std::chrono::duration<double>(deadline_s);
    while (Clock::now() < end) {
      const auto now_active = active(ids);
      on_poll(now_active);
      if (now_active.empty()) {
        const auto done = completed();
        bool all = true;
        for (const auto& [id, n] : arrays) {
          for (const auto& t : tasks_of_array(done, id, n)) all = all && t && is_terminal(t->state);
        }
        if (all) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    return false;
  }
};

TEST_F(SlurmLocalCluster, ExitCodesCancelCrashAndCleanTimeout) {
  const auto t0 = Clock::now();
  const std::int64_t outcomes = submit("outcomes", {0, 3, 0}, 300, 0);
  // The warning that --signal=B:USR1@T sends ahead of the limit, delivered at once with scancel
  // (Slurm's own --signal timing needs the 1-minute limit: see HardTimeLimitAndSignalAhead).
  const std::int64_t trap = submit("trap", {0, 0, 0}, 300, 0);
  ASSERT_GT(outcomes, 0);
  ASSERT_GT(trap, 0);

  bool cancelled = false, warned = false;
  const bool done = wait_for({{outcomes, 4}, {trap, 1}}, 60, [&](const std::vector<TaskRecord>& now) {
    const auto sleeper = find_task(now, outcomes, 2);
    if (!cancelled && sleeper && sleeper->state == SlurmState::running) {
      const ProcessResult r = slurm(scancel_argv({sleeper->label()}));
      EXPECT_TRUE(r.ok()) << describe_failure({"scancel"}, r);
      cancelled = true;
    }
    const auto trapper = find_task(now, trap, 0);
    // Give the batch shell a moment to install its trap after the task turned RUNNING.
    if (!warned && trapper && trapper->state == SlurmState::running &&
        fs::exists(dir_ / "out" / (std::to_string(trap) + "_0.out"))) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      const ProcessResult r = slurm(scancel_argv({trapper->label()}, "USR1", true));
      EXPECT_TRUE(r.ok()) << describe_failure({"scancel --signal=USR1"}, r);
      warned = true;
    }
  });
  ASSERT_TRUE(done) << "jobs did not finish within 60 s; jobcomp log:\n" << slurp(dir_ / "log" / "jobcomp.log");
  std::cout << "[cluster] jobs finished " << std::chrono::duration<double>(Clock::now() - t0).count()
            << " s after the first submission\n";
  EXPECT_TRUE(cancelled);
  EXPECT_TRUE(warned);

  const auto records = completed();
  const auto tasks = tasks_of_array(records, outcomes, 4);
  ASSERT_TRUE(tasks[0] && tasks[1] && tasks[2] && tasks[3]);

  EXPECT_EQ(tasks[0]->state, SlurmState::completed);
  EXPECT_EQ(classify(*tasks[0]).kind, TaskVerdict::Kind::finished);
  // Scheduler success alone does not make a case succeed: without its result file it is missing_result.
  EXPECT_EQ(resolve_case(classify(*tasks[0]), false, "no done marker").failure, db::FailureClass::missing_result);

  EXPECT_EQ(tasks[1]->state, SlurmState::failed);
  EXPECT_EQ(tasks[1]->exit_code, 3);
  EXPECT_EQ(classify(*tasks[1]).failure, db::FailureClass::error);
  EXPECT_NE(slurp(dir_ / "out" / (std::to_string(outcomes) + "_1.err")).find("simulated solver divergence"),
            std::string::npos);

  EXPECT_EQ(tasks[2]->state, SlurmState::cancelled);
  EXPECT_EQ(classify(*tasks[2]).failure, db::FailureClass::cancelled);

  EXPECT_EQ(tasks[3]->state, SlurmState::failed);
  EXPECT_EQ(tasks[3]->signal, 9);
  EXPECT_EQ(classify(*tasks[3]).failure, db::FailureClass::crash);

  const auto trapped = tasks_of_array(records, trap, 1)[0];
  ASSERT_TRUE(trapped);
  EXPECT_EQ(trapped->state, SlurmState::failed);
  EXPECT_EQ(trapped->exit_code, kCleanTimeoutExitCode);
  EXPECT_EQ(classify(*trapped).failure, db::FailureClass::timeout);
  EXPECT_NE(slurp(dir_ / "out" / (std::to_string(trap) + "_0.out")).find("clean timeout"), std::string::npos);

  // scontrol still knows the jobs (MinJobAge=600) and keeps the signal that jobcomp loses.
  const ProcessResult shown = slurm(scontrol_show_job_argv(outcomes));
  ASSERT_TRUE(shown.ok()) << describe_failure({"scontrol"}, shown);
  const auto from_scontrol = find_task(parse_scontrol_jobs(shown.stdout_text), outcomes, 2);
  ASSERT_TRUE(from_scontrol);
  EXPECT_EQ(from_scontrol->state, SlurmState::cancelled);
  EXPECT_EQ(from_scontrol->signal, 15);

  // This cluster has no accounting: sacct says so, and the caller falls back as above.
  const ProcessResult acct = slurm(sacct_argv({outcomes}, "now-1day"));
  EXPECT_FALSE(acct.ok());
  EXPECT_TRUE(is_sacct_disabled_error(acct.stderr_text + acct.stdout_text)) << acct.stderr_text;
}

}  // namespace
}  // namespace sievebench::jobs::slurm
