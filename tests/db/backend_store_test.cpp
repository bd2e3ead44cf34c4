#include "db/backend_store.h"

#include <gtest/gtest.h>

#include "db/job_queue.h"
#include "db/sweep_store.h"
#include "tests/db/temp_db.h"

namespace sievebench::db {
namespace {

using testing::make_jobs;
using testing::make_sweep;
using testing::scalar;
using testing::TempDb;

constexpr double kLease = 60.0;

WorkerInfo slurm_worker(const std::string& id) {
  WorkerInfo w;
  w.worker_id = id;
  w.backend = "slurm";
  return w;
}

class DbBackendStore : public ::testing::Test {
 protected:
  void SetUp() override {
    c_ = std::make_unique<Connection>(db_.open_migrated());
    insert_sweep(*c_, make_sweep("s"), make_jobs(3), 100.0);
  }
  Connection& c() { return *c_; }
  TempDb db_;
  std::unique_ptr<Connection> c_;
};

TEST_F(DbBackendStore, ExternalIdIsFencedByTheLease) {
  const auto job = claim_next(c(), slurm_worker("slurm:b1"), kLease, 100.0);
  ASSERT_TRUE(job);
  EXPECT_FALSE(set_external_id(c(), job->id, job->attempt, "slurm:other", "7_0"));
  EXPECT_FALSE(set_external_id(c(), job->id, job->attempt + 1, "slurm:b1", "7_0"));
  EXPECT_TRUE(set_external_id(c(), job->id, job->attempt, "slurm:b1", "7_0"));
  const auto open = open_attempts(c(), "slurm");
  ASSERT_EQ(open.size(), 1u);
  EXPECT_EQ(open[0].job, job->id);
  EXPECT_EQ(open[0].attempt, job->attempt);
  EXPECT_EQ(open[0].worker_id, "slurm:b1");
  EXPECT_EQ(open[0].external_id, std::optional<std::string>("7_0"));
  EXPECT_DOUBLE_EQ(open[0].started_at, 100.0);
  EXPECT_EQ(open[0].heartbeat_at, std::optional<double>(100.0));
  ASSERT_EQ(renew_leases(c(), "slurm:b1", kLease, 130.0), 1);
  EXPECT_EQ(open_attempts(c(), "slurm")[0].heartbeat_at, std::optional<double>(130.0));
  // A cancelled job's attempt is closed: no longer open, and its id can no longer be changed.
  CancelFilter f;
  f.ids = {job->id};
  ASSERT_EQ(cancel(c(), f, 101.0), 1);
  EXPECT_TRUE(open_attempts(c(), "slurm").empty());
  EXPECT_FALSE(set_external_id(c(), job->id, job->attempt, "slurm:b1", "8_0"));
  EXPECT_EQ(testing::scalar_text(c(), "SELECT external_id FROM attempts"), "7_0");
}

TEST_F(DbBackendStore, RenewLeasesTouchesOnlyThatWorkersRunningJobs) {
  const auto a = claim_next(c(), slurm_worker("slurm:b1"), kLease, 100.0);
  const auto b = claim_next(c(), slurm_worker("slurm:b1"), kLease, 100.0);
  const auto other = claim_next(c(), slurm_worker("slurm:b2"), kLease, 100.0);
  ASSERT_TRUE(a && b && other);
  EXPECT_EQ(renew_leases(c(), "slurm:b1", kLease, 150.0), 2);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM jobs WHERE leased_until = 210.0"), 2);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM jobs WHERE leased_until = 160.0"), 1);
  // The renewed leases survive a reap at 200 s; the other one expires.
  const auto reaped = reap_expired(c(), 200.0);
  ASSERT_EQ(reaped.size(), 1u);
  EXPECT_EQ(reaped[0].id, other->id);
  EXPECT_EQ(renew_leases(c(), "slurm:b2", kLease, 201.0), 0);
  EXPECT_EQ(open_attempts(c(), "slurm").size(), 2u);
  EXPECT_TRUE(open_attempts(c(), "local").empty());
}

}  // namespace
}  // namespace sievebench::db
