// The Slurm client tools' settings of the child-process helper (its own tests are in
// tests/jobs/io/child_process_test.cpp): PATH lookup, separate capture, the process group killed at
// the timeout, a program that cannot be started is a ProcessError.
#include "jobs/execution/slurm/process_runner.h"

#include <gtest/gtest.h>

namespace sievebench::jobs::slurm {
namespace {

TEST(SlurmProcessRunner, LooksUpThePathAndCapturesApart) {
  const ProcessResult r = run_process({"sh", "-c", "echo out; echo err >&2; exit 3"});  // "sh" from PATH
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.stdout_text, "out\n");
  EXPECT_EQ(r.stderr_text, "err\n");
  EXPECT_NE(describe_failure({"sh"}, r).find("exited with 3: err"), std::string::npos);
  ProcessOptions options;
  options.env = {{"SLURM_CONF", "/x/slurm.conf"}};
  EXPECT_EQ(run_process({"sh", "-c", "printf %s \"$SLURM_CONF\""}, options).stdout_text, "/x/slurm.conf");
  EXPECT_DOUBLE_EQ(ProcessOptions{}.timeout_s, 120.0);
}

TEST(SlurmProcessRunner, TimeoutEndsTheTool) {
  ProcessOptions options;
  options.timeout_s = 0.3;
  const ProcessResult r = run_process({"sleep", "30"}, options);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.signal, 9);
}

TEST(SlurmProcessRunner, MissingProgramThrows) {
  EXPECT_THROW(run_process({"sievebench-no-such-program"}), ProcessError);
  EXPECT_THROW(run_process({}), ProcessError);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
