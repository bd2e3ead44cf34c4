#include "jobs/execution/slurm/process_runner.h"

#include <gtest/gtest.h>

#include <chrono>

namespace sievebench::jobs::slurm {
namespace {

TEST(SlurmProcessRunner, CapturesOutputAndExitCode) {
  const ProcessResult r = run_process({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.signal, 0);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.stdout_text, "out\n");
  EXPECT_EQ(r.stderr_text, "err\n");
  EXPECT_NE(describe_failure({"sh"}, r).find("exited with 3: err"), std::string::npos);
}

TEST(SlurmProcessRunner, ArgumentsAreNotInterpretedByAShell) {
  const ProcessResult r = run_process({"/bin/echo", "$HOME", "a b", ";", "*"});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.stdout_text, "$HOME a b ; *\n");
}

TEST(SlurmProcessRunner, ReportsSignalAndEnvironment) {
  const ProcessResult killed = run_process({"/bin/sh", "-c", "kill -9 $$"});
  EXPECT_EQ(killed.signal, 9);
  EXPECT_EQ(killed.exit_code, -1);
  ProcessOptions options;
  options.env = {{"SLURM_CONF", "/x/slurm.conf"}};
  const ProcessResult env = run_process({"/bin/sh", "-c", "printf %s \"$SLURM_CONF\""}, options);
  EXPECT_EQ(env.stdout_text, "/x/slurm.conf");
}

TEST(SlurmProcessRunner, LargeOutputDoesNotDeadlock) {
  // 1 MiB on each pipe: more than a pipe buffer, so both must be drained concurrently.
  const ProcessResult r = run_process(
      {"/bin/sh", "-c", "head -c 1048576 /dev/zero; head -c 1048576 /dev/zero >&2"});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.stdout_text.size(), 1048576u);
  EXPECT_EQ(r.stderr_text.size(), 1048576u);
}

TEST(SlurmProcessRunner, TimeoutKillsTheProcessGroup) {
  ProcessOptions options;
  options.timeout_s = 0.3;
  const auto start = std::chrono::steady_clock::now();
  const ProcessResult r = run_process({"/bin/sh", "-c", "sleep 30 & sleep 30"}, options);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.signal, 9);
  EXPECT_LT(elapsed, 5.0);  // far below the 30 s the children would sleep
}

TEST(SlurmProcessRunner, MissingProgramThrows) {
  EXPECT_THROW(run_process({"sievebench-no-such-program"}), ProcessError);
  EXPECT_THROW(run_process({}), ProcessError);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
