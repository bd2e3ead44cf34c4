#include "jobs/analysis/ranking.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "fitting/model_registry.h"
#include "jobs/analysis/fit_stage.h"
#include "tests/jobs/analysis/fit_test_data.h"

namespace sievebench::jobs {
namespace {

using testing::StoredJob;

const fitting::ModelSummary& summary_of(const std::vector<fitting::ModelSummary>& v, const std::string& model) {
  for (const auto& m : v) {
    if (m.model == model) return m;
  }
  throw std::runtime_error("no summary for " + model);
}

const fitting::GroupSummary& group_of(const ParameterRanking& p, const std::string& value) {
  for (const auto& g : p.groups) {
    if (g.group == value) return g;
  }
  throw std::runtime_error("no group " + value);
}

db::FitRecord row(db::RunId run, int scope, const std::string& model, const std::string& status,
                  std::optional<double> aicc, double rmse, bool joint = false) {
  db::FitRecord f;
  f.run_id = run;
  f.scope = scope;
  f.model = model;
  f.status = status;
  f.aicc = aicc;
  f.rmse = rmse;
  f.n_points = 100;
  f.extra_json = joint ? R"({"joint": true})" : "{}";
  return f;
}

db::RunRecord small_run() {
  return testing::synthetic_run({{"fines", 0.003, 0.02, [](double t) { return std::exp(-t); }}}, 1.0, 5, 0.0, 1);
}

// Hand-made fit rows with known AICc: the expected ranks follow from docs/fitting.md §5.7 by hand.
class RankingRowsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    c_.emplace(db_.open_migrated());
    const std::string scene = testing::scene_with_deck(0.005, 0.001);
    runs_ = testing::store_sweep(*c_, "r", R"(["a","b"])",
                                 {StoredJob{scene, R"({"/motion/frequency_hz": 20})", small_run()},
                                  StoredJob{scene, R"({"/motion/frequency_hz": 20})", small_run()},
                                  StoredJob{scene, R"({"/motion/frequency_hz": 30})", small_run()}});
    const int u = db::kScopeAllUndersize;
    for (const auto& f : {row(runs_[0], u, "a", "ok", -100, 0.01), row(runs_[0], u, "b", "ok", -90, 0.02),
                          row(runs_[0], u, "j", "ok", -200, 0.005, true), row(runs_[1], u, "a", "ok", -100, 0.03),
                          row(runs_[1], u, "b", "ok", -95, 0.04), row(runs_[2], u, "a", "not_converged", std::nullopt, 0.5),
                          row(runs_[2], u, "b", "ok", -50, 0.06), row(runs_[0], 0, "a", "ok", -10, 0.1),
                          row(runs_[0], 0, "b", "ok", -20, 0.1)}) {
      db::upsert_fit(*c_, f);
    }
  }
  db::testing::TempDb db_;
  std::optional<db::Connection> c_;
  std::vector<db::RunId> runs_;
};

TEST_F(RankingRowsTest, WholeUndersizeScopeRanksFailuresWorstAndLeavesJointFitsUnranked) {
  RankingOptions o;
  o.scope = RankScope::undersize;
  const Ranking r = rank_stored_fits(*c_, o);
  EXPECT_EQ(r.n_runs, 3);
  EXPECT_EQ(r.n_comparisons, 3);
  // a: ranks 1, 1, 2 (not_converged = worst of the 2 ranked models); b: 2, 2, 1.
  const auto& a = summary_of(r.models, "a");
  EXPECT_EQ(a.n_runs, 3);
  EXPECT_EQ(a.n_failures, 1);
  EXPECT_DOUBLE_EQ(a.mean_rank, 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.win_rate, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.median_rmse, 0.02);  // usable fits only: median of 0.01, 0.03
  const auto& b = summary_of(r.models, "b");
  EXPECT_DOUBLE_EQ(b.mean_rank, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(b.win_rate, 1.0 / 3.0);
  EXPECT_EQ(b.n_failures, 0);
  // The joint fit has the lowest AICc but of other data: counted, not ranked, no effect on a's rank.
  const auto& j = summary_of(r.models, "j");
  EXPECT_EQ(j.n_runs, 1);
  EXPECT_EQ(j.n_ranked, 0);
  EXPECT_TRUE(std::isnan(j.mean_rank));
  EXPECT_EQ(best_model(r.models), "a");

  ASSERT_EQ(r.by_parameter.size(), 1u);
  EXPECT_EQ(r.by_parameter[0].parameter, "/motion/frequency_hz");
  ASSERT_EQ(r.by_parameter[0].groups.size(), 2u);
  EXPECT_EQ(r.by_parameter[0].groups[0].group, "20");  // numeric order
  const auto& g20 = group_of(r.by_parameter[0], "20");
  EXPECT_DOUBLE_EQ(summary_of(g20.models, "a").win_rate, 1.0);
  EXPECT_DOUBLE_EQ(summary_of(g20.models, "b").mean_rank, 2.0);
  const auto& g30 = group_of(r.by_parameter[0], "30");
  EXPECT_EQ(best_model(g30.models), "b");
  EXPECT_EQ(summary_of(g30.models, "a").n_failures, 1);
}

TEST_F(RankingRowsTest, ScopeSelectionAndParameterFilter) {
  RankingOptions o;
  const Ranking all = rank_stored_fits(*c_, o);
  EXPECT_EQ(all.n_comparisons, 4);
  EXPECT_DOUBLE_EQ(summary_of(all.models, "a").mean_rank, (1.0 + 1.0 + 2.0 + 2.0) / 4.0);
  o.scope = RankScope::classes;
  const Ranking cls = rank_stored_fits(*c_, o);
  EXPECT_EQ(cls.n_comparisons, 1);
  EXPECT_EQ(best_model(cls.models), "b");
  o.by = "frequency_hz";  // last token of the pointer
  EXPECT_EQ(rank_stored_fits(*c_, o).by_parameter.size(), 1u);
  o.by = "amplitude_m";
  EXPECT_THROW(rank_stored_fits(*c_, o), std::runtime_error);
  EXPECT_THROW(rank_database(db_.path(), "no-such-sweep", {}), std::runtime_error);
  EXPECT_EQ(rank_database(db_.path(), "r", {}).n_comparisons, 4);
}

TEST(RankResults, OneComparisonPerCurveJointUnranked) {
  auto fit = [](const std::string& m, int curve, double aicc) {
    fitting::FitResult f;
    f.model = m;
    f.curve_index = curve;
    f.status = fitting::FitStatus::ok;
    f.aicc = aicc;
    f.rmse = 0.01;
    return f;
  };
  const Ranking r = rank_results({fit("a", 0, -10), fit("b", 0, -5), fit("a", 1, -1), fit("b", 1, -3), fit("j", -1, -99)});
  EXPECT_EQ(r.n_comparisons, 3);
  EXPECT_DOUBLE_EQ(summary_of(r.models, "a").mean_rank, 1.5);
  EXPECT_DOUBLE_EQ(summary_of(r.models, "a").win_rate, 0.5);
  EXPECT_EQ(summary_of(r.models, "j").n_ranked, 0);
}

// End to end: fitted rows of two kinds of synthetic runs, ranked by swept value.
TEST(RankingEndToEnd, TheGeneratingModelWinsAtEachSweptValue) {
  fitting::silence_logging();
  db::testing::TempDb db;
  db::Connection c = db.open_migrated();
  const std::string scene = testing::scene_with_deck(0.005, 0.001);
  // 20 Hz: stretched exponential (Weibull tau = 1 s, n = 0.5); 30 Hz: first order to a 30 % residue.
  const auto weibull = testing::synthetic_run(
      {{"fines", 0.003, 0.02, [](double t) { return std::exp(-std::sqrt(t)); }}}, 10.0, 201, 0.002, 3);
  const auto residue = testing::synthetic_run(
      {{"fines", 0.003, 0.02, [](double t) { return 0.3 + 0.7 * std::exp(-0.8 * t); }}}, 10.0, 201, 0.002, 4);
  testing::store_sweep(c, "e2e", R"(["first_order","weibull","first_order_residue"])",
                       {StoredJob{scene, R"({"/motion/frequency_hz": 20})", weibull},
                        StoredJob{scene, R"({"/motion/frequency_hz": 30})", residue}});
  fit_runs(c, {}, {});
  RankingOptions o;
  o.scope = RankScope::classes;
  const Ranking r = rank_stored_fits(c, o);
  ASSERT_EQ(r.by_parameter.size(), 1u);
  // With 201 points at 0.2 % noise, the misfit of a wrong shape (RMSE >~ 1 %) costs
  // N ln(RMSE^2 ratio) >~ 600 AICc units: the generating model wins without doubt.
  EXPECT_EQ(best_model(group_of(r.by_parameter[0], "20").models), "weibull");
  EXPECT_EQ(best_model(group_of(r.by_parameter[0], "30").models), "first_order_residue");
  EXPECT_DOUBLE_EQ(summary_of(group_of(r.by_parameter[0], "30").models, "first_order_residue").win_rate, 1.0);
}

// The replicate-aware benchmark on stored runs: 4 points (frequency) x 3 seeds of two passing
// classes + oversize, fitted with every registry model by the real fitting stage. Checks the
// replicate structure (points from the scene minus /run/seed), that the joint and windowed fits are
// ranked beside the others on the same blocks, the noise floor, the parameter spread and the
// per-job spread that `show` prints.
TEST(BenchmarkStored, PointsSeedsJointAndWindowedFitsRanked) {
  fitting::silence_logging();
  db::testing::TempDb db;
  db::Connection c = db.open_migrated();
  std::vector<StoredJob> jobs;
  unsigned noise_seed = 1;
  for (int p = 0; p < 4; ++p) {
    const double f_hz = 20.0 + 5.0 * p, speed = 1.0 + 0.3 * p;
    for (int s = 0; s < 3; ++s) {
      nlohmann::json scene = nlohmann::json::parse(testing::scene_with_deck(0.005, 0.001, f_hz));
      scene["run"]["seed"] = s;
      // Gaudin-like: the finer class passes ~5x faster than the near-size one.
      const auto run = testing::synthetic_run(
          {{"fines", 0.003, 0.02, [=](double t) { return std::exp(-1.5 * speed * t); }},
           {"near", 0.0045, 0.01, [=](double t) { return std::exp(-0.3 * speed * t); }},
           {"over", 0.007, 0.01, [](double) { return 1.0; }}},
          3.0, 61, 0.004, noise_seed++);
      jobs.push_back({scene.dump(), nlohmann::json{{"/motion/frequency_hz", f_hz}}.dump(), run});
    }
  }
  testing::store_sweep(c, "bench", "[]", jobs);
  fit_runs(c, {}, {});
  BenchmarkOptions o;
  o.n_resamples = 1000;
  const BenchmarkReport rep = benchmark(c, o);
  const Benchmark& b = rep.overall;
  EXPECT_EQ(b.n_runs, 12);
  EXPECT_EQ(b.n_points, 4);
  EXPECT_EQ(b.n_seeds, 3);
  EXPECT_EQ(b.n_blocks, 12);  // 4 points x (fines, near, undersize)
  EXPECT_EQ(b.models.size(), fitting::registry().size());
  for (const std::string m : {"gaudin_trials", "power_law"}) {
    const auto it = std::find_if(b.models.begin(), b.models.end(), [&](const auto& x) { return x.model == m; });
    ASSERT_NE(it, b.models.end()) << m;
    EXPECT_EQ(it->n_blocks, 12) << m;
    EXPECT_TRUE(std::isfinite(it->mean_rank)) << m;
  }
  // The noise floor of i.i.d. 0.4 % noise: sigma ~ 0.004 (RMS over blocks; 61 samples x 3 seeds
  // per block, the t = 0 sample is noise-free, so ~0.0039).
  EXPECT_GT(b.noise_floor, 0.003);
  EXPECT_LT(b.noise_floor, 0.005);
  ASSERT_FALSE(b.groups.empty());
  EXPECT_FALSE(b.verdict.empty());
  // first_order is the generating shape: within the noise floor.
  const auto fo = std::find_if(b.models.begin(), b.models.end(), [](const auto& x) { return x.model == "first_order"; });
  EXPECT_LT(fo->error_over_noise_floor, 1.3);
  EXPECT_EQ(fo->group, 0);
  // Parameter spread: first_order k over seeds, with its Wald SE.
  const auto sp = std::find_if(b.spread.begin(), b.spread.end(), [](const auto& x) { return x.model == "first_order"; });
  ASSERT_NE(sp, b.spread.end());
  EXPECT_GE(sp->n_blocks, 8);  // the 8 class blocks (the undersize mixture need not fit first order)
  EXPECT_GT(sp->seed_sd, 0.0);
  EXPECT_GT(sp->median_wald_se, 0.0);
  // Breakdown by frequency: one value per point, each too small to conclude anything.
  ASSERT_EQ(rep.by_parameter.size(), 4u);
  EXPECT_EQ(rep.by_parameter[0].value, "20");
  EXPECT_TRUE(rep.by_parameter[0].benchmark.too_few_points);
  EXPECT_NE(rep.by_parameter[0].benchmark.verdict.find("too few points (1)"), std::string::npos);
  // show JOB: the 3 seeds of job 1's point.
  const auto spread = point_parameter_spread(c, db::JobId{1});
  const auto k = std::find_if(spread.begin(), spread.end(), [](const auto& x) { return x.model == "first_order" && x.scope == 0; });
  ASSERT_NE(k, spread.end());
  EXPECT_EQ(k->n_seeds, 3);
  EXPECT_NEAR(k->mean, 1.5, 0.1);
  EXPECT_TRUE(std::isfinite(k->this_run));
  // The SQL view gives the same seed SD as the C++ spread (mean SE instead of the median).
  auto st = c.prepare("SELECT n_seeds, seed_sd FROM v_parameter_spread WHERE model = 'first_order' AND scope = 0 "
                      "AND param = 'k_per_s' ORDER BY axes_json LIMIT 1");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int(0), 3);
  EXPECT_NEAR(st.column_double(1), k->seed_sd, 1e-12);
  // AICc score: joint and windowed fits left out.
  o.score = BenchmarkScore::aicc;
  const Benchmark a = benchmark(c, o).overall;
  EXPECT_EQ(a.score, "aicc");
  EXPECT_TRUE(std::none_of(a.models.begin(), a.models.end(),
                           [](const auto& x) { return x.model == "gaudin_trials" || x.model == "power_law"; }));
}


// --scope intervals: the blocks are (point, sieve interval) from the interval fits, named by the
// interval's label; the default scope is the classes and the undersize as before. 2 points x 2
// seeds; fines in three passing intervals with first-order k = (2, 1, 0.5) (1 + 0.05 seed) 1/s, the
// last one [4, 6) mm straddling the 5 mm aperture, coarse (cannot pass) in the top one. Noise-free
// curves, so the seeds differ only by k.
TEST(BenchmarkStored, IntervalScopeRanksTheSieveIntervals) {
  fitting::silence_logging();
  db::testing::TempDb db;
  db::Connection c = db.open_migrated();
  std::vector<StoredJob> jobs;
  for (int p = 0; p < 2; ++p) {
    const double f_hz = 20.0 + 5.0 * p;
    for (int s = 0; s < 2; ++s) {
      nlohmann::json scene = nlohmann::json::parse(testing::scene_with_deck(0.005, 0.001, f_hz));
      scene["run"]["seed"] = s;
      const double speed = (1.0 + 0.2 * p) * (1.0 + 0.05 * s);
      auto fo = [speed](double k) { return [k, speed](double t) { return std::exp(-k * speed * t); }; };
      const auto run = testing::synthetic_interval_run(
          {{"fines", 0.003}, {"coarse", 0.008}},
          {{0, 0.002, 0.003, 0.01, fo(2.0)},
           {0, 0.003, 0.004, 0.02, fo(1.0)},
           {0, 0.004, 0.006, 0.015, fo(0.5)},
           {0, 0.006, 0.009, 0.0, fo(0.0)},
           {1, 0.002, 0.003, 0.0, fo(0.0)},
           {1, 0.003, 0.004, 0.0, fo(0.0)},
           {1, 0.004, 0.006, 0.0, fo(0.0)},
           {1, 0.006, 0.009, 0.05, [](double) { return 1.0; }}},
          3.0, 61);
      jobs.push_back({scene.dump(), nlohmann::json{{"/motion/frequency_hz", f_hz}}.dump(), run});
    }
  }
  testing::store_sweep(c, "iv", R"(["first_order","weibull","gaudin_trials"])", jobs);
  fit_runs(c, {}, {});
  BenchmarkOptions o;
  o.n_resamples = 1000;
  o.breakdown = false;
  o.scope = RankScope::intervals;
  const Benchmark b = benchmark(c, o).overall;
  EXPECT_EQ(b.n_runs, 4);
  EXPECT_EQ(b.n_points, 2);
  EXPECT_EQ(b.n_blocks, 2 * 3);  // the coarse interval cannot pass: no curve, no block
  std::set<std::string> curves;
  for (const BlockNoise& n : b.noise) curves.insert(n.curve);
  EXPECT_EQ(curves, (std::set<std::string>{"fines[2-3 mm]", "fines[3-4 mm]", "fines[4-6 mm]"}));
  ASSERT_EQ(b.models.size(), 3u);
  for (const ModelBenchmark& m : b.models) {
    EXPECT_EQ(m.n_blocks, 6) << m.model;  // the joint fit (db::kIntervalJoint) predicts every interval
    EXPECT_EQ(m.n_failures, 0) << m.model;
    EXPECT_TRUE(std::isfinite(m.cross_seed_error)) << m.model;
  }

  o.scope = RankScope::all;
  const Benchmark classes = benchmark(c, o).overall;
  EXPECT_EQ(classes.n_blocks, 2 * 2);  // fines and the undersize, as without intervals
  for (const BlockNoise& n : classes.noise) EXPECT_EQ(n.curve.find("mm]"), std::string::npos) << n.curve;
}

}  // namespace
}  // namespace sievebench::jobs
