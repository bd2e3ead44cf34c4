// SlurmBackend against a scripted SlurmClient and a FakeClock: packing and splitting, the files
// handed to the tasks, ingest of result files, failure attribution from task records and lease
// renewal, without a cluster (the real one is in local_cluster_test.cpp / slurm_sweep_test.cpp).
#include "jobs/execution/slurm/slurm_backend.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "db/backend_store.h"
#include "db/job_queue.h"
#include "db/result_store.h"
#include "db/sweep_store.h"
#include "jobs/execution/service.h"
#include "jobs/execution/slurm/case_file_names.h"
#include "jobs/execution/slurm/manifest.h"
#include "jobs/execution/slurm/result_file.h"
#include "jobs/execution/slurm/slurm_jobs_view.h"
#include "tests/db/temp_db.h"
#include "tests/jobs/execution/slurm/sample_run_result.h"

namespace sievebench::jobs::slurm {
namespace {

namespace fs = std::filesystem;
using db::testing::scalar;
using db::testing::scalar_text;

class FakeSlurm final : public SlurmClient {
 public:
  std::int64_t submit(const SbatchRequest& r) override {
    if (refuse) throw std::runtime_error("sbatch: error: Batch job submission failed: Invalid partition");
    requests.push_back(r);
    return next_id++;
  }
  int max_array_size() override { return max_array; }
  std::vector<TaskRecord> active(const std::vector<std::int64_t>&) override { return queue; }
  std::vector<TaskRecord> finished(const std::vector<std::int64_t>&, double) override { return done; }
  std::vector<TaskRecord> shown(std::int64_t) override { return {}; }
  void cancel(const std::vector<std::string>& labels) override {
    cancelled.insert(cancelled.end(), labels.begin(), labels.end());
  }

  void set_done(std::int64_t array, int task, SlurmState state, int exit_code = 0, int signal = 0) {
    TaskRecord r;
    r.array_job_id = array;
    r.task_id = task;
    r.raw_job_id = array + task;
    r.state = state;
    r.state_text = std::string(to_string(state));
    r.exit_code = exit_code;
    r.signal = signal;
    done.push_back(r);
  }
  void set_active(std::int64_t array, int task, SlurmState state) {
    TaskRecord r;
    r.array_job_id = array;
    r.task_id = task;
    r.state = state;
    queue.push_back(r);
  }

  std::vector<SbatchRequest> requests;
  std::vector<TaskRecord> queue, done;
  std::vector<std::string> cancelled;
  std::int64_t next_id = 100;
  int max_array = 1001;
  bool refuse = false;
};

solver::RunResult small_result(double scale) {
  solver::RunResult r;
  r.classes = {testing::sphere_class("fines", 0.003, 3.5e-5, 10, 3.5e-4)};
  for (int i = 0; i < 4; ++i) {
    solver::ResidualSample s;
    s.t_s = 0.1 * i;
    s.mass_kg = {3.5e-4 * (1.0 - 0.1 * i) * scale};
    s.count = {10 - i};
    s.kinetic_energy_j = 1e-6 * i;
    r.samples.push_back(s);
  }
  r.diagnostics.steps = 400;
  return r;
}

struct SlurmBackendTest : ::testing::Test {
  db::testing::TempDb tmp;
  db::Connection c = tmp.open_migrated();
  FakeClock clock{1.0e9};
  FakeSlurm slurm;
  fs::path shared = fs::path(tmp.dir()) / "shared";

  void add_jobs(int n, std::optional<double> time_limit_s = std::nullopt) {
    db::SweepSpec s = db::testing::make_sweep("sweep", 2);
    s.time_limit_s = time_limit_s;
    std::vector<db::NewJob> jobs;
    for (int i = 0; i < n; ++i) {
      db::NewJob j = db::testing::make_job(i);
      j.case_key = "case" + std::to_string(i);
      jobs.push_back(j);
    }
    db::insert_sweep(c, s, jobs, clock.now_s());
  }
  SlurmBackendOptions options(int cases_per_task = 1, int array_max = 0) {
    SlurmBackendOptions o;
    o.db_path = tmp.path();
    o.shared_dir = shared;
    o.executable = "/opt/sb/bin/sievebench";
    o.cases_per_task = cases_per_task;
    o.array_max = array_max;
    o.lease_s = 60.0;
    o.retry_delay_s = 0.0;
    o.lost_grace_s = 30.0;
    return o;
  }
  std::string state(int job) { return scalar_text(c, "SELECT state FROM jobs WHERE id = " + std::to_string(job)); }
  std::string reason(int job) {
    return scalar_text(c, "SELECT coalesce(failure_class, '') FROM jobs WHERE id = " + std::to_string(job));
  }
  fs::path results(const std::string& batch) { return shared / batch / "results"; }
  ManifestCase manifest_case(const std::string& batch, int task, int k) {
    return read_manifest(shared / batch / "manifests" / manifest_file_name(task)).cases.at(static_cast<std::size_t>(k));
  }
};

TEST_F(SlurmBackendTest, PacksCasesSplitsArraysAndRecordsTaskIds) {
  add_jobs(5, 100.0);
  SlurmBackend b(options(2, 2), slurm, clock);
  const std::string batch = b.submit({});
  EXPECT_EQ(b.claimed(), 5);
  // 5 cases, 2 per task = 3 tasks; at most 2 tasks per array = 2 sbatch calls (offsets 0 and 2).
  ASSERT_EQ(slurm.requests.size(), 2u);
  const auto argv0 = build_sbatch_argv(slurm.requests[0]);
  EXPECT_EQ(slurm.requests[0].array.first, 0);
  EXPECT_EQ(slurm.requests[0].array.last, 1);
  EXPECT_EQ(slurm.requests[0].script_args, std::vector<std::string>{"0"});
  EXPECT_EQ(slurm.requests[1].array.last, 0);
  EXPECT_EQ(slurm.requests[1].script_args, std::vector<std::string>{"2"});
  EXPECT_EQ(slurm.requests[0].job_name, batch);
  // Two cases of 100 s + 120 s margin = 320 s -> 6 minutes; warning min(120, 5/6 of 360) = 120 s ahead.
  EXPECT_NE(std::find(argv0.begin(), argv0.end(), "--time=0-00:06:00"), argv0.end());
  EXPECT_NE(std::find(argv0.begin(), argv0.end(), "--signal=B:USR1@120"), argv0.end());
  // The last task has one case: 220 s -> 4 minutes.
  EXPECT_DOUBLE_EQ(slurm.requests[1].time_limit_s, 220.0);

  EXPECT_EQ(scalar_text(c, "SELECT group_concat(external_id, ',') FROM (SELECT external_id FROM attempts ORDER BY job_id)"),
            "100_0,100_0,100_1,100_1,101_0");
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM attempts WHERE backend = 'slurm' AND worker_id = 'slurm:" + batch + "'"), 5);
  const ManifestCase m = manifest_case(batch, 1, 1);
  EXPECT_EQ(m.job_id, 4);
  EXPECT_EQ(m.case_key, "case3");
  EXPECT_DOUBLE_EQ(m.time_limit_s, 100.0);
  EXPECT_EQ(m.scene.at("motion").at("frequency_hz"), 23.0);  // make_job(3): 20 + 3 Hz
  std::ifstream script(shared / batch / "task.sh");
  const std::string text{std::istreambuf_iterator<char>(script), {}};
  EXPECT_NE(text.find("exec '/opt/sb/bin/sievebench' run-task --shared-dir '" + shared.string() + "' '" +
                      (shared / batch / "manifests" / "task_").string() +
                      "'\"$(($1 + SLURM_ARRAY_TASK_ID))\".json"),
            std::string::npos)
      << text;
}

TEST_F(SlurmBackendTest, UsesTheClustersArrayLimitAndRefusesWhenNothingIsReady) {
  add_jobs(3);
  slurm.max_array = 2;
  SlurmBackend b(options(1, 0), slurm, clock);
  b.submit({});
  ASSERT_EQ(slurm.requests.size(), 2u);
  EXPECT_EQ(slurm.requests[0].array.last, 1);
  EXPECT_DOUBLE_EQ(slurm.requests[0].time_limit_s, 24.0 * 3600.0);  // no case limit: 24 h
  EXPECT_FALSE(b.submit_ready({}).has_value());
  EXPECT_THROW(b.submit({}), std::runtime_error);
}

TEST_F(SlurmBackendTest, IngestsResultsAndAttributesEveryFailureToItsCause) {
  add_jobs(7);
  SlurmBackend b(options(1), slurm, clock);
  const std::string batch = b.submit({});
  ASSERT_EQ(slurm.requests.size(), 1u);
  const fs::path dir = results(batch);
  // job 1: result, task COMPLETED.   job 2: result although the task then FAILED (a valid result wins).
  write_case_result(dir, {"case0", 1, 1, "cafe01", "dem", small_result(1.0)});
  write_case_result(dir, {"case1", 1, 2, "cafe01", "dem", small_result(0.5)});
  // job 3: the task recorded an instability.  job 4: FAILED 3:0 without files.  job 5: CANCELLED.
  write_case_failure(dir, {"case2", 1, 3, db::FailureClass::unstable, "overlap 0.4 of radius > 0.25 at t_s=0.1"});
  // job 6: COMPLETED 0:0 but its result file was damaged after the marker.  job 7: TIMEOUT.
  write_case_result(dir, {"case5", 1, 6, "cafe01", "dem", small_result(1.0)});
  { std::ofstream(dir / result_file_name("case5", 1), std::ios::app) << "x"; }
  slurm.set_done(100, 0, SlurmState::completed);
  slurm.set_done(100, 1, SlurmState::failed, 0, 9);
  slurm.set_done(100, 2, SlurmState::completed);
  slurm.set_done(100, 3, SlurmState::failed, 3);
  slurm.set_done(100, 4, SlurmState::cancelled);
  slurm.set_done(100, 5, SlurmState::completed);
  slurm.set_done(100, 6, SlurmState::timeout, 0, 15);
  clock.advance(5.0);
  const auto st = b.poll({batch});
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].state, ExecutionState::failed);
  EXPECT_EQ(st[0].failed_jobs.size(), 5u);

  EXPECT_EQ(state(1), "done");
  EXPECT_EQ(state(2), "done");
  EXPECT_EQ(scalar_text(c, "SELECT git_hash FROM runs WHERE job_id = 1"), "cafe01");
  const auto run = db::run_for_job(c, db::JobId{2});
  ASSERT_TRUE(run);
  const auto curves = db::load_residual_curves(c, *run);
  ASSERT_EQ(curves.size(), 1u);
  EXPECT_EQ(curves[0].mass_kg, (std::vector<double>{1.75e-4, 3.5e-4 * 0.9 * 0.5, 3.5e-4 * 0.8 * 0.5, 3.5e-4 * 0.7 * 0.5}));

  EXPECT_EQ(state(3), "failed");  // unstable is final
  EXPECT_EQ(reason(3), "unstable");
  EXPECT_NE(scalar_text(c, "SELECT last_error FROM jobs WHERE id = 3").find("overlap 0.4"), std::string::npos);
  EXPECT_EQ(state(4), "queued");  // error: retried (max_attempts 2)
  EXPECT_EQ(reason(4), "error");
  EXPECT_EQ(scalar(c, "SELECT exit_code FROM attempts WHERE job_id = 4"), 3);
  EXPECT_EQ(state(5), "failed");
  EXPECT_EQ(reason(5), "cancelled");
  EXPECT_EQ(state(6), "queued");  // missing_result: retried
  EXPECT_EQ(reason(6), "missing_result");
  EXPECT_NE(scalar_text(c, "SELECT message FROM attempts WHERE job_id = 6").find("SHA-256"), std::string::npos)
      << scalar_text(c, "SELECT message FROM attempts WHERE job_id = 6");
  EXPECT_EQ(state(7), "failed");  // timeout is final, as for the local worker
  EXPECT_EQ(reason(7), "timeout");
  EXPECT_EQ(scalar(c, "SELECT signal FROM attempts WHERE job_id = 7"), 15);
  EXPECT_TRUE(db::open_attempts(c, "slurm").empty());
}

TEST_F(SlurmBackendTest, WaitsWhileActiveRenewsLeasesAndDeclaresUnknownTasksLost) {
  add_jobs(2);
  SlurmBackend b(options(1), slurm, clock);
  const std::string batch = b.submit({});
  slurm.set_active(100, 0, SlurmState::running);
  clock.advance(50.0);
  auto st = b.poll({batch});
  EXPECT_EQ(st[0].state, ExecutionState::running);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM jobs WHERE leased_until = " + std::to_string(clock.now_s() + 60.0)), 2);
  // Task 1 is unknown to every source: not failed at once (sacct may lag) ...
  clock.advance(20.0);
  b.poll({batch});
  EXPECT_EQ(state(2), "running");
  // ... but once the grace period (30 s) has passed.
  clock.advance(31.0);
  st = b.poll({batch});
  EXPECT_EQ(state(2), "queued");
  EXPECT_EQ(reason(2), "missing_result");
  EXPECT_NE(scalar_text(c, "SELECT message FROM attempts WHERE job_id = 2").find("lost"), std::string::npos);
  EXPECT_EQ(state(1), "running");
  EXPECT_EQ(st[0].state, ExecutionState::running);
  // A result appears while the task still runs: ingested at once.
  write_case_result(results(batch), {"case0", 1, 1, "cafe01", "fake", small_result(1.0)});
  st = b.poll({batch});
  EXPECT_EQ(state(1), "done");
  EXPECT_NE(scalar_text(c, "SELECT solver_version FROM runs WHERE job_id = 1").find("fake"), std::string::npos);
  EXPECT_EQ(st[0].state, ExecutionState::failed);
}

TEST_F(SlurmBackendTest, AnotherDriverAdoptsOpenBatches) {
  add_jobs(1);
  std::string batch;
  {
    SlurmBackend first(options(1), slurm, clock);
    batch = first.submit({});
  }
  SlurmBackend second(options(1), slurm, clock);
  // Its leases were renewed just now: the first driver may still be alive.
  EXPECT_TRUE(second.adopt().empty());
  clock.advance(31.0);  // > lease_s / 2 without a renewal
  EXPECT_EQ(second.adopt(), std::vector<std::string>{batch});
  write_case_result(results(batch), {"case0", 1, 1, "cafe01", "dem", small_result(1.0)});
  slurm.set_done(100, 0, SlurmState::completed);
  const auto st = second.poll({batch});
  EXPECT_EQ(st[0].state, ExecutionState::finished);
  EXPECT_EQ(state(1), "done");
}

TEST_F(SlurmBackendTest, SbatchRefusalFailsTheClaimedJobs) {
  add_jobs(2);
  slurm.refuse = true;
  SlurmBackend b(options(1), slurm, clock);
  EXPECT_THROW(b.submit({}), std::runtime_error);
  EXPECT_EQ(state(1), "queued");
  EXPECT_EQ(reason(1), "error");
  EXPECT_NE(scalar_text(c, "SELECT message FROM attempts WHERE job_id = 1").find("Invalid partition"), std::string::npos);
}

TEST_F(SlurmBackendTest, CancelScancelsOnlyTasksWithoutOtherLiveJobs) {
  add_jobs(4);
  SlurmBackend b(options(2), slurm, clock);
  b.submit({});  // tasks 100_0 = jobs 1, 2; 100_1 = jobs 3, 4
  Service s = Service::open(tmp.path(), DbAccess::existing);
  db::CancelFilter f;
  f.ids = {db::JobId{1}, db::JobId{3}, db::JobId{4}};
  const SlurmCancelReport rep = cancel_with_scancel(s, f, slurm);
  EXPECT_EQ(rep.cancelled, 3);
  EXPECT_EQ(rep.scancelled, std::vector<std::string>{"100_1"});
  EXPECT_EQ(slurm.cancelled, std::vector<std::string>{"100_1"});
  slurm.set_active(100, 0, SlurmState::pending);
  std::string problem;
  const auto running = slurm_running_tasks(s, std::nullopt, slurm, problem);
  ASSERT_EQ(running.size(), 1u);
  EXPECT_EQ(running[0].job, db::JobId{2});
  EXPECT_EQ(running[0].slurm_job, "100_0");
  EXPECT_EQ(running[0].state, "PENDING");
  EXPECT_TRUE(problem.empty());
}

// The Slurm ingest path stores like the local worker (jobs/execution/attempt.h store_attempt): the
// run is fitted right away and keeps the resolution record that run-task wrote with its result.
TEST_F(SlurmBackendTest, IngestFitsTheRunAndKeepsItsResolutionRecord) {
  add_jobs(1);
  SlurmBackend b(options(1), slurm, clock);
  const std::string batch = b.submit({});
  CaseResult r{"case0", 1, 1, "cafe01", "dem", small_result(1.0), nlohmann::json::object()};
  r.resolution = nlohmann::json{{"mode", "auto"}, {"source", "pilot"}, {"pilot_runs", 6}};
  write_case_result(results(batch), r);
  slurm.set_done(100, 0, SlurmState::completed);
  clock.advance(5.0);
  ASSERT_EQ(b.poll({batch})[0].state, ExecutionState::finished);
  EXPECT_EQ(state(1), "done");
  EXPECT_GT(scalar(c, "SELECT count(*) FROM fits f JOIN runs r ON r.id = f.run_id WHERE r.job_id = 1"), 0);
  EXPECT_EQ(scalar(c, "SELECT fits_pending FROM runs WHERE job_id = 1"), 0);
  EXPECT_EQ(scalar_text(c, "SELECT json_extract(diagnostics_json, '$.resolution.source') FROM runs WHERE job_id = 1"),
            "pilot");
  EXPECT_EQ(scalar(c, "SELECT json_extract(diagnostics_json, '$.resolution.pilot_runs') FROM runs WHERE job_id = 1"), 6);
  bool fits_event = false;
  for (const std::string& e : b.take_events()) fits_event = fits_event || e.find(" fits") != std::string::npos;
  EXPECT_TRUE(fits_event);
}

TEST(SlurmBackendPolicy, DefaultsAndClassMapping) {
  EXPECT_DOUBLE_EQ(task_time_limit_s({10.0, 20.0}), 150.0);
  EXPECT_DOUBLE_EQ(task_time_limit_s({10.0, std::nullopt}), 24.0 * 3600.0);
  EXPECT_EQ(default_signal_ahead_s(60.0), 50);
  EXPECT_EQ(default_signal_ahead_s(61.0), 100);
  EXPECT_EQ(default_signal_ahead_s(3600.0), 120);
  // The one failure table's retry policy, which both backends follow.
  EXPECT_FALSE(db::default_retryable(db::FailureClass::timeout));
  EXPECT_FALSE(db::default_retryable(db::FailureClass::cancelled));
  EXPECT_TRUE(db::default_retryable(db::FailureClass::crash));
  EXPECT_TRUE(db::default_retryable(db::FailureClass::missing_result));
  EXPECT_TRUE(db::default_retryable(db::FailureClass::node_failure));
}

// Shared settles run on local workers only: with such a job queued the backend says so and claims
// nothing (no silent fallback to each job settling itself).
TEST_F(SlurmBackendTest, RefusesSharedSettleJobsWithAClearError) {
  add_jobs(2);
  db::SweepSpec s = db::testing::make_sweep("shared", 2);
  db::NewJob j = db::testing::make_job(9);
  j.settle_group = std::string(64, 'a');
  db::insert_sweep(c, s, {j}, clock.now_s(), std::nullopt, {{j.settle_group, j.params_json}});
  SlurmBackend b(options(1), slurm, clock);
  try {
    b.submit_ready({});
    ADD_FAILURE() << "no error";
  } catch (const SharedSettleUnsupported& e) {
    EXPECT_EQ(std::string(e.what()).rfind(std::string(kSharedSettleUnsupported), 0), 0u) << e.what();
  }
  EXPECT_EQ(b.claimed(), 0);
  EXPECT_TRUE(slurm.requests.empty());
  EXPECT_EQ(db::counts_by_state(c).queued, 3);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
