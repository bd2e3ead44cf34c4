#include "db/fit_store.h"

#include <gtest/gtest.h>

#include "db/job_queue.h"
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

FitRecord fit_of(RunId run, int scope, const std::string& model, double k) {
  FitRecord f;
  f.run_id = run;
  f.scope = scope;
  f.model = model;
  f.status = "converged";
  f.params_json = R"({"k_per_s":)" + std::to_string(k) + "}";
  f.std_errors_json = R"({"k_per_s":0.01})";
  f.se_method = "jacobian";
  f.n_points = 100;
  f.rmse = 0.002;
  f.r2 = 0.999;
  f.iterations = 12;
  f.fitted_at = 10.0;
  return f;
}

class DbFitStore : public ::testing::Test {
 protected:
  void SetUp() override {
    c_ = std::make_unique<Connection>(db_.open_migrated());
    sweep_ = insert_sweep(c(), make_sweep("s"), make_jobs(1), 1.0).sweep_id;
    const auto j = claim_next(c(), worker("w"), 60.0, 2.0);
    run_ = *complete(c(), j->id, j->attempt, "w", make_run(), 3.0);
  }
  Connection& c() { return *c_; }
  TempDb db_;
  std::unique_ptr<Connection> c_;
  SweepId sweep_;
  RunId run_;
};

TEST_F(DbFitStore, UpsertInsertsThenReplacesKeepingTheId) {
  const FitId a = upsert_fit(c(), fit_of(run_, kScopeAllUndersize, "first_order", 1.0));
  const FitId b = upsert_fit(c(), fit_of(run_, 0, "first_order", 2.0));
  EXPECT_NE(a, b);
  FitRecord refit = fit_of(run_, kScopeAllUndersize, "first_order", 3.0);
  refit.status = "max_iterations";
  refit.rmse.reset();
  EXPECT_EQ(upsert_fit(c(), refit), a);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM fits"), 2);
  const auto all = list_fits(c(), {});
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].scope, -1);
  EXPECT_EQ(all[0].status, "max_iterations");
  EXPECT_EQ(all[0].params_json, R"({"k_per_s":3.000000})");
  EXPECT_FALSE(all[0].rmse.has_value());
  EXPECT_EQ(all[0].r2, 0.999);
  EXPECT_EQ(all[1].scope, 0);
}

// Interval fits live in interval_fits: the same (run, index, model) as a class fit is another row,
// list_fits and v_fits see only the class fits, and an interval upsert replaces keeping its id.
TEST_F(DbFitStore, IntervalFitsNeverCollideWithClassFits) {
  const FitId cls = upsert_fit(c(), fit_of(run_, 0, "first_order", 1.0));
  const FitId iv0 = upsert_interval_fit(c(), fit_of(run_, 0, "first_order", 2.0));
  const FitId joint = upsert_interval_fit(c(), fit_of(run_, kIntervalJoint, "gaudin_trials", 4.0));
  EXPECT_NE(iv0, joint);
  EXPECT_EQ(upsert_interval_fit(c(), fit_of(run_, 0, "first_order", 3.0)), iv0);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM fits"), 1);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM v_fits"), 1);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM interval_fits"), 2);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM v_interval_fits"), 2);
  const auto classes = list_fits(c(), {});
  ASSERT_EQ(classes.size(), 1u);
  EXPECT_EQ(classes[0].id, cls);
  EXPECT_EQ(classes[0].params_json, R"({"k_per_s":1.000000})");
  const auto intervals = list_interval_fits(c(), {});
  ASSERT_EQ(intervals.size(), 2u);  // ordered by run, interval, model
  EXPECT_EQ(intervals[0].scope, kIntervalJoint);
  EXPECT_EQ(intervals[0].model, "gaudin_trials");
  EXPECT_EQ(intervals[1].scope, 0);
  EXPECT_EQ(intervals[1].params_json, R"({"k_per_s":3.000000})");
  FitFilter by_model;
  by_model.model = "gaudin_trials";
  EXPECT_EQ(list_interval_fits(c(), by_model).size(), 1u);
  FitFilter other_run;
  other_run.run_id = RunId{run_.value + 1};
  EXPECT_TRUE(list_interval_fits(c(), other_run).empty());
  EXPECT_THROW(upsert_interval_fit(c(), fit_of(RunId{run_.value + 1}, 0, "first_order", 1.0)), DbError);
  EXPECT_THROW(upsert_interval_fit(c(), fit_of(run_, -2, "first_order", 1.0)), DbError);
}

TEST_F(DbFitStore, ListFiltersByRunSweepAndModel) {
  upsert_fit(c(), fit_of(run_, -1, "first_order", 1.0));
  upsert_fit(c(), fit_of(run_, -1, "weibull", 1.0));
  FitFilter f;
  f.model = "weibull";
  EXPECT_EQ(list_fits(c(), f).size(), 1u);
  f = {};
  f.sweep = sweep_;
  EXPECT_EQ(list_fits(c(), f).size(), 2u);
  f.sweep = SweepId{sweep_.value + 1};
  EXPECT_TRUE(list_fits(c(), f).empty());
  f = {};
  f.run_id = run_;
  EXPECT_EQ(list_fits(c(), f).size(), 2u);
}

TEST_F(DbFitStore, RejectsUnknownRunAndBadJson) {
  EXPECT_THROW(upsert_fit(c(), fit_of(RunId{999}, -1, "first_order", 1.0)), DbError);
  FitRecord bad = fit_of(run_, -1, "first_order", 1.0);
  bad.params_json = "{";
  EXPECT_THROW(upsert_fit(c(), bad), DbError);
  bad = fit_of(run_, -2, "first_order", 1.0);
  EXPECT_THROW(upsert_fit(c(), bad), DbError);  // scope >= -1
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM fits"), 0);
}

}  // namespace
}  // namespace sievebench::db
