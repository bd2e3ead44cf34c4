#include "jobs/execution/slurm/slurm_commands.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace sievebench::jobs::slurm {
namespace {

bool has(const std::vector<std::string>& argv, const std::string& arg) {
  return std::find(argv.begin(), argv.end(), arg) != argv.end();
}

SbatchRequest request() {
  SbatchRequest r;
  r.script_path = "/shared/run/task.sh";
  r.script_args = {"/shared/run/manifests"};
  r.job_name = "sb-7f3a";
  r.partition = "short";
  r.array = {0, 9, 4};
  r.time_limit_s = 3600;
  r.signal_ahead_s = 300;
  r.output_path = "/shared/run/log/%A_%a.out";
  r.error_path = "/shared/run/log/%A_%a.err";
  return r;
}

TEST(SlurmCommands, SbatchArgv) {
  const auto argv = build_sbatch_argv(request());
  EXPECT_EQ(argv.front(), "sbatch");
  EXPECT_TRUE(has(argv, "--parsable"));
  EXPECT_TRUE(has(argv, "--job-name=sb-7f3a"));
  EXPECT_TRUE(has(argv, "--array=0-9%4"));
  EXPECT_TRUE(has(argv, "--time=0-01:00:00"));
  EXPECT_TRUE(has(argv, "--signal=B:USR1@300"));
  EXPECT_TRUE(has(argv, "--partition=short"));
  EXPECT_TRUE(has(argv, "--output=/shared/run/log/%A_%a.out"));
  EXPECT_TRUE(has(argv, "--error=/shared/run/log/%A_%a.err"));
  ASSERT_GE(argv.size(), 2u);
  EXPECT_EQ(argv[argv.size() - 2], "/shared/run/task.sh");  // options before the script
  EXPECT_EQ(argv.back(), "/shared/run/manifests");
}

TEST(SlurmCommands, SbatchDefaultsAndExtras) {
  SbatchRequest r = request();
  r.partition.clear();
  r.signal_ahead_s = 0;
  r.error_path.clear();
  r.array = {3, 3, 0};
  r.extra_args = {"--oversubscribe"};
  const auto argv = build_sbatch_argv(r);
  EXPECT_TRUE(has(argv, "--array=3"));
  EXPECT_TRUE(has(argv, "--error=/shared/run/log/%A_%a.out"));
  EXPECT_TRUE(has(argv, "--oversubscribe"));
  for (const auto& a : argv) {
    EXPECT_NE(a.rfind("--partition", 0), 0u) << a;
    EXPECT_NE(a.rfind("--signal", 0), 0u) << a;
  }
}

TEST(SlurmCommands, SbatchRejectsBadRequestsNamingTheField) {
  auto expect_field = [](SbatchRequest r, const std::string& field) {
    try {
      build_sbatch_argv(r);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SbatchRequest r = request();
  r.script_path.clear();
  expect_field(r, "script_path");
  r = request();
  r.job_name = "a\nb";
  expect_field(r, "job_name");
  r = request();
  r.array = {5, 2, 0};
  expect_field(r, "array");
  r = request();
  r.time_limit_s = 0;
  expect_field(r, "time_limit_s");
  r = request();
  r.time_limit_s = 60;
  r.signal_ahead_s = 60;  // not shorter than the 1 min limit
  expect_field(r, "signal_ahead_s");
  r = request();
  r.signal_name = "USR1;rm";
  expect_field(r, "signal_name");
}

TEST(SlurmCommands, TimeLimitRoundsUpToWholeMinutes) {
  EXPECT_EQ(format_time_limit(1), "0-00:01:00");
  EXPECT_EQ(format_time_limit(60), "0-00:01:00");
  EXPECT_EQ(format_time_limit(61), "0-00:02:00");
  EXPECT_EQ(format_time_limit(90000), "1-01:00:00");
  EXPECT_THROW(format_time_limit(-1), std::invalid_argument);
}

TEST(SlurmCommands, ParsesSbatchParsable) {
  EXPECT_EQ(parse_sbatch_parsable("1\n").job_id, 1);  // captured from the loopback cluster
  const SubmittedJob j = parse_sbatch_parsable("1234;cluster_a\n");
  EXPECT_EQ(j.job_id, 1234);
  EXPECT_EQ(j.cluster, "cluster_a");
  EXPECT_EQ(parse_sbatch_parsable("site banner\n77\n").job_id, 77);
  EXPECT_THROW(parse_sbatch_parsable(""), std::invalid_argument);
  EXPECT_THROW(parse_sbatch_parsable("Submitted batch job 12\n"), std::invalid_argument);
  EXPECT_THROW(parse_sbatch_parsable("12;\n"), std::invalid_argument);
  EXPECT_THROW(parse_sbatch_parsable("-3\n"), std::invalid_argument);
}

TEST(SlurmCommands, QueryArgv) {
  const auto q = squeue_argv({12, 15});
  EXPECT_TRUE(has(q, "--jobs=12,15"));
  EXPECT_TRUE(has(q, "--array"));
  EXPECT_TRUE(has(q, "--noheader"));
  const auto s = sacct_argv({12}, "now-2days");
  EXPECT_TRUE(has(s, "--parsable2"));
  EXPECT_TRUE(has(s, "--starttime=now-2days"));
  EXPECT_TRUE(has(s, "--format=JobID,JobIDRaw,State,ExitCode,Reason"));
  EXPECT_EQ(scancel_argv({"12_3"}), (std::vector<std::string>{"scancel", "12_3"}));
  EXPECT_EQ(scancel_argv({"12"}, "USR1"), (std::vector<std::string>{"scancel", "--signal=USR1", "12"}));
  EXPECT_EQ(scancel_argv({"12_0"}, "USR1", true),
            (std::vector<std::string>{"scancel", "--signal=USR1", "--batch", "12_0"}));
  EXPECT_EQ(scontrol_show_job_argv(5).back(), "5");
}

TEST(SlurmCommands, MaxArraySizeAndSplitting) {
  // Captured line of `scontrol show config` on the loopback cluster.
  EXPECT_EQ(parse_max_array_size("MaxArrayCount = 0\nMaxArraySize            = 1001\nMaxJobCount = 1\n"), 1001);
  EXPECT_THROW(parse_max_array_size("MaxJobCount = 1\n"), std::invalid_argument);
  const auto chunks = split_array(2500, 1001);
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(chunks[0].offset, 0);
  EXPECT_EQ(chunks[0].count, 1001);
  EXPECT_EQ(chunks[2].offset, 2002);
  EXPECT_EQ(chunks[2].count, 498);
  EXPECT_TRUE(split_array(0, 1001).empty());
  EXPECT_EQ(split_array(1001, 1001).size(), 1u);
  EXPECT_THROW(split_array(5, 0), std::invalid_argument);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
