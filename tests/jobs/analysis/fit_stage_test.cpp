#include "jobs/analysis/fit_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/result_store.h"
#include "fitting/model_registry.h"
#include "jobs/io/canonical.h"
#include "jobs/io/clock.h"
#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"
#include "jobs/execution/worker.h"
#include "tests/jobs/analysis/fit_test_data.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;
using testing::StoredJob;
using testing::SyntheticClass;

constexpr double kApertureM = 0.005;

// fines (d = 3 mm) and near-size (4.5 mm) pass a 5 mm aperture with first-order kinetics
// k = 1.0 and 0.3 1/s; the 8 mm class cannot pass and stays complete.
db::RunRecord three_class_run(unsigned seed = 7) {
  return testing::synthetic_run({{"fines", 0.003, 0.02, [](double t) { return std::exp(-1.0 * t); }},
                                 {"near", 0.0045, 0.03, [](double t) { return std::exp(-0.3 * t); }},
                                 {"coarse", 0.008, 0.05, [](double) { return 1.0; }}},
                                10.0, 201, 0.002, seed);
}

class FitStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fitting::silence_logging();
    c_.emplace(db_.open_migrated());
  }
  db::Connection& c() { return *c_; }
  db::testing::TempDb db_;
  std::optional<db::Connection> c_;
};

std::map<std::pair<int, std::string>, db::FitRecord> by_scope_model(const std::vector<db::FitRecord>& v) {
  std::map<std::pair<int, std::string>, db::FitRecord> out;
  for (const auto& f : v) out[{f.scope, f.model}] = f;
  return out;
}

TEST_F(FitStageTest, FitsEachPassingClassAndTheWholeUndersizeWithTheSweepModels) {
  const auto runs = testing::store_sweep(c(), "s", R"(["first_order","weibull"])",
                                         {StoredJob{testing::scene_with_deck(kApertureM, 0.001), "{}", three_class_run()}});
  const RunFitReport rep = fit_run(c(), runs[0]);
  // 2 passing classes + whole undersize = 3 scopes x 2 models; the 8 mm class is not fitted.
  EXPECT_EQ(rep.n_written, 6);
  EXPECT_EQ(rep.n_skipped, 0);
  EXPECT_GT(rep.wall_time_s, 0.0);
  const auto fits = by_scope_model(db::list_fits(c()));
  ASSERT_EQ(fits.size(), 6u);
  for (int scope : {0, 1, db::kScopeAllUndersize}) {
    for (const char* m : {"first_order", "weibull"}) EXPECT_EQ(fits.count({scope, m}), 1u) << scope << " " << m;
  }
  EXPECT_EQ(fits.count({2, "first_order"}), 0u);

  // First-order data with 0.2 % noise, 201 samples over 10 s: the Wald SE of k is
  // sigma / sqrt(sum (t e^{-kt})^2) ~ 0.002 / sqrt(0.25 / 0.05) ~ 9e-4 1/s for k = 1; a 1 % band is
  // > 10 SE wide yet excludes any systematic error of the stage (wrong class, W0 or time base).
  const db::FitRecord& f0 = fits.at({0, "first_order"});
  EXPECT_EQ(f0.status, "ok");
  const json p0 = json::parse(f0.params_json), se0 = json::parse(f0.std_errors_json);
  EXPECT_NEAR(p0.at("k_per_s").get<double>(), 1.0, 0.01);
  EXPECT_GT(se0.at("k_per_s").get<double>(), 3e-4);  // the SE estimate within a factor 3 of 9e-4
  EXPECT_LT(se0.at("k_per_s").get<double>(), 3e-3);
  EXPECT_EQ(f0.se_method, "ols_wald");
  EXPECT_EQ(f0.n_points, 201);
  ASSERT_TRUE(f0.rmse.has_value());
  EXPECT_NEAR(*f0.rmse, 0.002, 0.0006);  // RMSE ~ the noise level (SE of an RMSE over 201 points ~5 %)

  const db::FitRecord& f1 = fits.at({1, "first_order"});
  // k = 0.3: SE ~ 0.002 / sqrt(int t^2 e^{-0.6 t} dt / 0.05) ~ 2e-4; band 1 % of k.
  EXPECT_NEAR(json::parse(f1.params_json).at("k_per_s").get<double>(), 0.3, 0.003);

  // The whole undersize (40 % k = 1, 60 % k = 0.3 by mass) is not first order: Weibull fits better.
  EXPECT_LT(*fits.at({-1, "weibull"}).aicc, *fits.at({-1, "first_order"}).aicc);
  const json extra = json::parse(fits.at({-1, "weibull"}).extra_json);
  EXPECT_EQ(extra.at("curve_label"), "undersize");
  EXPECT_FALSE(extra.at("joint").get<bool>());
}

// ---- sieve intervals -------------------------------------------------------------------------

// fines (reference 3 mm) spread over three intervals that pass a 5 mm aperture with first-order
// kinetics k = 2, 1 and 0.5 1/s, and two empty intervals at and above the aperture; coarse (8 mm)
// only in the top interval (cannot pass). Noise-free.
db::RunRecord interval_run() {
  auto first_order = [](double k) { return [k](double t) { return std::exp(-k * t); }; };
  const std::vector<double> e{0.002, 0.003, 0.004, 0.005, 0.006, 0.009};
  std::vector<testing::SyntheticInterval> iv;
  const std::vector<double> fines_mass{0.01, 0.02, 0.015, 0.0, 0.0};
  const std::vector<double> fines_k{2.0, 1.0, 0.5, 0.0, 0.0};
  for (int j = 0; j < 5; ++j) iv.push_back({0, e[j], e[j + 1], fines_mass[j], first_order(fines_k[j])});
  for (int j = 0; j < 5; ++j) iv.push_back({1, e[j], e[j + 1], j == 4 ? 0.05 : 0.0, [](double) { return 1.0; }});
  return testing::synthetic_interval_run({{"fines", 0.003}, {"coarse", 0.008}}, iv, 6.0, 121);
}

double param(const db::FitRecord& f, const char* name) { return json::parse(f.params_json).at(name).get<double>(); }

TEST_F(FitStageTest, FitsEveryIntervalCurveLikeAClassAndLeavesClassFitsUnchanged) {
  const std::string scene = testing::scene_with_deck(kApertureM, 0.001);
  db::RunRecord plain = interval_run();
  plain.intervals.clear();
  for (auto& smp : plain.samples) {
    smp.interval_mass_kg.clear();
    smp.interval_count.clear();
  }
  const auto with = testing::store_sweep(c(), "with", R"(["first_order","weibull"])", {StoredJob{scene, "{}", interval_run()}});
  const auto without = testing::store_sweep(c(), "without", R"(["first_order","weibull"])", {StoredJob{scene, "{}", plain}});
  const RunFitReport rep = fit_run(c(), with[0]);
  fit_run(c(), without[0]);
  // 3 passing intervals x 2 models; the class fits: fines and the undersize x 2 models.
  EXPECT_EQ(rep.n_interval_written, 6);
  EXPECT_EQ(rep.n_written, 4 + 6);
  // The intervals left out are named with their reason, in the report, not as rows.
  EXPECT_NE(rep.note.find("no initial mass: coarse[2-3 mm], coarse[3-4 mm], coarse[4-5 mm]"), std::string::npos)
      << rep.note;
  EXPECT_NE(rep.note.find("at or above the aperture (nothing can pass): fines[5-6 mm], fines[6-9 mm], coarse[5-6 mm], "
                          "coarse[6-9 mm]"),
            std::string::npos)
      << rep.note;

  db::FitFilter fw;
  fw.run_id = with[0];
  const auto ivf = by_scope_model(db::list_interval_fits(c(), fw));
  ASSERT_EQ(ivf.size(), 6u);
  // Exact first-order curves, normalised by each interval's own initial mass: k comes back to the
  // optimiser's tolerance (measured: within 1e-15 relative). A 1e-5 relative band is far outside
  // rounding and far inside what a wrong curve (the neighbours' k differ by a factor 2) or a wrong
  // normalisation (the class's W0 instead of the interval's: R(0) = 0.2-0.4, not first order) gives.
  const std::map<int, double> k_true{{0, 2.0}, {1, 1.0}, {2, 0.5}};
  for (const auto& [j, k] : k_true) {
    const db::FitRecord& f = ivf.at({j, "first_order"});
    EXPECT_EQ(f.status, "ok") << j << ": " << f.message;
    EXPECT_NEAR(param(f, "k_per_s"), k, 1e-5 * k) << j;
    EXPECT_EQ(f.n_points, 121);
    EXPECT_EQ(ivf.count({j, "weibull"}), 1u);
  }
  EXPECT_EQ(json::parse(ivf.at({1, "first_order"}).extra_json).at("curve_label"), "fines[3-4 mm]");

  // Class fits of the run with intervals are those of the same run without them, bit for bit.
  db::FitFilter fo;
  fo.run_id = without[0];
  const auto cw = by_scope_model(db::list_fits(c(), fw));
  const auto co = by_scope_model(db::list_fits(c(), fo));
  ASSERT_EQ(cw.size(), 4u);
  ASSERT_EQ(co.size(), cw.size());
  for (const auto& [key, f] : co) {
    ASSERT_EQ(cw.count(key), 1u);
    EXPECT_EQ(cw.at(key).status, f.status);
    EXPECT_EQ(cw.at(key).params_json, f.params_json);
    EXPECT_EQ(cw.at(key).rmse, f.rmse);
  }
  EXPECT_TRUE(db::list_interval_fits(c(), fo).empty());
}

// A joint model fits all interval curves at once (each at the midpoint of its passing part) under
// db::kIntervalJoint; a second pass writes nothing; interval fits lost in between (a worker killed
// after the class fits) are written again without refitting the classes.
TEST_F(FitStageTest, JointIntervalFitAndIdempotence) {
  const auto runs = testing::store_sweep(c(), "s", R"(["first_order","gaudin_trials"])",
                                         {StoredJob{testing::scene_with_deck(kApertureM, 0.001), "{}", interval_run()}});
  const RunFitReport rep = fit_run(c(), runs[0]);
  EXPECT_EQ(rep.n_interval_written, 3 + 1);
  const auto ivf = by_scope_model(db::list_interval_fits(c()));
  ASSERT_EQ(ivf.count({db::kIntervalJoint, "gaudin_trials"}), 1u);
  EXPECT_TRUE(json::parse(ivf.at({db::kIntervalJoint, "gaudin_trials"}).extra_json).at("joint").get<bool>());
  EXPECT_EQ(ivf.count({0, "gaudin_trials"}), 0u);

  const RunFitReport again = fit_run(c(), runs[0]);
  EXPECT_EQ(again.n_written, 0);
  EXPECT_EQ(again.n_skipped, 2);

  c().exec("DELETE FROM interval_fits");
  const auto class_ids = by_scope_model(db::list_fits(c()));
  const RunFitReport redo = fit_run(c(), runs[0]);
  EXPECT_EQ(redo.n_written, 4);
  EXPECT_EQ(redo.n_interval_written, 4);
  EXPECT_EQ(db::list_interval_fits(c()).size(), 4u);
  for (const auto& [key, f] : by_scope_model(db::list_fits(c()))) EXPECT_EQ(f.fitted_at, class_ids.at(key).fitted_at);
}

TEST_F(FitStageTest, SecondPassWritesNothingAndRefitReplacesRowsKeepingIds) {
  const auto runs = testing::store_sweep(c(), "s", R"(["first_order"])",
                                         {StoredJob{testing::scene_with_deck(kApertureM, 0.001), "{}", three_class_run()}});
  FitStageOptions o;
  EXPECT_EQ(fit_runs(c(), {}, o).size(), 1u);
  const auto before = by_scope_model(db::list_fits(c()));
  ASSERT_EQ(before.size(), 3u);
  EXPECT_TRUE(db::runs_missing_fits(c(), std::nullopt, {"first_order"}).empty());

  EXPECT_TRUE(fit_runs(c(), {}, o).empty());  // nothing missing: no run visited
  const RunFitReport again = fit_run(c(), runs[0], o);
  EXPECT_EQ(again.n_written, 0);
  EXPECT_EQ(again.n_skipped, 1);

  // Corrupt one row; a refit must overwrite it (same id) with the real fit again.
  db::FitRecord bad = before.at({0, "first_order"});
  bad.status = "not_converged";
  bad.rmse = 99.0;
  bad.params_json = R"({"k_per_s": 123})";
  db::upsert_fit(c(), bad);
  o.refit = true;
  const auto reps = fit_runs(c(), {}, o);
  ASSERT_EQ(reps.size(), 1u);
  EXPECT_EQ(reps[0].n_written, 3);
  const auto after = by_scope_model(db::list_fits(c()));
  ASSERT_EQ(after.size(), 3u);
  for (const auto& [key, f] : before) {
    EXPECT_EQ(after.at(key).id, f.id);
    EXPECT_EQ(after.at(key).params_json, f.params_json) << "deterministic fit (seeded starts)";
  }
  EXPECT_EQ(after.at({0, "first_order"}).status, "ok");
}

TEST_F(FitStageTest, FitsOnlyMissingModelsAndRejectsUnknownNamesBeforeWriting) {
  const auto runs = testing::store_sweep(c(), "s", R"(["first_order"])",
                                         {StoredJob{testing::scene_with_deck(kApertureM, 0.001), "{}", three_class_run()}});
  FitStageOptions o;
  o.models = {"first_order"};
  EXPECT_EQ(fit_run(c(), runs[0], o).n_written, 3);
  o.models = {"first_order", "weibull"};
  const RunFitReport rep = fit_run(c(), runs[0], o);
  EXPECT_EQ(rep.n_skipped, 1);
  EXPECT_EQ(rep.n_written, 3);
  EXPECT_EQ(db::list_fits(c()).size(), 6u);

  o.models = {"weibull", "no_such_model"};
  o.refit = true;
  EXPECT_THROW(fit_runs(c(), {}, o), std::invalid_argument);
  EXPECT_THROW(fit_run(c(), runs[0], o), std::invalid_argument);
  EXPECT_EQ(db::list_fits(c()).size(), 6u);
}

TEST_F(FitStageTest, EmptySweepModelListMeansEveryRegistryModel) {
  const auto runs = testing::store_sweep(c(), "s", "[]",
                                         {StoredJob{testing::scene_with_deck(kApertureM, 0.001), "{}", three_class_run()}});
  fit_run(c(), runs[0]);
  std::set<std::string> models;
  for (const auto& f : db::list_fits(c())) models.insert(f.model);
  EXPECT_EQ(models.size(), fitting::registry().size());
  // The joint model fits both passing classes at once (diameters + deck geometry from the scene).
  db::FitFilter ff;
  ff.model = "gaudin_trials";
  const auto g = db::list_fits(c(), ff);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].scope, db::kScopeAllUndersize);
  EXPECT_TRUE(json::parse(g[0].extra_json).at("joint").get<bool>());
  EXPECT_EQ(g[0].n_points, 2 * 201);
}

TEST_F(FitStageTest, FailuresAreRowsWithAStatusNeverExceptions) {
  // Run A: every class is coarser than a 2 mm aperture (nothing can pass).
  // Run B: a passing class that never loses mass (no_passage) next to a normal one.
  const db::RunRecord b = testing::synthetic_run(
      {{"stuck", 0.003, 0.02, [](double) { return 1.0; }}, {"fines", 0.002, 0.02, [](double t) { return std::exp(-t); }}},
      10.0, 101, 0.001, 1);
  const auto runs = testing::store_sweep(
      c(), "s", R"(["first_order","weibull"])",
      {StoredJob{testing::scene_with_deck(0.002, 0.001), "{}", three_class_run()},
       StoredJob{testing::scene_with_deck(kApertureM, 0.001), "{}", b}});
  const auto reps = fit_runs(c(), {}, {});
  ASSERT_EQ(reps.size(), 2u);
  EXPECT_FALSE(reps[0].note.empty());
  EXPECT_EQ(reps[0].n_usable, 0);
  db::FitFilter fa;
  fa.run_id = runs[0];
  const auto a_fits = db::list_fits(c(), fa);
  ASSERT_EQ(a_fits.size(), 2u);
  for (const auto& f : a_fits) {
    EXPECT_EQ(f.status, "bad_input");
    EXPECT_EQ(f.scope, db::kScopeAllUndersize);
    EXPECT_NE(f.message.find("aperture"), std::string::npos) << f.message;
    EXPECT_FALSE(json::parse(f.extra_json).at("joint").get<bool>());  // a failure to rank, not a joint fit
  }
  db::FitFilter fb;
  fb.run_id = runs[1];
  const auto b_fits = by_scope_model(db::list_fits(c(), fb));
  EXPECT_EQ(b_fits.at({0, "first_order"}).status, "no_passage");
  EXPECT_EQ(b_fits.at({1, "first_order"}).status, "ok");
  // Both runs are now complete for their models: not reported as missing again.
  EXPECT_TRUE(fit_runs(c(), {}, {}).empty());
}

// The worker's fitting stage (jobs/execution/worker.cpp): fits right after db::complete with the sweep's
// models; a fitting problem is reported, never a job failure.
class WorkerFitTest : public FitStageTest {
 protected:
  db::ClaimedJob queue_one(const std::string& sweep, const std::string& models_json) {
    db::SweepSpec s = db::testing::make_sweep(sweep);
    s.fit_models_json = models_json;
    db::NewJob j;
    j.case_key = sweep + "-k";
    j.params_json = canonical_dump(canonical_scene(example_scene_json()));
    db::insert_sweep(c(), s, {j}, clock_.now_s());
    return *db::claim_next(c(), db::testing::worker("w1"), 60.0, clock_.now_s());
  }
  // Classes of the scene; a class below the 5 mm aperture loses mass as exp(-k t), k = 1/d_mm 1/s.
  static solver::RunResult synthetic(const solver::Scene& scene, const solver::RunHooks&) {
    solver::RunResult r;
    for (const auto& c : scene.particles.classes) {
      solver::ClassSummary k;
      k.name = c.name;
      k.diameter_m = c.diameter_m;
      k.particle_mass_kg = 1e-4;
      k.initial_count = 100;
      k.initial_mass_kg = 1e-2;
      r.classes.push_back(k);
    }
    for (int i = 0; i <= 100; ++i) {
      solver::ResidualSample s;
      s.t_s = 0.02 * i;
      for (const auto& k : r.classes) {
        const double f = k.diameter_m < 0.005 ? std::exp(-s.t_s / (k.diameter_m * 1e3)) : 1.0;
        s.mass_kg.push_back(k.initial_mass_kg * f);
        s.count.push_back(static_cast<int>(std::lround(100 * f)));
      }
      r.samples.push_back(s);
    }
    return r;
  }
  WorkerOptions options() {
    WorkerOptions o;
    o.identity = db::testing::worker("w1");
    return o;
  }
  FakeClock clock_{1.0e9};
};

TEST_F(WorkerFitTest, WorkerFitsEachStoredRunWithTheSweepModels) {
  const db::ClaimedJob job = queue_one("s", R"(["first_order"])");
  Worker w(c(), clock_, &WorkerFitTest::synthetic, options());
  const JobReport rep = w.process_job(job);
  ASSERT_EQ(rep.outcome, JobOutcome::done) << rep.message;
  EXPECT_TRUE(rep.fit_error.empty()) << rep.fit_error;
  EXPECT_EQ(rep.n_fits, 3);  // fines, near-size, whole undersize; the 7 mm class cannot pass
  EXPECT_GT(rep.fit_wall_time_s, 0.0);
  const auto fits = by_scope_model(db::list_fits(c()));
  ASSERT_EQ(fits.size(), 3u);
  // Noise-free exp(-t/3) must give k = 1/3 1/s; the 3e-4 relative band allows only for the
  // optimiser's convergence tolerance.
  EXPECT_NEAR(json::parse(fits.at({0, "first_order"}).params_json).at("k_per_s").get<double>(), 1.0 / 3.0, 1e-4);
}

TEST_F(WorkerFitTest, AFittingProblemNeverFailsTheJob) {
  // An unknown model name (submit rejects it; written here behind its back) stops the fitting stage.
  const db::ClaimedJob job = queue_one("s", R"(["first_order","no_such_model"])");
  Worker w(c(), clock_, &WorkerFitTest::synthetic, options());
  const JobReport rep = w.process_job(job);
  EXPECT_EQ(rep.outcome, JobOutcome::done);
  EXPECT_NE(rep.fit_error.find("no_such_model"), std::string::npos) << rep.fit_error;
  EXPECT_EQ(db::job_detail(c(), job.id)->job.state, db::JobState::done);
  EXPECT_TRUE(db::list_fits(c()).empty());
}

TEST_F(WorkerFitTest, FittingCanBeSwitchedOff) {
  const db::ClaimedJob job = queue_one("s", R"(["first_order"])");
  WorkerOptions o = options();
  o.fit_after_run = false;
  Worker w(c(), clock_, &WorkerFitTest::synthetic, o);
  EXPECT_EQ(w.process_job(job).outcome, JobOutcome::done);
  EXPECT_TRUE(db::list_fits(c()).empty());
  EXPECT_EQ(fit_runs(c(), {}, {}).size(), 1u);  // `sievebench fit` completes it later
  EXPECT_EQ(db::list_fits(c()).size(), 3u);
}

TEST(FitStageGeometry, DeckGeometryFromSceneJson) {
  const auto plate = deck_geometry_from_scene(R"({"deck":{"surface":{"type":"punched_plate","aperture_m":0.005,"bar_width_m":0.001}}})");
  ASSERT_TRUE(plate);
  EXPECT_DOUBLE_EQ(plate->aperture_m, 0.005);
  EXPECT_DOUBLE_EQ(plate->wire_width_m, 0.001);
  const auto wire = deck_geometry_from_scene(R"({"deck":{"surface":{"type":"woven_wire","aperture_m":0.004,"wire_diameter_m":0.0008}}})");
  ASSERT_TRUE(wire);
  EXPECT_DOUBLE_EQ(wire->wire_width_m, 0.0008);
  EXPECT_FALSE(deck_geometry_from_scene(R"({"deck":{}})"));
  EXPECT_FALSE(deck_geometry_from_scene("not json"));
  EXPECT_FALSE(deck_geometry_from_scene(R"({"deck":{"surface":{"aperture_m":-1}}})"));
}

TEST(FitStageRecord, RecordRoundTripKeepsRankingFieldsAndMapsNaNToNull) {
  fitting::FitResult f;
  f.model = "weibull";
  f.curve_index = 1;
  f.curve_label = "near";
  f.status = fitting::FitStatus::at_bound;
  f.param_names = {"tau_s", "n"};
  f.params = {2.5, 0.7};
  f.std_errors = {0.1, fitting::kNaN};
  f.rmse = 0.01;
  f.aicc = -800.0;
  f.pred_rmse = 0.02;
  f.t90_rel_err = -0.05;
  f.window_limited = true;
  const db::FitRecord r = to_fit_record(f, db::RunId{3}, 1, 5.0);
  EXPECT_EQ(r.status, "at_bound");
  EXPECT_EQ(json::parse(r.std_errors_json).at("n"), nullptr);
  EXPECT_FALSE(r.sse.has_value());
  const fitting::FitResult back = fit_result_from_record(r);
  EXPECT_EQ(back.status, fitting::FitStatus::at_bound);
  EXPECT_EQ(back.model, "weibull");
  EXPECT_EQ(back.curve_label, "near");
  EXPECT_TRUE(back.window_limited);
  EXPECT_DOUBLE_EQ(back.aicc, -800.0);
  EXPECT_DOUBLE_EQ(back.pred_rmse, 0.02);
  EXPECT_DOUBLE_EQ(back.t90_rel_err, -0.05);
  // Parameter order is the model's (not alphabetical: "n" < "tau_s").
  EXPECT_EQ(back.param_names, (std::vector<std::string>{"tau_s", "n"}));
  ASSERT_EQ(back.params.size(), 2u);
  EXPECT_DOUBLE_EQ(back.params[0], 2.5);
  EXPECT_DOUBLE_EQ(back.std_errors[0], 0.1);
  EXPECT_TRUE(std::isnan(back.std_errors[1]));
  EXPECT_TRUE(std::isnan(back.sse));
}

}  // namespace
}  // namespace sievebench::jobs
