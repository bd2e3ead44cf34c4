// Fixture of the tests that need a REAL Slurm: a single-node cluster on loopback started with
// scripts/slurm-local-cluster.sh in a private temp directory (ports derived from the pid, so
// parallel test processes get their own cluster), stopped in TearDown, which checks that exactly
// the daemons this test started are gone and that no other slurmctld was touched: a decoy process
// named slurmctld (a copy of sleep) started before the cluster must survive its stop, and so must
// every slurmctld that ran before SetUp, except those of sibling test clusters (their own test
// stops them, possibly while this one runs). Skips when the Slurm or munge binaries are not
// installed; needs root.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "jobs/execution/slurm/jobcomp_parse.h"
#include "jobs/execution/slurm/process_runner.h"
#include "jobs/execution/slurm/task_record.h"

namespace sievebench::jobs::slurm::testing {

namespace fs = std::filesystem;

inline bool installed(const std::string& name) {
  for (const char* dir : {"/usr/sbin", "/usr/bin", "/sbin", "/bin", "/usr/local/sbin", "/usr/local/bin"}) {
    if (access((std::string(dir) + "/" + name).c_str(), X_OK) == 0) return true;
  }
  return false;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The command line of process `pid`, arguments joined by spaces ("" when it is gone).
inline std::string cmdline_of(int pid) {
  std::string text = slurp(fs::path("/proc") / std::to_string(pid) / "cmdline");
  for (char& c : text) {
    if (c == '\0') c = ' ';
  }
  return text;
}

// pids of every process named `comm` on the machine.
inline std::set<int> pids_named(const std::string& comm) {
  std::set<int> out;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string c = slurp(entry.path() / "comm");
    if (!c.empty() && c.back() == '\n') c.pop_back();
    if (c == comm) out.insert(std::stoi(name));
  }
  return out;
}

class LocalClusterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* bin : {"slurmctld", "slurmd", "munged", "sbatch", "squeue", "scancel", "scontrol"}) {
      if (!installed(bin)) {
        GTEST_SKIP() << "Slurm is not installed (" << bin << " missing): "
                     << "apt-get install -y --no-install-recommends slurm-wlm munge";
      }
    }
    ASSERT_EQ(geteuid(), 0u) << "the loopback Slurm cluster must be started as root";
    dir_ = fs::temp_directory_path() / ("sb_slurm_cluster_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const int base = 20000 + 2 * (getpid() % 6000);  // below the ephemeral range (32768+)
    options_.env = {{"SLURM_CONF", (dir_ / "slurm.conf").string()},
                    {"SLURM_LOCAL_CTLD_PORT", std::to_string(base)},
                    {"SLURM_LOCAL_D_PORT", std::to_string(base + 1)},
                    {"SLURM_LOCAL_STOP_TIMEOUT_S", "10"}};
    options_.timeout_s = 60;
    // Every slurmctld already running, except the clusters of sibling test processes (started
    // by this script with -f <tmp>/sb_slurm_cluster_<their pid>/slurm.conf): those are stopped by
    // their own test whenever it ends, which may be while this one runs. A slurmctld that is
    // exiting has an empty command line (the kernel drops it with the address space; so does a
    // zombie, and a process gone since the listing reads as empty too): a sibling's daemonising
    // parent shows up so while that cluster starts, and ends on its own.
    for (int pid : pids_named("slurmctld")) {
      const std::string command = cmdline_of(pid);
      if (command.empty() || command.find("sb_slurm_cluster_") != std::string::npos) continue;
      foreign_ctld_.insert(pid);
    }
    // The decoy: a process named slurmctld that is not ours; stopping the cluster must leave it.
    fs::create_directories(dir_ / "decoy");
    fs::copy_file("/bin/sleep", dir_ / "decoy" / "slurmctld");
    ChildOptions decoy_options;
    decoy_options.output = ChildOptions::Output::inherited;
    decoy_pid_ = spawn_child({(dir_ / "decoy" / "slurmctld").string(), "600"}, decoy_options);
    const ProcessResult r = run_process({"bash", script(), "start", dir_.string()}, options_);
    started_ = true;
    ASSERT_TRUE(r.ok()) << describe_failure({"slurm-local-cluster.sh start"}, r) << "\n" << r.stderr_text;
    EXPECT_NE(r.stdout_text.find("export SLURM_CONF=" + (dir_ / "slurm.conf").string()), std::string::npos);
  }

  void TearDown() override {
    if (!started_) return;
    std::set<int> ours;
    for (const char* name : {"munge/munged.pid", "run/slurmctld.pid", "run/slurmd.pid"}) {
      const std::string text = slurp(dir_ / name);
      if (!text.empty()) ours.insert(std::stoi(text));
    }
    const ProcessResult r = run_process({"bash", script(), "stop", dir_.string()}, options_);
    EXPECT_TRUE(r.ok()) << describe_failure({"slurm-local-cluster.sh stop"}, r) << "\n" << r.stderr_text;
    for (int pid : ours) EXPECT_FALSE(fs::exists("/proc/" + std::to_string(pid))) << "daemon " << pid << " still runs";
    const std::set<int> after = pids_named("slurmctld");
    for (int pid : foreign_ctld_) {
      EXPECT_TRUE(after.count(pid) == 1) << "a slurmctld this test did not start (pid " << pid << ") was stopped";
    }
    if (decoy_pid_ > 0) {
      int status = 0;
      const pid_t ended = ::waitpid(decoy_pid_, &status, WNOHANG);  // 0: still running
      EXPECT_EQ(ended, 0) << "the decoy slurmctld (pid " << decoy_pid_ << ") was stopped with the cluster";
      if (ended == 0) {
        ::kill(decoy_pid_, SIGKILL);
        ::waitpid(decoy_pid_, &status, 0);
      }
    }
    if (HasFailure()) {
      std::cout << "[cluster] logs kept in " << dir_ << "\n";
    } else {
      fs::remove_all(dir_);
    }
  }

  static std::string script() { return std::string(SIEVEBENCH_SOURCE_DIR) + "/scripts/slurm-local-cluster.sh"; }

  ProcessResult slurm(const std::vector<std::string>& argv) const { return run_process(argv, options_); }

  // Final records of the jobcomp log (latest per task).
  std::vector<TaskRecord> completed() const {
    return latest_per_task(parse_jobcomp_log(slurp(dir_ / "log" / "jobcomp.log")).records);
  }

  fs::path dir_;
  ProcessOptions options_;
  bool started_ = false;
  std::set<int> foreign_ctld_;
  pid_t decoy_pid_ = -1;
};

}  // namespace sievebench::jobs::slurm::testing
