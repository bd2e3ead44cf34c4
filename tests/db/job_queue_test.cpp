#include "db/job_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>

#include "db/result_store.h"
#include "db/sweep_store.h"
#include "tests/db/temp_db.h"

namespace sievebench::db {
namespace {

using testing::make_jobs;
using testing::make_run;
using testing::make_sweep;
using testing::scalar;
using testing::TempDb;
using testing::worker;

constexpr double kLease = 60.0;

class DbJobQueue : public ::testing::Test {
 protected:
  void SetUp() override { c_ = std::make_unique<Connection>(db_.open_migrated()); }
  Connection& c() { return *c_; }
  SweepId submit(int n, int max_attempts = 3, const std::string& name = "s") {
    return insert_sweep(c(), make_sweep(name, max_attempts), make_jobs(n), 100.0).sweep_id;
  }
  TempDb db_;
  std::unique_ptr<Connection> c_;
};

TEST_F(DbJobQueue, EmptyQueueClaimsNothing) {
  EXPECT_FALSE(claim_next(c(), worker("w"), kLease, 100.0).has_value());
}

TEST_F(DbJobQueue, ClaimOrderIsPriorityThenId) {
  std::vector<NewJob> jobs = make_jobs(5);
  jobs[1].priority = 5;
  jobs[3].priority = 5;
  jobs[4].priority = -1;
  insert_sweep(c(), make_sweep("s"), jobs, 100.0);
  std::vector<std::int64_t> order;
  while (auto j = claim_next(c(), worker("w"), kLease, 101.0)) order.push_back(j->id.value);
  EXPECT_EQ(order, (std::vector<std::int64_t>{2, 4, 1, 3, 5}));
}

TEST_F(DbJobQueue, ClaimReturnsTheJobAndOpensAnAttempt) {
  const SweepId s = submit(1);
  const auto j = claim_next(c(), worker("w1"), kLease, 200.0);
  ASSERT_TRUE(j.has_value());
  EXPECT_EQ(j->sweep_id, s);
  EXPECT_EQ(j->attempt, 1);
  EXPECT_EQ(j->max_attempts, 3);
  EXPECT_EQ(j->case_key, "key0");
  EXPECT_EQ(j->seed, 0);
  EXPECT_EQ(j->leased_until, 260.0);
  EXPECT_EQ(j->fit_models_json, R"(["first_order","weibull"])");
  EXPECT_NE(j->params_json.find("frequency_hz"), std::string::npos);
  const auto d = job_detail(c(), j->id);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->job.state, JobState::running);
  EXPECT_EQ(d->job.leased_by, "w1");
  ASSERT_EQ(d->attempts.size(), 1u);
  EXPECT_EQ(d->attempts[0].n, 1);
  EXPECT_EQ(d->attempts[0].outcome, AttemptOutcome::running);
  EXPECT_EQ(d->attempts[0].worker_id, "w1");
  EXPECT_EQ(d->attempts[0].host, "testhost");
  EXPECT_EQ(d->attempts[0].pid, 42);
  EXPECT_EQ(d->attempts[0].started_at, 200.0);
}

TEST_F(DbJobQueue, RunAfterDelaysTheClaim) {
  submit(1);
  const auto j = claim_next(c(), worker("w"), kLease, 101.0);
  ASSERT_TRUE(j);
  FailureReport r;
  r.failure_class = FailureClass::timeout;
  r.retryable = true;
  r.retry_delay_s = 30.0;
  EXPECT_EQ(fail(c(), j->id, j->attempt, "w", r, 110.0), JobState::queued);
  EXPECT_FALSE(claim_next(c(), worker("w"), kLease, 139.0).has_value());
  const auto again = claim_next(c(), worker("w"), kLease, 140.0);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->attempt, 2);
}

TEST_F(DbJobQueue, LeaseExpiryRequeuesThenFailsAfterMaxAttemptsKeepingHistory) {
  submit(1, 2);
  const auto a1 = claim_next(c(), worker("w1"), 10.0, 100.0);
  ASSERT_TRUE(a1);
  // Lease is valid until 110: a claim at 109 neither reaps nor finds another job.
  EXPECT_FALSE(claim_next(c(), worker("w2"), 10.0, 109.0).has_value());
  EXPECT_EQ(counts_by_state(c()).running, 1);
  // At 111 the lease has expired: the claim reaps it and w2 gets attempt 2 of the same job.
  const auto a2 = claim_next(c(), worker("w2"), 10.0, 111.0);
  ASSERT_TRUE(a2);
  EXPECT_EQ(a2->id, a1->id);
  EXPECT_EQ(a2->attempt, 2);
  // Attempts exhausted (2 of 2): the next expiry fails the job.
  const auto reaped = reap_expired(c(), 200.0);
  ASSERT_EQ(reaped.size(), 1u);
  EXPECT_EQ(reaped[0].id, a1->id);
  EXPECT_EQ(reaped[0].attempt, 2);
  EXPECT_EQ(reaped[0].new_state, JobState::failed);
  EXPECT_FALSE(claim_next(c(), worker("w3"), 10.0, 201.0).has_value());
  const auto d = job_detail(c(), a1->id);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->job.state, JobState::failed);
  EXPECT_EQ(d->job.failure_class, "lease_expired");
  EXPECT_EQ(d->job.finished_at, 200.0);
  ASSERT_EQ(d->attempts.size(), 2u);
  for (const auto& a : d->attempts) {
    EXPECT_EQ(a.outcome, AttemptOutcome::failed);
    EXPECT_EQ(a.failure_class, "lease_expired");
  }
  EXPECT_EQ(d->attempts[0].worker_id, "w1");
  EXPECT_EQ(d->attempts[0].ended_at, 111.0);
  EXPECT_EQ(d->attempts[1].worker_id, "w2");
  EXPECT_EQ(d->attempts[1].ended_at, 200.0);
  const auto failed = list_failed(c());
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_NE(failed[0].last_error->find("w2"), std::string::npos);
}

TEST_F(DbJobQueue, HeartbeatExtendsTheLeaseAndIsFenced) {
  submit(1);
  const auto j = claim_next(c(), worker("w1"), 10.0, 100.0);
  ASSERT_TRUE(j);
  EXPECT_TRUE(heartbeat(c(), j->id, j->attempt, "w1", 10.0, 0.5, 108.0));
  EXPECT_TRUE(reap_expired(c(), 115.0).empty());  // renewed until 118
  EXPECT_FALSE(heartbeat(c(), j->id, j->attempt, "other", 10.0, 0.6, 109.0));
  EXPECT_FALSE(heartbeat(c(), j->id, j->attempt + 1, "w1", 10.0, 0.6, 109.0));
  auto running = list_running(c());
  ASSERT_EQ(running.size(), 1u);
  EXPECT_EQ(running[0].progress, 0.5);
  EXPECT_EQ(running[0].leased_until, 118.0);
  EXPECT_EQ(running[0].host, "testhost");
  EXPECT_EQ(running[0].started_at, 100.0);
  // After expiry and re-claim by w2, w1's heartbeat of attempt 1 is rejected.
  const auto j2 = claim_next(c(), worker("w2"), 10.0, 130.0);
  ASSERT_TRUE(j2);
  EXPECT_FALSE(heartbeat(c(), j->id, j->attempt, "w1", 10.0, 0.9, 131.0));
  EXPECT_TRUE(heartbeat(c(), j2->id, j2->attempt, "w2", 10.0, 2.0, 131.0));
  EXPECT_EQ(list_running(c())[0].progress, 1.0);  // clamped to [0, 1]
}

TEST_F(DbJobQueue, StaleWorkerCannotCompleteOrFail) {
  submit(1);
  const auto a1 = claim_next(c(), worker("w1"), 10.0, 100.0);
  const auto a2 = claim_next(c(), worker("w2"), 10.0, 120.0);  // a1 reaped, re-claimed
  ASSERT_TRUE(a1 && a2);
  FailureReport r;
  r.message = "late";
  EXPECT_FALSE(fail(c(), a1->id, a1->attempt, "w1", r, 121.0).has_value());
  EXPECT_FALSE(complete(c(), a1->id, a1->attempt, "w1", make_run(), 121.0).has_value());
  EXPECT_FALSE(complete(c(), a2->id, a2->attempt, "w1", make_run(), 121.0).has_value());  // wrong owner
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM runs"), 0);
  EXPECT_FALSE(release(c(), a1->id, a1->attempt, "w1", 121.0));
  EXPECT_TRUE(complete(c(), a2->id, a2->attempt, "w2", make_run(), 122.0).has_value());
  EXPECT_FALSE(complete(c(), a2->id, a2->attempt, "w2", make_run(), 123.0).has_value());  // not twice
  EXPECT_EQ(counts_by_state(c()).done, 1);
}

TEST_F(DbJobQueue, FailRetryableRequeuesUntilBudgetThenFails) {
  submit(1, 2);
  auto j = claim_next(c(), worker("w"), kLease, 100.0);
  FailureReport r;
  r.failure_class = FailureClass::crash;
  r.message = "killed by signal 9";
  r.signal = 9;
  r.retryable = true;
  EXPECT_EQ(fail(c(), j->id, j->attempt, "w", r, 101.0), JobState::queued);
  j = claim_next(c(), worker("w"), kLease, 102.0);
  ASSERT_TRUE(j);
  EXPECT_EQ(j->attempt, 2);
  EXPECT_EQ(fail(c(), j->id, j->attempt, "w", r, 103.0), JobState::failed);
  const auto d = job_detail(c(), j->id);
  EXPECT_EQ(d->job.state, JobState::failed);
  EXPECT_EQ(d->job.failure_class, "crash");
  EXPECT_EQ(d->job.last_error, "killed by signal 9");
  ASSERT_EQ(d->attempts.size(), 2u);
  EXPECT_EQ(d->attempts[1].signal, 9);
  EXPECT_EQ(d->attempts[1].outcome, AttemptOutcome::failed);
  EXPECT_FALSE(d->job.leased_by.has_value());
}

TEST_F(DbJobQueue, NonRetryableFailureFailsAtOnce) {
  submit(1, 5);
  const auto j = claim_next(c(), worker("w"), kLease, 100.0);
  FailureReport r;
  r.failure_class = FailureClass::invalid_scene;
  r.message = "/deck/surface/aperture_m: must be > 0";
  r.exit_code = 3;
  r.retryable = default_retryable(r.failure_class);
  EXPECT_EQ(fail(c(), j->id, j->attempt, "w", r, 101.0), JobState::failed);
  const auto f = list_failed(c());
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].failure_class, "invalid_scene");
  EXPECT_EQ(f[0].attempt, 1);
  EXPECT_EQ(f[0].max_attempts, 5);
  EXPECT_EQ(job_detail(c(), j->id)->attempts[0].exit_code, 3);
}

TEST_F(DbJobQueue, ReleaseReturnsTheJobWithoutConsumingBudget) {
  submit(1, 1);
  const auto j = claim_next(c(), worker("w"), kLease, 100.0);
  EXPECT_TRUE(release(c(), j->id, j->attempt, "w", 101.0));
  const auto j2 = claim_next(c(), worker("w"), kLease, 102.0);
  ASSERT_TRUE(j2);  // still claimable although max_attempts was 1
  EXPECT_EQ(j2->attempt, 2);
  EXPECT_EQ(j2->max_attempts, 2);
  const auto d = job_detail(c(), j->id);
  ASSERT_EQ(d->attempts.size(), 2u);
  EXPECT_EQ(d->attempts[0].outcome, AttemptOutcome::released);
}

TEST_F(DbJobQueue, RequeueFailedCreatesNewAttemptsAndKeepsHistory) {
  const SweepId s = submit(3, 1);
  FailureReport r;
  r.failure_class = FailureClass::timeout;
  for (int i = 0; i < 2; ++i) {
    const auto j = claim_next(c(), worker("w"), kLease, 100.0);
    fail(c(), j->id, j->attempt, "w", r, 101.0);
  }
  const auto third = claim_next(c(), worker("w"), kLease, 100.0);
  complete(c(), third->id, third->attempt, "w", make_run(), 102.0);
  ASSERT_EQ(counts_by_state(c(), s).failed, 2);

  RequeueFilter by_class;
  by_class.failure_class = FailureClass::unstable;
  EXPECT_EQ(requeue(c(), by_class, 110.0), 0);  // no unstable failures

  RequeueFilter f;
  f.sweep = s;
  EXPECT_EQ(requeue(c(), f, 110.0), 2);  // only the failed ones, not the done one
  const StateCounts n = counts_by_state(c(), s);
  EXPECT_EQ(n.queued, 2);
  EXPECT_EQ(n.done, 1);
  const auto again = claim_next(c(), worker("w2"), kLease, 111.0);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->attempt, 2);
  EXPECT_EQ(again->max_attempts, 2);  // attempt 1 + fresh budget of the sweep's max_attempts (1)
  const auto d = job_detail(c(), again->id);
  ASSERT_EQ(d->attempts.size(), 2u);
  EXPECT_EQ(d->attempts[0].outcome, AttemptOutcome::failed);
  EXPECT_EQ(d->attempts[0].failure_class, "timeout");
  EXPECT_EQ(d->attempts[1].outcome, AttemptOutcome::running);
  EXPECT_FALSE(d->job.failure_class.has_value());
}

TEST_F(DbJobQueue, RequeueDoneByIdReplacesTheRunOnCompletion) {
  submit(1);
  const auto j = claim_next(c(), worker("w"), kLease, 100.0);
  const auto run1 = complete(c(), j->id, j->attempt, "w", make_run(4), 101.0);
  ASSERT_TRUE(run1);
  RequeueFilter f;
  f.states = {JobState::done};
  f.ids = {j->id};
  f.attempts_budget = 2;
  EXPECT_EQ(requeue(c(), f, 110.0), 1);
  EXPECT_EQ(run_for_job(c(), j->id), run1);  // old result kept until the rerun succeeds
  const auto j2 = claim_next(c(), worker("w"), kLease, 111.0);
  ASSERT_TRUE(j2);
  EXPECT_EQ(j2->max_attempts, 3);
  const auto run2 = complete(c(), j2->id, j2->attempt, "w", make_run(6), 112.0);
  ASSERT_TRUE(run2);
  EXPECT_NE(*run2, *run1);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM runs"), 1);
  EXPECT_EQ(scalar(c(), "SELECT attempt FROM runs"), 2);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM residual_samples"), 6 * 2);  // old samples gone (cascade)
  EXPECT_EQ(job_detail(c(), j->id)->attempts.size(), 2u);
}

TEST_F(DbJobQueue, RequeueRefusesRunningOrQueuedStates) {
  RequeueFilter f;
  f.states = {JobState::running};
  EXPECT_THROW(requeue(c(), f, 1.0), std::invalid_argument);
  f.states = {JobState::queued};
  EXPECT_THROW(requeue(c(), f, 1.0), std::invalid_argument);
}

TEST_F(DbJobQueue, CancelStopsQueuedAndFencesOutRunning) {
  const SweepId s = submit(3);
  const SweepId other = submit(1, 3, "other");
  const auto j = claim_next(c(), worker("w"), kLease, 100.0);
  ASSERT_TRUE(j);
  CancelFilter f;
  f.sweep = s;
  EXPECT_EQ(cancel(c(), f, 105.0), 3);
  EXPECT_EQ(counts_by_state(c(), s).cancelled, 3);
  EXPECT_EQ(counts_by_state(c(), other).queued, 1);
  EXPECT_FALSE(heartbeat(c(), j->id, j->attempt, "w", kLease, 0.5, 106.0));
  EXPECT_FALSE(complete(c(), j->id, j->attempt, "w", make_run(), 107.0).has_value());
  const auto d = job_detail(c(), j->id);
  EXPECT_EQ(d->job.state, JobState::cancelled);
  EXPECT_EQ(d->attempts[0].outcome, AttemptOutcome::cancelled);
  EXPECT_EQ(d->attempts[0].ended_at, 105.0);
  EXPECT_EQ(claim_next(c(), worker("w"), kLease, 108.0)->sweep_id, other);
  EXPECT_THROW(cancel(c(), CancelFilter{}, 109.0), std::invalid_argument);
  RequeueFilter rq;
  rq.states = {JobState::cancelled};
  rq.ids = {j->id};
  EXPECT_EQ(requeue(c(), rq, 110.0), 1);
  EXPECT_EQ(counts_by_state(c(), s).queued, 1);
}

TEST_F(DbJobQueue, CancelByIds) {
  submit(4);
  CancelFilter f;
  f.ids = {JobId{2}, JobId{4}};
  EXPECT_EQ(cancel(c(), f, 1.0), 2);
  const StateCounts n = counts_by_state(c());
  EXPECT_EQ(n.cancelled, 2);
  EXPECT_EQ(n.queued, 2);
  EXPECT_EQ(n.total(), 4);
}

TEST_F(DbJobQueue, JobDetailOfUnknownJobIsEmpty) { EXPECT_FALSE(job_detail(c(), JobId{999}).has_value()); }

// Two threads, each with its own connection, drain 200 jobs: every job is claimed exactly once.
TEST_F(DbJobQueue, NoDoubleClaimBetweenConnections) {
  constexpr int kJobs = 200;
  submit(kJobs);
  std::vector<std::vector<std::int64_t>> claimed(2);
  std::atomic<int> errors{0};
  auto drain = [&](int t) {
    try {
      Connection conn = db_.open();
      const std::string id = "w" + std::to_string(t);
      while (auto j = claim_next(conn, worker(id), kLease, 100.0)) {
        claimed[t].push_back(j->id.value);
        if (!complete(conn, j->id, j->attempt, id, make_run(2, 0), 101.0)) ++errors;
      }
    } catch (const std::exception&) {
      ++errors;
    }
  };
  std::thread a(drain, 0), b(drain, 1);
  a.join();
  b.join();
  EXPECT_EQ(errors.load(), 0);
  std::set<std::int64_t> all(claimed[0].begin(), claimed[0].end());
  all.insert(claimed[1].begin(), claimed[1].end());
  EXPECT_EQ(claimed[0].size() + claimed[1].size(), static_cast<std::size_t>(kJobs));
  EXPECT_EQ(all.size(), static_cast<std::size_t>(kJobs));
  EXPECT_EQ(counts_by_state(c()).done, kJobs);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM attempts"), kJobs);
}

}  // namespace
}  // namespace sievebench::db
