// The one fork/exec helper: argv without a shell, capture (apart and merged), environment, work
// directory, timeouts (of the child and of its process group), exit code versus signal, start
// failures, descriptor hygiene, and spawn_child for supervised children.
#include "jobs/io/child_process.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

namespace sievebench::jobs {
namespace {

using Output = ChildOptions::Output;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(ChildProcess, CapturesOutputApartAndTheExitCode) {
  const ChildResult r = run_child({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.signal, 0);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.stdout_text, "out\n");
  EXPECT_EQ(r.stderr_text, "err\n");
  EXPECT_NE(describe_failure({"sh"}, r).find("exited with 3: err"), std::string::npos);
}

TEST(ChildProcess, MergedOutputKeepsTheOrderOfWriting) {
  ChildOptions o;
  o.output = Output::merged;
  const ChildResult r = run_child({"/bin/sh", "-c", "echo a; echo b >&2; echo c"}, o);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.stdout_text, "a\nb\nc\n");
  EXPECT_TRUE(r.stderr_text.empty());
}

TEST(ChildProcess, ArgumentsAreNotInterpretedByAShell) {
  const ChildResult r = run_child({"/bin/echo", "$HOME", "a b", ";", "*", "`id`"});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.stdout_text, "$HOME a b ; * `id`\n");
}

TEST(ChildProcess, ReportsSignalEnvironmentAndWorkDirectory) {
  const ChildResult killed = run_child({"/bin/sh", "-c", "kill -9 $$"});
  EXPECT_EQ(killed.signal, 9);
  EXPECT_EQ(killed.exit_code, -1);
  ChildOptions o;
  o.env = {{"SLURM_CONF", "/x/slurm.conf"}, {"HOME", "/replaced"}};
  o.work_dir = "/";
  const ChildResult env = run_child({"/bin/sh", "-c", "printf '%s %s %s' \"$SLURM_CONF\" \"$HOME\" \"$PWD\""}, o);
  EXPECT_EQ(env.stdout_text, "/x/slurm.conf /replaced /");
}

TEST(ChildProcess, StdinIsDevNull) {
  const ChildResult r = run_child({"/bin/cat"});
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.stdout_text.empty());
}

TEST(ChildProcess, LargeOutputDoesNotDeadlock) {
  // 1 MiB on each pipe: more than a pipe buffer, so both must be drained concurrently.
  const ChildResult r = run_child({"/bin/sh", "-c", "head -c 1048576 /dev/zero; head -c 1048576 /dev/zero >&2"});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.stdout_text.size(), 1048576u);
  EXPECT_EQ(r.stderr_text.size(), 1048576u);
}

TEST(ChildProcess, TimeoutKillsTheChild) {
  ChildOptions o;
  o.timeout_s = 0.2;
  o.output = Output::merged;
  const auto t0 = std::chrono::steady_clock::now();
  const ChildResult r = run_child({"/bin/sleep", "5"}, o);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.signal, 9);
  EXPECT_LT(seconds_since(t0), 4.0);  // well below the 5 s of the sleep
}

// True once `pid` has ended (gone, or a zombie waiting for its new parent), within `wait_s`.
bool ends_within(pid_t pid, double wait_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (seconds_since(t0) < wait_s) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    if (!std::getline(stat, line)) return true;
    const auto close = line.rfind(')');
    if (close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z') return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST(ChildProcess, TimeoutKillsTheProcessGroup) {
  ChildOptions o;
  o.timeout_s = 0.5;
  o.own_process_group = true;
  const auto t0 = std::chrono::steady_clock::now();
  // The background sleep (its pid printed first) is a grandchild: only the group kill reaches it.
  const ChildResult r = run_child({"/bin/sh", "-c", "sleep 30 & echo $!; sleep 30"}, o);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.signal, 9);
  EXPECT_LT(seconds_since(t0), 5.0);  // far below the 30 s the children would sleep
  ASSERT_FALSE(r.stdout_text.empty());
  EXPECT_TRUE(ends_within(static_cast<pid_t>(std::stol(r.stdout_text)), 5.0));
}

TEST(ChildProcess, ChildThatClosesItsOutputIsStillHeldToTheDeadline) {
  ChildOptions o;
  o.timeout_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const ChildResult r = run_child({"/bin/sh", "-c", "exec >&- 2>&-; sleep 5"}, o);
  EXPECT_TRUE(r.timed_out);
  EXPECT_LT(seconds_since(t0), 4.0);
}

TEST(ChildProcess, StartFailuresThrowWithTheirStage) {
  ChildOptions in_path;
  in_path.search_path = true;
  try {
    run_child({"sievebench-no-such-program"}, in_path);
    FAIL() << "no exception";
  } catch (const ChildProcessError& e) {
    EXPECT_EQ(e.stage(), ChildProcessError::Stage::exec);
    EXPECT_NE(std::string(e.what()).find("sievebench-no-such-program"), std::string::npos);
  }
  try {
    run_child({"/nonexistent/binary"});
    FAIL() << "no exception";
  } catch (const ChildProcessError& e) {
    EXPECT_EQ(e.stage(), ChildProcessError::Stage::exec);
  }
  ChildOptions o;
  o.work_dir = "/nonexistent-dir";
  try {
    run_child({"/bin/true"}, o);
    FAIL() << "no exception";
  } catch (const ChildProcessError& e) {
    EXPECT_EQ(e.stage(), ChildProcessError::Stage::work_dir);
  }
  EXPECT_THROW(run_child({}), ChildProcessError);
  // Without search_path a bare name is not looked up in PATH; with it, it is.
  EXPECT_THROW(run_child({"true"}), ChildProcessError);
  EXPECT_TRUE(run_child({"true"}, in_path).ok());
}

TEST(ChildProcess, NoDescriptorOfTheParentLeaksIntoTheChild) {
  // A descriptor opened WITHOUT O_CLOEXEC (as a library might) must still not reach the child; the
  // shell's builtin test looks at its own descriptor table (fd 1, the capture pipe, as the control).
  const int fd = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(fd, 3);
  const std::string probe = "for n in 1 " + std::to_string(fd) +
                            "; do if [ -e /proc/$$/fd/$n ]; then echo \"$n open\"; else echo \"$n closed\"; fi; done";
  const ChildResult r = run_child({"/bin/sh", "-c", probe});
  ::close(fd);
  ASSERT_TRUE(r.ok()) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "1 open\n" + std::to_string(fd) + " closed\n");
}

TEST(ChildProcess, SpawnedChildIsReapedByTheCaller) {
  ChildOptions o;
  o.output = Output::inherited;
  const pid_t pid = spawn_child({"/bin/sh", "-c", "exit 7"}, o);
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const ChildEnd end = decode_wait_status(status);
  EXPECT_EQ(end.exit_code, 7);
  EXPECT_EQ(end.signal, 0);

  const pid_t sleeper = spawn_child({"/bin/sleep", "30"}, o);
  ::kill(sleeper, SIGTERM);
  ASSERT_EQ(::waitpid(sleeper, &status, 0), sleeper);
  EXPECT_EQ(decode_wait_status(status).signal, SIGTERM);
  EXPECT_EQ(decode_wait_status(status).exit_code, -1);

  EXPECT_THROW(spawn_child({"/nonexistent/binary"}, o), ChildProcessError);
  EXPECT_THROW(spawn_child({"/bin/true"}, ChildOptions{}), ChildProcessError);  // a pipe no one drains
}

}  // namespace
}  // namespace sievebench::jobs
