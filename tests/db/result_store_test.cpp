#include "db/result_store.h"

#include <gtest/gtest.h>

#include "db/fit_store.h"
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

class DbResultStore : public ::testing::Test {
 protected:
  void SetUp() override {
    c_ = std::make_unique<Connection>(db_.open_migrated());
    sweep_ = insert_sweep(c(), make_sweep("s"), make_jobs(2), 1.0).sweep_id;
    job_ = *claim_next(c(), worker("w"), 60.0, 2.0);
  }
  Connection& c() { return *c_; }
  std::int64_t rows(const char* table) { return scalar(c(), std::string("SELECT count(*) FROM ") + table); }
  TempDb db_;
  std::unique_ptr<Connection> c_;
  SweepId sweep_;
  ClaimedJob job_;
};

TEST_F(DbResultStore, CompleteStoresEverything) {
  RunRecord r = make_run(5, 3);
  r.passages[1].deck_contacts = 4;
  r.instability_cause = "none";
  r.diagnostics_json = R"({"note":"x"})";
  const auto id = complete(c(), job_.id, job_.attempt, "w", r, 3.0);
  ASSERT_TRUE(id);
  EXPECT_EQ(rows("runs"), 1);
  EXPECT_EQ(rows("size_classes"), 2);
  EXPECT_EQ(rows("residual_samples"), 5 * 2);
  EXPECT_EQ(rows("run_energy"), 5);
  EXPECT_EQ(rows("passage_events"), 3);
  EXPECT_EQ(scalar(c(), "SELECT deck_contacts FROM passage_events WHERE particle_id = 1"), 4);
  EXPECT_EQ(scalar(c(), "SELECT n_particles FROM runs"), 110);
  EXPECT_EQ(scalar(c(), "SELECT attempt FROM runs"), 1);
  EXPECT_EQ(testing::scalar_text(c(), "SELECT case_key FROM runs"), job_.case_key);
  EXPECT_EQ(run_for_job(c(), job_.id), id);
  const auto d = job_detail(c(), job_.id);
  EXPECT_EQ(d->job.state, JobState::done);
  EXPECT_EQ(d->job.progress, 1.0);
  EXPECT_EQ(d->job.finished_at, 3.0);
  EXPECT_EQ(d->attempts[0].outcome, AttemptOutcome::done);
  ASSERT_TRUE(d->run);
  EXPECT_EQ(d->run->id, *id);
  EXPECT_EQ(d->run->n_steps, 1000);
}

TEST_F(DbResultStore, FenceFailureStoresNothing) {
  EXPECT_FALSE(complete(c(), job_.id, job_.attempt, "intruder", make_run(), 3.0).has_value());
  EXPECT_FALSE(complete(c(), job_.id, job_.attempt + 1, "w", make_run(), 3.0).has_value());
  for (const char* t : {"runs", "size_classes", "residual_samples", "run_energy", "passage_events"}) {
    EXPECT_EQ(rows(t), 0) << t;
  }
  EXPECT_EQ(job_detail(c(), job_.id)->job.state, JobState::running);
  EXPECT_EQ(job_detail(c(), job_.id)->attempts[0].outcome, AttemptOutcome::running);
}

// A constraint violation after the fence (a particle passing twice) rolls back the fence update
// and every row already inserted: the job is still running under its lease.
TEST_F(DbResultStore, FailureMidwayRollsBackTheWholeCompletion) {
  RunRecord r = make_run(5, 3);
  r.passages[2].particle_id = r.passages[0].particle_id;
  EXPECT_THROW(complete(c(), job_.id, job_.attempt, "w", r, 3.0), DbError);
  for (const char* t : {"runs", "size_classes", "residual_samples", "run_energy", "passage_events"}) {
    EXPECT_EQ(rows(t), 0) << t;
  }
  EXPECT_EQ(job_detail(c(), job_.id)->job.state, JobState::running);
  EXPECT_FALSE(c().in_transaction());
  EXPECT_TRUE(complete(c(), job_.id, job_.attempt, "w", make_run(), 4.0).has_value());
}

TEST_F(DbResultStore, InconsistentRecordIsRejectedBeforeWriting) {
  RunRecord r = make_run();
  r.samples[2].mass_kg.pop_back();
  EXPECT_THROW(complete(c(), job_.id, job_.attempt, "w", r, 3.0), std::invalid_argument);
  r = make_run();
  r.passages[0].size_class = 2;
  EXPECT_THROW(complete(c(), job_.id, job_.attempt, "w", r, 3.0), std::invalid_argument);
  r = make_run();
  r.classes.clear();
  EXPECT_THROW(complete(c(), job_.id, job_.attempt, "w", r, 3.0), std::invalid_argument);
  EXPECT_EQ(job_detail(c(), job_.id)->job.state, JobState::running);
}

TEST_F(DbResultStore, ResidualCurvesRoundTrip) {
  const RunRecord r = make_run(7, 0);
  const RunId id = *complete(c(), job_.id, job_.attempt, "w", r, 3.0);
  const auto curves = load_residual_curves(c(), id);
  ASSERT_EQ(curves.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(curves[k].size_class, static_cast<int>(k));
    EXPECT_EQ(curves[k].name, r.classes[k].name);
    EXPECT_EQ(curves[k].initial_count, r.classes[k].initial_count);
    EXPECT_EQ(curves[k].initial_mass_kg, r.classes[k].initial_mass_kg);
    ASSERT_EQ(curves[k].t_s.size(), 7u);
    for (std::size_t i = 0; i < 7; ++i) {
      EXPECT_EQ(curves[k].t_s[i], r.samples[i].t_s);  // REAL storage is exact for doubles
      EXPECT_EQ(curves[k].mass_kg[i], r.samples[i].mass_kg[k]);
      EXPECT_EQ(curves[k].count[i], r.samples[i].count[k]);
    }
  }
  EXPECT_TRUE(load_residual_curves(c(), RunId{999}).empty());
}

TEST_F(DbResultStore, RunsMissingFits) {
  const RunId run = *complete(c(), job_.id, job_.attempt, "w", make_run(), 3.0);
  EXPECT_EQ(runs_missing_fits(c()), std::vector<RunId>{run});  // sweep asks for first_order + weibull
  FitRecord f;
  f.run_id = run;
  f.model = "first_order";
  f.status = "converged";
  upsert_fit(c(), f);
  EXPECT_EQ(runs_missing_fits(c(), sweep_), std::vector<RunId>{run});  // weibull still missing
  EXPECT_TRUE(runs_missing_fits(c(), sweep_, {"first_order"}).empty());
  f.model = "weibull";
  upsert_fit(c(), f);
  EXPECT_TRUE(runs_missing_fits(c()).empty());
  EXPECT_EQ(runs_missing_fits(c(), std::nullopt, {"first_order", "two_stage \"quoted\""}), std::vector<RunId>{run});
}

TEST_F(DbResultStore, ExportRowsCarryRunAndClassContext) {
  const RunId run = *complete(c(), job_.id, job_.attempt, "w", make_run(4, 0), 3.0);
  std::vector<ResidualExportRow> out;
  for_each_residual_row(c(), sweep_, [&](const ResidualExportRow& r) { out.push_back(r); });
  ASSERT_EQ(out.size(), 8u);
  EXPECT_EQ(out[0].run_id, run);
  EXPECT_EQ(out[0].sweep_name, "s");
  EXPECT_EQ(out[0].class_name, "fines");
  EXPECT_EQ(out[3].t_s, 0.03);
  // sample 3 of 4: remaining mass fraction 1 - 3/4 (make_run), computed in SQL by division.
  EXPECT_NEAR(*out[3].remaining_fraction, 0.25, 1e-12);
  EXPECT_EQ(out[4].class_name, "coarse");
  int n_other = 0;
  for_each_residual_row(c(), SweepId{sweep_.value + 1}, [&](const ResidualExportRow&) { ++n_other; });
  EXPECT_EQ(n_other, 0);
}

}  // namespace
}  // namespace sievebench::db
