// Shared settles in the queue: a settle is claimed once (also by two connections at once), its jobs
// are not claimable before its bed exists and then carry it, a crashed settle (expired lease) is
// claimed again, a settle that fails for good fails its queued jobs with the reason, a requeue of
// those jobs queues the settle again, and claim_next (the Slurm claim) never hands out such jobs.
#include "db/settle_store.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <variant>

#include "db/job_queue.h"
#include "db/result_store.h"
#include "db/sweep_store.h"
#include "tests/db/temp_db.h"

namespace sievebench::db {
namespace {

using testing::make_run;
using testing::make_sweep;
using testing::scalar;
using testing::scalar_text;
using testing::TempDb;
using testing::worker;

constexpr double kLease = 60.0;
const std::string kGroupA(64, 'a');
const std::string kGroupB(64, 'b');

SettleBed bed_of(const std::string& text) {
  SettleBed b;
  b.text = text;
  b.sha = "sha-" + text;
  b.solver_version = "test";
  b.wall_s = 2.0;
  b.cpu_s = 1.5;
  b.steps = 1000;
  return b;
}

class DbSettleStore : public ::testing::Test {
 protected:
  void SetUp() override { c_ = std::make_unique<Connection>(db_.open_migrated()); }
  Connection& c() { return *c_; }
  // `n` jobs of group A (and `n_b` of group B, and `n_own` that settle themselves).
  SweepId submit(int n, int n_b = 0, int n_own = 0, int max_attempts = 2) {
    std::vector<NewJob> jobs = testing::make_jobs(n + n_b + n_own);
    for (int i = 0; i < n + n_b; ++i) jobs[static_cast<std::size_t>(i)].settle_group = i < n ? kGroupA : kGroupB;
    std::vector<NewSettle> settles{{kGroupA, testing::scene_json(20.0)}};
    if (n_b > 0) settles.push_back({kGroupB, testing::scene_json(25.0)});
    return insert_sweep(c(), make_sweep("s", max_attempts), jobs, 100.0, std::nullopt, settles).sweep_id;
  }
  TempDb db_;
  std::unique_ptr<Connection> c_;
};

ClaimedSettle settle_of(const std::optional<ClaimedWork>& w) {
  if (!w || !std::holds_alternative<ClaimedSettle>(*w)) throw std::runtime_error("not a settle");
  return std::get<ClaimedSettle>(*w);
}
ClaimedJob job_of(const std::optional<ClaimedWork>& w) {
  if (!w || !std::holds_alternative<ClaimedJob>(*w)) throw std::runtime_error("not a job");
  return std::get<ClaimedJob>(*w);
}

TEST_F(DbSettleStore, TheSettleGoesFirstAndItsJobsWaitForTheBed) {
  submit(3);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM settles"), 1);
  const ClaimedSettle s = settle_of(claim_work(c(), worker("w1"), kLease, 100.0));
  EXPECT_EQ(s.group_hash, kGroupA);
  EXPECT_EQ(s.attempt, 1);
  // While it runs, nothing else is claimable (the settle is claimed once, its jobs wait).
  EXPECT_FALSE(claim_work(c(), worker("w2"), kLease, 101.0).has_value());
  EXPECT_EQ(counts_by_state(c()).queued, 3);
  ASSERT_TRUE(complete_settle(c(), s.id, s.attempt, "w1", bed_of("BED"), 102.0));
  // A stale fence stores nothing.
  EXPECT_FALSE(complete_settle(c(), s.id, s.attempt, "w2", bed_of("OTHER"), 102.0));
  for (int i = 0; i < 3; ++i) {
    const ClaimedJob j = job_of(claim_work(c(), worker("w2"), kLease, 103.0));
    ASSERT_TRUE(j.bed.has_value());
    EXPECT_EQ(j.bed->group_hash, kGroupA);
    EXPECT_EQ(j.bed->text, "BED");
    RunRecord r = make_run(2, 0);
    r.settle_group = j.bed->group_hash;
    ASSERT_TRUE(complete(c(), j.id, j.attempt, "w2", r, 104.0).has_value());
  }
  EXPECT_FALSE(claim_work(c(), worker("w2"), kLease, 105.0).has_value());
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM runs WHERE settle_group = '" + kGroupA + "'"), 3);
  const std::vector<SettleRow> rows = list_settles(c());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].state, SettleState::done);
  EXPECT_EQ(rows[0].attempt, 1);
  EXPECT_EQ(rows[0].n_jobs, 3);
  EXPECT_EQ(rows[0].settle_wall_s, 2.0);
  EXPECT_EQ(settle_bed_text(c(), s.id), "BED");
}

TEST_F(DbSettleStore, OwnSettleJobsRunMeanwhileAndSlurmsClaimNeverTakesSharedJobs) {
  submit(2, 0, 2);
  // claim_next (Slurm) takes the two jobs that settle themselves, never the shared ones.
  std::vector<std::int64_t> plain;
  while (auto j = claim_next(c(), worker("slurm"), kLease, 100.0)) {
    EXPECT_FALSE(j->bed.has_value());
    plain.push_back(j->id.value);
  }
  EXPECT_EQ(plain.size(), 2u);
  EXPECT_EQ(count_shared_settle_jobs(c(), JobState::queued), 2);
  const ClaimedSettle s = settle_of(claim_work(c(), worker("w1"), kLease, 100.0));
  ASSERT_TRUE(complete_settle(c(), s.id, s.attempt, "w1", bed_of("BED"), 101.0));
  EXPECT_FALSE(claim_next(c(), worker("slurm"), kLease, 102.0).has_value());
  EXPECT_TRUE(job_of(claim_work(c(), worker("w1"), kLease, 102.0)).bed.has_value());
}

TEST_F(DbSettleStore, TwoConnectionsClaimTheSettleOnce) {
  submit(4, 4);
  std::atomic<int> settles{0}, jobs{0}, errors{0};
  auto drain = [&](int t) {
    try {
      Connection conn = db_.open();
      const std::string id = "w" + std::to_string(t);
      for (int idle = 0; idle < 2000;) {
        const std::optional<ClaimedWork> w = claim_work(conn, worker(id), kLease, 100.0);
        if (!w) {
          if (counts_by_state(conn).queued == 0) break;
          ++idle;
          std::this_thread::yield();
          continue;
        }
        if (std::holds_alternative<ClaimedSettle>(*w)) {
          const ClaimedSettle& s = std::get<ClaimedSettle>(*w);
          ++settles;
          if (!complete_settle(conn, s.id, s.attempt, id, bed_of("BED" + s.group_hash.substr(0, 1)), 101.0)) ++errors;
        } else {
          const ClaimedJob& j = std::get<ClaimedJob>(*w);
          ++jobs;
          if (!j.bed || !complete(conn, j.id, j.attempt, id, make_run(2, 0), 101.0)) ++errors;
        }
      }
    } catch (const std::exception&) {
      ++errors;
    }
  };
  std::thread a(drain, 0), b(drain, 1);
  a.join();
  b.join();
  EXPECT_EQ(errors.load(), 0);
  EXPECT_EQ(settles.load(), 2);  // one per group
  EXPECT_EQ(jobs.load(), 8);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM settles WHERE state = 'done' AND attempt = 1"), 2);
  EXPECT_EQ(counts_by_state(c()).done, 8);
}

TEST_F(DbSettleStore, ACrashedSettleIsClaimedAgainAfterItsLease) {
  submit(2);
  const ClaimedSettle first = settle_of(claim_work(c(), worker("dead"), kLease, 100.0));
  EXPECT_TRUE(heartbeat_settle(c(), first.id, first.attempt, "dead", kLease, 130.0));  // lease to 190
  EXPECT_FALSE(claim_work(c(), worker("w2"), kLease, 189.0).has_value());
  const ClaimedSettle again = settle_of(claim_work(c(), worker("w2"), kLease, 191.0));
  EXPECT_EQ(again.id, first.id);
  EXPECT_EQ(again.attempt, 2);
  // The dead worker's fence is gone.
  EXPECT_FALSE(heartbeat_settle(c(), first.id, first.attempt, "dead", kLease, 192.0));
  EXPECT_FALSE(complete_settle(c(), first.id, first.attempt, "dead", bed_of("X"), 192.0));
  ASSERT_TRUE(complete_settle(c(), again.id, again.attempt, "w2", bed_of("BED"), 193.0));
  EXPECT_EQ(job_of(claim_work(c(), worker("w2"), kLease, 194.0)).bed->text, "BED");
}

TEST_F(DbSettleStore, ASettleWhoseLeasesRunOutFailsItsJobs) {
  submit(2, 0, 0, 1);  // one attempt
  settle_of(claim_work(c(), worker("dead"), kLease, 100.0));
  EXPECT_FALSE(claim_work(c(), worker("w2"), kLease, 200.0).has_value());
  EXPECT_EQ(counts_by_state(c()).failed, 2);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM jobs WHERE failure_class = 'lease_expired'"), 2);
  EXPECT_EQ(scalar_text(c(), "SELECT last_error FROM jobs LIMIT 1"),
            "shared settle of group aaaaaaaaaaaa failed: lease expired (worker dead, attempt 1)");
}

TEST_F(DbSettleStore, AFailedSettleFailsItsJobsWithTheReasonAndARequeueRunsItAgain) {
  const SweepId sweep = submit(2, 1);
  const ClaimedSettle s = settle_of(claim_work(c(), worker("w1"), kLease, 100.0));
  ASSERT_EQ(s.group_hash, kGroupA);
  FailureReport f;
  f.failure_class = FailureClass::unstable;
  f.message = "during the settle: speed 30 m/s > 20 m/s at t_s=-0.1, particle 7";
  f.retryable = false;
  EXPECT_EQ(fail_settle(c(), s.id, s.attempt, "w1", f, 101.0), SettleState::failed);
  const std::vector<FailedJob> failed = list_failed(c());
  ASSERT_EQ(failed.size(), 2u);
  for (const FailedJob& j : failed) {
    EXPECT_EQ(j.failure_class, "unstable");
    EXPECT_EQ(j.last_error, "shared settle of group aaaaaaaaaaaa failed: " + f.message);
  }
  // Group B is unaffected.
  const ClaimedSettle b = settle_of(claim_work(c(), worker("w1"), kLease, 102.0));
  EXPECT_EQ(b.group_hash, kGroupB);
  // Requeueing the failed jobs queues their settle again, with a fresh budget.
  RequeueFilter rq;
  rq.sweep = sweep;
  EXPECT_EQ(requeue(c(), rq, 103.0), 2);
  const ClaimedSettle again = settle_of(claim_work(c(), worker("w1"), kLease, 104.0));
  EXPECT_EQ(again.id, s.id);
  EXPECT_EQ(again.attempt, 2);
  EXPECT_EQ(again.max_attempts, 3);  // attempt 1 + the sweep's budget of 2
}

TEST_F(DbSettleStore, ARetryableFailureRequeuesTheSettleAndKeepsItsJobsQueued) {
  submit(1);
  const ClaimedSettle s = settle_of(claim_work(c(), worker("w1"), kLease, 100.0));
  FailureReport f;
  f.failure_class = FailureClass::out_of_memory;
  f.message = "out of memory";
  f.retryable = true;
  f.retry_delay_s = 5.0;
  EXPECT_EQ(fail_settle(c(), s.id, s.attempt, "w1", f, 101.0), SettleState::queued);
  EXPECT_EQ(counts_by_state(c()).queued, 1);
  EXPECT_FALSE(claim_work(c(), worker("w1"), kLease, 105.0).has_value());  // run_after = 106
  EXPECT_EQ(settle_of(claim_work(c(), worker("w1"), kLease, 106.5)).attempt, 2);
}

TEST_F(DbSettleStore, ReleaseGivesTheSettleBackWithItsBudget) {
  submit(1, 0, 0, 1);
  const ClaimedSettle s = settle_of(claim_work(c(), worker("w1"), kLease, 100.0));
  EXPECT_TRUE(release_settle(c(), s.id, s.attempt, "w1", 101.0));
  EXPECT_FALSE(release_settle(c(), s.id, s.attempt, "w1", 101.0));
  const ClaimedSettle again = settle_of(claim_work(c(), worker("w2"), kLease, 102.0));
  EXPECT_EQ(again.attempt, 2);
  EXPECT_EQ(again.max_attempts, 2);
}

TEST_F(DbSettleStore, AGroupStoredBeforeKeepsItsBedAndAJobNeedsItsGroup) {
  submit(1);
  const ClaimedSettle s = settle_of(claim_work(c(), worker("w1"), kLease, 100.0));
  ASSERT_TRUE(complete_settle(c(), s.id, s.attempt, "w1", bed_of("BED"), 101.0));
  // Another sweep of the same group starts from the stored bed at once.
  std::vector<NewJob> jobs = testing::make_jobs(1, 10);
  jobs[0].settle_group = kGroupA;
  insert_sweep(c(), make_sweep("t"), jobs, 102.0, std::nullopt, {{kGroupA, testing::scene_json(30.0)}});
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM settles"), 1);
  EXPECT_EQ(job_of(claim_work(c(), worker("w1"), kLease, 103.0)).bed->text, "BED");
  // A job naming a group that is not given is refused before anything is written.
  std::vector<NewJob> orphan = testing::make_jobs(1, 20);
  orphan[0].settle_group = kGroupB;
  EXPECT_THROW(insert_sweep(c(), make_sweep("u"), orphan, 104.0), std::invalid_argument);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM sweeps WHERE name = 'u'"), 0);
}

}  // namespace
}  // namespace sievebench::db
