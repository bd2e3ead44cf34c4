#include "db/result_store.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <optional>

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
  EXPECT_EQ(d->run->resolution_json, "");  // diagnostics without an automatic resolution
}

// The job detail carries diagnostics_json.resolution of an automatically resolved run as JSON text
// (what `sievebench show` prints).
TEST_F(DbResultStore, JobDetailCarriesTheAutomaticResolution) {
  RunRecord r = make_run(5, 3);
  r.diagnostics_json = R"({"resolution":{"mode":"auto","source":"pilot","setting":{"/run/x":2}},"other":1})";
  ASSERT_TRUE(complete(c(), job_.id, job_.attempt, "w", r, 3.0));
  const auto d = job_detail(c(), job_.id);
  ASSERT_TRUE(d && d->run);
  EXPECT_EQ(d->run->resolution_json, R"({"mode":"auto","source":"pilot","setting":{"/run/x":2}})");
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

// 3 classes x 301 samples (903 residual rows: batches of 256 x 3, 128, 8, 4, 2, 1), 600 passages.
// Samples are given out of time order and passages in a scrambled particle order, as the store
// reorders both into primary-key order before inserting.
RunRecord large_run() {
  RunRecord r;
  r.solver_version = "0.1.0";
  r.git_hash = "abc123";
  r.classes = {{"fines", 0.003, 3.5e-5, 400, 0.014}, {"near", 0.0045, 1.2e-4, 200, 0.024},
               {"over", 0.007, 4.5e-4, 100, 0.045}};
  for (int j = 0; j <= 300; ++j) {
    const int i = (j * 11) % 301;  // a permutation of 0..300 (gcd(11, 301) = 1)
    SampleRecord s;
    s.t_s = 0.01 * i;
    s.mass_kg = {0.014 - 3.5e-5 * i, 0.024 - 1.2e-5 * i, 0.045};
    s.count = {400 - i, 200 - i / 10, 100};
    s.kinetic_energy_j = 1e-3 * (i + 1);
    r.samples.push_back(s);
  }
  for (int p = 0; p < 600; ++p) {
    const int id = (p * 277) % 600;  // a permutation of 0..599 (gcd(277, 600) = 1)
    r.passages.push_back({id, id % 2, 0.005 * p, p % 3 == 0 ? std::nullopt : std::optional<int>(p % 5)});
  }
  return r;
}

void expect_stored_exactly(Connection& c, RunId id, const RunRecord& r) {
  const auto curves = load_residual_curves(c, id);
  ASSERT_EQ(curves.size(), r.classes.size());
  std::vector<const SampleRecord*> by_time;
  for (const auto& s : r.samples) by_time.push_back(&s);
  std::sort(by_time.begin(), by_time.end(), [](auto* a, auto* b) { return a->t_s < b->t_s; });
  for (std::size_t k = 0; k < curves.size(); ++k) {
    EXPECT_EQ(curves[k].name, r.classes[k].name);
    ASSERT_EQ(curves[k].t_s.size(), r.samples.size());
    for (std::size_t i = 0; i < by_time.size(); ++i) {
      EXPECT_EQ(curves[k].t_s[i], by_time[i]->t_s);  // REAL storage is exact for doubles
      EXPECT_EQ(curves[k].mass_kg[i], by_time[i]->mass_kg[k]);
      EXPECT_EQ(curves[k].count[i], by_time[i]->count[k]);
    }
  }
  Statement e = c.prepare("SELECT t_s, kinetic_energy_j FROM run_energy WHERE run_id = ?1 ORDER BY t_s");
  e.bind(1, id.value);
  for (const SampleRecord* s : by_time) {
    ASSERT_TRUE(e.step());
    EXPECT_EQ(e.column_double(0), s->t_s);
    EXPECT_EQ(e.column_double(1), s->kinetic_energy_j);
  }
  EXPECT_FALSE(e.step());
  std::vector<const PassageRecord*> by_id;
  for (const auto& p : r.passages) by_id.push_back(&p);
  std::sort(by_id.begin(), by_id.end(), [](auto* a, auto* b) { return a->particle_id < b->particle_id; });
  Statement p = c.prepare(
      "SELECT particle_id, size_class, t_s, deck_contacts FROM passage_events WHERE run_id = ?1 ORDER BY particle_id");
  p.bind(1, id.value);
  for (const PassageRecord* q : by_id) {
    ASSERT_TRUE(p.step());
    EXPECT_EQ(p.column_int(0), q->particle_id);
    EXPECT_EQ(p.column_int(1), q->size_class);
    EXPECT_EQ(p.column_double(2), q->t_s);
    EXPECT_EQ(p.is_null(3) ? std::nullopt : std::optional<int>(p.column_int(3)), q->deck_contacts);
  }
  EXPECT_FALSE(p.step());
}

TEST_F(DbResultStore, LargeRecordRoundTripsAcrossBatchBoundaries) {
  const RunRecord r = large_run();
  const RunId id = *complete(c(), job_.id, job_.attempt, "w", r, 3.0);
  EXPECT_EQ(rows("residual_samples"), 903);
  EXPECT_EQ(rows("run_energy"), 301);
  EXPECT_EQ(rows("passage_events"), 600);
  expect_stored_exactly(c(), id, r);
}

// A build with a small SQLITE_MAX_VARIABLE_NUMBER gets smaller batches, same rows. Limit 29 (the
// runs insert needs 28): rows of 4 values go 4 per statement (1 + 4 * 4 = 17 <= 29 < 1 + 8 * 4),
// energy rows (2 values) 8, size classes (6 values) 4.
TEST_F(DbResultStore, SmallVariableLimitGivesSmallerBatchesSameRows) {
  ASSERT_EQ(c().set_max_variables(29), 29);
  const RunRecord r = large_run();
  const RunId id = *complete(c(), job_.id, job_.attempt, "w", r, 3.0);
  EXPECT_EQ(rows("residual_samples"), 903);
  EXPECT_EQ(rows("passage_events"), 600);
  expect_stored_exactly(c(), id, r);
}

// The violation sits in the last batch of the last table (two passages of particle 599), after
// every other row of the run was inserted: the whole completion is rolled back.
TEST_F(DbResultStore, ViolationInALateBatchRollsBackEverything) {
  RunRecord r = large_run();
  r.passages.push_back(r.passages.front());
  r.passages.back().particle_id = 599;
  EXPECT_THROW(complete(c(), job_.id, job_.attempt, "w", r, 3.0), DbError);
  for (const char* t : {"runs", "size_classes", "residual_samples", "run_energy", "passage_events"}) {
    EXPECT_EQ(rows(t), 0) << t;
  }
  EXPECT_EQ(job_detail(c(), job_.id)->job.state, JobState::running);
  EXPECT_FALSE(c().in_transaction());
}

// A second completion of the same job (a rerun) replaces the first run's rows, batches included.
TEST_F(DbResultStore, RerunReplacesTheLargeRun) {
  const RunId first = *complete(c(), job_.id, job_.attempt, "w", large_run(), 3.0);
  RequeueFilter f;
  f.states = {JobState::done};
  ASSERT_EQ(requeue(c(), f, 4.0), 1);
  const auto again = claim_next(c(), worker("w"), 60.0, 5.0);
  ASSERT_TRUE(again);
  ASSERT_EQ(again->id, job_.id);
  const RunRecord small = make_run(3, 1);
  const RunId second = *complete(c(), again->id, again->attempt, "w", small, 6.0);
  EXPECT_NE(second, first);
  EXPECT_EQ(rows("runs"), 1);
  EXPECT_EQ(rows("residual_samples"), 3 * 2);
  EXPECT_EQ(rows("passage_events"), 1);
  expect_stored_exactly(c(), second, small);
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


// ---- sieve intervals -------------------------------------------------------------------------

// 2 classes x 3 sieve intervals, 300 samples out of time order (1800 interval rows: several
// batches), interval masses of arbitrary bit patterns in (0, 1e-2) kg; each class's mass and count
// is the sum of its intervals' (masses summed in interval order, as the store checks them).
RunRecord interval_run(std::uint64_t seed = 7) {
  RunRecord r;
  r.solver_version = "0.1.0";
  r.git_hash = "abc123";
  r.classes = {{"fines", 0.003, 3.5e-5, 0, 0.0}, {"coarse", 0.007, 4.5e-4, 0, 0.0}};
  const std::vector<double> edges{0.002, 0.003, 0.004, 0.008};
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j) r.intervals.push_back({k, edges[j], edges[j + 1], 0, 0.0});
  std::uint64_t x = seed;
  auto next = [&] {  // SplitMix64
    x += 0x9e3779b97f4a7c15ull;
    std::uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  for (int n = 0; n < 300; ++n) {
    const int i = (n * 7) % 300;  // a permutation of 0..299 (gcd(7, 300) = 1)
    SampleRecord s;
    s.t_s = 0.01 * i;
    s.mass_kg.assign(2, 0.0);
    s.count.assign(2, 0);
    for (std::size_t j = 0; j < r.intervals.size(); ++j) {
      const double m = 1e-2 * static_cast<double>(next() >> 11) * 0x1.0p-53;  // 53 random mantissa bits
      const int cnt = static_cast<int>(next() % 50);
      s.interval_mass_kg.push_back(m);
      s.interval_count.push_back(cnt);
      s.mass_kg[static_cast<std::size_t>(r.intervals[j].size_class)] += m;
      s.count[static_cast<std::size_t>(r.intervals[j].size_class)] += cnt;
    }
    s.kinetic_energy_j = 1e-3 * i;
    r.samples.push_back(s);
  }
  // The initial inventory is the t = 0 sample's.
  const SampleRecord& first = *std::find_if(r.samples.begin(), r.samples.end(), [](auto& s) { return s.t_s == 0.0; });
  for (std::size_t j = 0; j < r.intervals.size(); ++j) {
    r.intervals[j].initial_mass_kg = first.interval_mass_kg[j];
    r.intervals[j].initial_count = first.interval_count[j];
  }
  for (std::size_t k = 0; k < 2; ++k) {
    r.classes[k].initial_mass_kg = first.mass_kg[k];
    r.classes[k].initial_count = first.count[k];
  }
  return r;
}

TEST_F(DbResultStore, IntervalCurvesRoundTripBitwise) {
  const RunRecord r = interval_run();
  const RunId id = *complete(c(), job_.id, job_.attempt, "w", r, 3.0);
  EXPECT_EQ(rows("sieve_intervals"), 6);
  EXPECT_EQ(rows("interval_samples"), 6 * 300);
  std::vector<const SampleRecord*> by_time;
  for (const auto& s : r.samples) by_time.push_back(&s);
  std::sort(by_time.begin(), by_time.end(), [](auto* a, auto* b) { return a->t_s < b->t_s; });
  const std::vector<IntervalCurve> curves = load_interval_curves(c(), id);
  ASSERT_EQ(curves.size(), 6u);
  for (std::size_t j = 0; j < curves.size(); ++j) {
    const IntervalCurve& iv = curves[j];
    EXPECT_EQ(iv.interval, static_cast<int>(j));
    EXPECT_EQ(iv.size_class, r.intervals[j].size_class);
    EXPECT_EQ(iv.class_name, r.classes[static_cast<std::size_t>(iv.size_class)].name);
    EXPECT_EQ(iv.lower_m, r.intervals[j].lower_m);  // REAL storage is exact for doubles
    EXPECT_EQ(iv.upper_m, r.intervals[j].upper_m);
    EXPECT_EQ(iv.initial_count, r.intervals[j].initial_count);
    EXPECT_EQ(iv.initial_mass_kg, r.intervals[j].initial_mass_kg);
    ASSERT_EQ(iv.t_s.size(), by_time.size());
    for (std::size_t i = 0; i < by_time.size(); ++i) {
      EXPECT_EQ(iv.t_s[i], by_time[i]->t_s);
      EXPECT_EQ(iv.mass_kg[i], by_time[i]->interval_mass_kg[j]) << j << " " << i;
      EXPECT_EQ(iv.count[i], by_time[i]->interval_count[j]);
    }
  }
  expect_stored_exactly(c(), id, r);  // the class rows are as without intervals
  // In the stored rows the intervals add up to their class at every sample: counts exactly, masses
  // to the store's 1e-9 relative bound (the sums here run in SQL's order, not the record's).
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM residual_samples rs WHERE rs.count <> (SELECT sum(s.count) FROM"
                        " interval_samples s JOIN sieve_intervals i ON i.run_id = s.run_id AND i.interval = s.interval"
                        " WHERE s.run_id = rs.run_id AND i.size_class = rs.size_class AND s.t_s = rs.t_s)"),
            0);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM residual_samples rs WHERE abs(rs.mass_kg - (SELECT sum(s.mass_kg) FROM"
                        " interval_samples s JOIN sieve_intervals i ON i.run_id = s.run_id AND i.interval = s.interval"
                        " WHERE s.run_id = rs.run_id AND i.size_class = rs.size_class AND s.t_s = rs.t_s))"
                        " > 1e-9 * rs.mass_kg"),
            0);
  EXPECT_EQ(scalar(c(), "SELECT count(*) FROM v_interval_residuals WHERE class_name = 'coarse'"), 3 * 300);
  EXPECT_TRUE(load_interval_curves(c(), RunId{999}).empty());
}

TEST_F(DbResultStore, RunWithoutIntervalsStoresNone) {
  const RunId id = *complete(c(), job_.id, job_.attempt, "w", make_run(), 3.0);
  EXPECT_EQ(rows("sieve_intervals"), 0);
  EXPECT_EQ(rows("interval_samples"), 0);
  EXPECT_TRUE(load_interval_curves(c(), id).empty());
}

// Records whose intervals do not add up to their classes, or do not fit them, are refused before
// anything is written. The mass bound is 1e-9 relative: a rounding-sized difference (1e-13) passes,
// a misassigned particle's worth (1e-6 of the class) does not.
TEST_F(DbResultStore, IntervalsThatDoNotAddUpAreRejected) {
  const std::vector<std::pair<const char*, std::function<void(RunRecord&)>>> cases{
      {"count", [](RunRecord& r) { r.samples[5].interval_count[1] += 1; }},
      {"mass", [](RunRecord& r) { r.samples[5].interval_mass_kg[4] += 1e-6 * r.samples[5].mass_kg[1]; }},
      {"missing values", [](RunRecord& r) { r.samples[3].interval_mass_kg.pop_back(); }},
      {"load count", [](RunRecord& r) { r.intervals[2].initial_count += 1; }},
      {"load mass", [](RunRecord& r) { r.intervals[4].initial_mass_kg += 1e-6 * r.classes[1].initial_mass_kg; }},
      {"class out of range", [](RunRecord& r) { r.intervals[5].size_class = 2; }},
      {"bounds", [](RunRecord& r) { r.intervals[1].upper_m = r.intervals[1].lower_m; }},
      {"class without interval",
       [](RunRecord& r) {
         r.intervals.resize(3);
         for (auto& s : r.samples) {
           s.interval_mass_kg.resize(3);
           s.interval_count.resize(3);
         }
       }},
      {"values without intervals", [](RunRecord& r) { r.intervals.clear(); }},
  };
  for (const auto& [what, spoil] : cases) {
    RunRecord r = interval_run();
    spoil(r);
    EXPECT_THROW(validate_run_record(r), std::invalid_argument) << what;
    EXPECT_THROW(complete(c(), job_.id, job_.attempt, "w", r, 3.0), std::invalid_argument) << what;
  }
  for (const char* t : {"runs", "size_classes", "sieve_intervals", "interval_samples"}) EXPECT_EQ(rows(t), 0) << t;
  RunRecord r = interval_run();
  r.samples[5].interval_mass_kg[4] += 1e-13 * r.samples[5].mass_kg[1];
  EXPECT_NO_THROW(validate_run_record(r));
  EXPECT_TRUE(complete(c(), job_.id, job_.attempt, "w", r, 3.0).has_value());
}

// A rerun replaces the intervals with the run (ON DELETE CASCADE through size_classes).
TEST_F(DbResultStore, RerunReplacesTheIntervals) {
  ASSERT_TRUE(complete(c(), job_.id, job_.attempt, "w", interval_run(), 3.0));
  RequeueFilter f;
  f.states = {JobState::done};
  ASSERT_EQ(requeue(c(), f, 4.0), 1);
  const auto again = claim_next(c(), worker("w"), 60.0, 5.0);
  ASSERT_TRUE(again);
  const RunId second = *complete(c(), again->id, again->attempt, "w", make_run(3, 1), 6.0);
  EXPECT_EQ(rows("sieve_intervals"), 0);
  EXPECT_EQ(rows("interval_samples"), 0);
  EXPECT_TRUE(load_interval_curves(c(), second).empty());
}

}  // namespace
}  // namespace sievebench::db
