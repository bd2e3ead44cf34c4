#include "jobs/execution/slurm/jobcomp_parse.h"

#include <gtest/gtest.h>

#include <string>

namespace sievebench::jobs::slurm {
namespace {

// Captured from DIR/log/jobcomp.log of the loopback cluster (Slurm 22.05.8, jobcomp/filetxt): array 1
// = 0-4 (task 0 exit 0, task 1 exit 3, task 2 scancel'ed, task 3 `kill -9 $$`, task 4 scancel),
// job 2 = trap on --signal=B:USR1@30 exiting 42, job 3 = `sleep 300` over -t 1.
constexpr const char* kLog =
    "JobId=4 UserId=root(0) GroupId=root(0) Name=arrtest JobState=COMPLETED Partition=debug TimeLimit=5 StartTime=2026-12-13T04:40:40 EndTime=2026-12-13T04:40:40 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:40:39 EligibleTime=2026-12-13T04:40:39 ArrayJobId=1 ArrayTaskId=0 DerivedExitCode=0:0 ExitCode=0:0 \n"
    "JobId=5 UserId=root(0) GroupId=root(0) Name=arrtest JobState=FAILED Partition=debug TimeLimit=5 StartTime=2026-12-13T04:40:40 EndTime=2026-12-13T04:40:40 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:40:39 EligibleTime=2026-12-13T04:40:39 ArrayJobId=1 ArrayTaskId=1 DerivedExitCode=0:0 ExitCode=3:0 \n"
    "JobId=7 UserId=root(0) GroupId=root(0) Name=arrtest JobState=FAILED Partition=debug TimeLimit=5 StartTime=2026-12-13T04:40:40 EndTime=2026-12-13T04:40:40 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:40:39 EligibleTime=2026-12-13T04:40:39 ArrayJobId=1 ArrayTaskId=3 DerivedExitCode=0:0 ExitCode=0:9 \n"
    "JobId=6 UserId=root(0) GroupId=root(0) Name=arrtest JobState=CANCELLED Partition=debug TimeLimit=5 StartTime=2026-12-13T04:40:40 EndTime=2026-12-13T04:40:42 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:40:39 EligibleTime=2026-12-13T04:40:39 ArrayJobId=1 ArrayTaskId=2 DerivedExitCode=0:0 ExitCode=0:0 \n"
    "JobId=1 UserId=root(0) GroupId=root(0) Name=arrtest JobState=CANCELLED Partition=debug TimeLimit=5 StartTime=2026-12-13T04:40:40 EndTime=2026-12-13T04:40:42 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:40:39 EligibleTime=2026-12-13T04:40:39 ArrayJobId=1 ArrayTaskId=4 DerivedExitCode=0:0 ExitCode=0:0 \n"
    "JobId=2 UserId=root(0) GroupId=root(0) Name=trap JobState=FAILED Partition=debug TimeLimit=1 StartTime=2026-12-13T04:40:40 EndTime=2026-12-13T04:41:03 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:40:39 EligibleTime=2026-12-13T04:40:39 DerivedExitCode=0:0 ExitCode=42:0 \n"
    "JobId=3 UserId=root(0) GroupId=root(0) Name=tlimit JobState=TIMEOUT Partition=debug TimeLimit=1 StartTime=2026-12-13T04:40:40 EndTime=2026-12-13T04:42:03 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:40:39 EligibleTime=2026-12-13T04:40:39 DerivedExitCode=0:0 ExitCode=0:0 \n";

// Captured: array 8 = 0-5%1 scancel'ed while task 0 ran; tasks 1-5 (pending) are the record JobId=8.
constexpr const char* kPendingCancelled =
    "JobId=8 UserId=root(0) GroupId=root(0) Name=pend JobState=CANCELLED Partition=debug TimeLimit=1 StartTime=2026-12-13T04:55:42 EndTime=2026-12-13T04:55:42 NodeList=(null) NodeCnt=0 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:55:40 EligibleTime=unknown DerivedExitCode=0:0 ExitCode=0:0 \n"
    "JobId=9 UserId=root(0) GroupId=root(0) Name=pend JobState=CANCELLED Partition=debug TimeLimit=1 StartTime=2026-12-13T04:55:41 EndTime=2026-12-13T04:55:42 NodeList=localhost NodeCnt=1 ProcCnt=1 WorkDir=/tmp/slc.2kK0 ReservationName= Tres=cpu=1,mem=21694M,node=1,billing=1 Account= QOS= WcKey= Cluster=unknown SubmitTime=2026-12-13T04:55:40 EligibleTime=2026-12-13T04:55:41 ArrayJobId=8 ArrayTaskId=0 DerivedExitCode=0:0 ExitCode=0:0 \n";

// Captured (truncated after Reason's neighbours): `scontrol --oneliner show job 1` of the same array.
constexpr const char* kScontrol =
    "JobId=1 ArrayJobId=1 ArrayTaskId=4 JobName=arrtest UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=4294901759 Nice=0 Account=(null) QOS=(null) JobState=CANCELLED Reason=None Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:15 RunTime=00:00:02 TimeLimit=00:05:00 Command=/tmp/slc.2kK0/arr.sh WorkDir=/tmp/slc.2kK0 StdErr=/tmp/slc.2kK0/out/1_4.err StdIn=/dev/null StdOut=/tmp/slc.2kK0/out/1_4.out Power= \n"
    "JobId=7 ArrayJobId=1 ArrayTaskId=3 JobName=arrtest UserId=root(0) GroupId=root(0) JobState=FAILED Reason=JobLaunchFailure Dependency=(null) Requeue=1 Restarts=0 ExitCode=0:9 RunTime=00:00:00\n"
    "JobId=8 ArrayJobId=8 ArrayTaskId=1-5%1 ArrayTaskThrottle=1 JobName=pend UserId=root(0) GroupId=root(0) JobState=PENDING Reason=JobArrayTaskLimit ExitCode=0:0\n";

TEST(SlurmJobcompParse, ArrayTasksStatesAndExitCodes) {
  const JobcompChunk chunk = parse_jobcomp_log(kLog);
  EXPECT_EQ(chunk.consumed, std::string(kLog).size());
  const auto& r = chunk.records;
  ASSERT_EQ(r.size(), 7u);
  const auto t0 = find_task(r, 1, 0), t1 = find_task(r, 1, 1), t2 = find_task(r, 1, 2), t3 = find_task(r, 1, 3),
             t4 = find_task(r, 1, 4);
  ASSERT_TRUE(t0 && t1 && t2 && t3 && t4);
  EXPECT_EQ(t0->state, SlurmState::completed);
  EXPECT_EQ(t0->raw_job_id, 4);
  EXPECT_EQ(t1->state, SlurmState::failed);
  EXPECT_EQ(t1->exit_code, 3);
  EXPECT_EQ(t2->state, SlurmState::cancelled);
  EXPECT_EQ(t3->signal, 9);
  EXPECT_EQ(t4->raw_job_id, 1);  // the array's own id went to the last task started
  const auto trap = find_task(r, 2, -1), over = find_task(r, 3, -1);
  ASSERT_TRUE(trap && over);
  EXPECT_EQ(trap->exit_code, 42);
  EXPECT_EQ(over->state, SlurmState::timeout);
}

TEST(SlurmJobcompParse, PartialLastLineIsLeftForTheNextRead) {
  const std::string text(kLog);
  const std::string cut = text.substr(0, text.size() - 40);
  const JobcompChunk first = parse_jobcomp_log(cut);
  EXPECT_EQ(first.records.size(), 6u);
  EXPECT_LT(first.consumed, cut.size());
  const JobcompChunk rest = parse_jobcomp_log(std::string_view(text).substr(first.consumed));
  ASSERT_EQ(rest.records.size(), 1u);
  EXPECT_EQ(rest.records[0].state, SlurmState::timeout);
  EXPECT_EQ(parse_jobcomp_log("JobId=1 JobState=COMPLETED").consumed, 0u);
}

TEST(SlurmJobcompParse, PendingRemainderCancelledIsTheArrayRecord) {
  const auto r = parse_jobcomp_log(kPendingCancelled).records;
  const auto tasks = tasks_of_array(r, 8, 6);
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(tasks[i].has_value()) << i;
    EXPECT_EQ(tasks[i]->state, SlurmState::cancelled);
  }
  EXPECT_EQ(tasks[0]->raw_job_id, 9);
}

TEST(SlurmJobcompParse, ScontrolOneliner) {
  const auto r = parse_scontrol_jobs(kScontrol);
  ASSERT_EQ(r.size(), 7u);  // 1_4, 1_3, 8_1..8_5
  EXPECT_EQ(r[0].label(), "1_4");
  EXPECT_EQ(r[0].signal, 15);  // scontrol keeps the signal jobcomp loses
  EXPECT_EQ(r[1].reason, "JobLaunchFailure");
  EXPECT_EQ(r[2].label(), "8_1");
  EXPECT_EQ(r[6].label(), "8_5");
  EXPECT_EQ(r[6].state, SlurmState::pending);
}

TEST(SlurmJobcompParse, KeyValuesKeepSpacesInValues) {
  const auto kv = parse_key_values("JobId=3 Command=/tmp/my dir/run.sh WorkDir=/tmp ReservationName= X=1");
  EXPECT_EQ(kv.at("Command"), "/tmp/my dir/run.sh");
  EXPECT_EQ(kv.at("ReservationName"), "");
  EXPECT_EQ(kv.at("X"), "1");
}

TEST(SlurmJobcompParse, RecordWithoutStateIsAnError) {
  EXPECT_THROW(parse_jobcomp_log("JobId=3 ExitCode=0:0\n"), std::invalid_argument);
  EXPECT_THROW(parse_jobcomp_log("JobId=x JobState=FAILED\n"), std::invalid_argument);
  EXPECT_THROW(parse_scontrol_jobs("JobId=3 JobState=FAILED ExitCode=zz\n"), std::invalid_argument);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
