// Ranking as pure functions on hand-built FitResults.

#include <gtest/gtest.h>

#include <cmath>

#include "fitting/select.h"

namespace sievebench::fitting {
namespace {

FitResult fit(const std::string& model, double aicc, FitStatus s = FitStatus::ok, double rmse = 0.01,
              double pred = 0.02, bool windowed = false) {
  FitResult r;
  r.model = model;
  r.aicc = aicc;
  r.status = s;
  r.rmse = rmse;
  r.pred_rmse = pred;
  r.t90_rel_err = -0.1;
  r.window_limited = windowed;
  return r;
}

// Akaike weights for delta = 0, 2: w = 1/(1 + e^-1) = 0.731059, e^-1/(1 + e^-1) = 0.268941 (exact to
// 1e-12); failure gets the worst rank (3 ranked models) and weight 0; windowed fits are unranked.
TEST(FittingRankWithinRun, AiccOrderWeightsAndFailures) {
  const auto r = rank_within_run({fit("a", 102.0), fit("b", 100.0), fit("c", 50.0, FitStatus::not_converged),
                                  fit("p", 10.0, FitStatus::ok, 0.01, 0.0, true)});
  EXPECT_EQ(r[0].rank, 2);
  EXPECT_EQ(r[1].rank, 1);
  EXPECT_EQ(r[2].rank, 3);
  EXPECT_TRUE(r[2].failed);
  EXPECT_EQ(r[3].rank, 0);
  EXPECT_NEAR(r[1].akaike_weight, 1.0 / (1.0 + std::exp(-1.0)), 1e-12);
  EXPECT_NEAR(r[0].akaike_weight, std::exp(-1.0) / (1.0 + std::exp(-1.0)), 1e-12);
  EXPECT_NEAR(r[0].delta_aicc, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(r[2].akaike_weight, 0.0);
  EXPECT_TRUE(std::isnan(r[3].akaike_weight));
}

TEST(FittingRankWithinRun, TiesShareTheBetterRank) {
  const auto r = rank_within_run({fit("a", 5.0), fit("b", 5.0), fit("c", 7.0)});
  EXPECT_EQ(r[0].rank, 1);
  EXPECT_EQ(r[1].rank, 1);
  EXPECT_EQ(r[2].rank, 3);
}

// Two runs: a wins run 1, fails run 2 (worst rank 2) -> mean rank 1.5, win rate 0.5, 1 failure; median
// RMSE over usable fits only.
TEST(FittingSummarizeAcrossRuns, MeanRankWinRateFailuresMedians) {
  std::vector<RunFits> runs{
      {"r1", "f=20", {fit("a", 1.0, FitStatus::ok, 0.01, 0.03), fit("b", 3.0, FitStatus::ok, 0.02, 0.05)}},
      {"r2", "f=30", {fit("a", 1.0, FitStatus::poor_fit, 0.5, 0.9), fit("b", 3.0, FitStatus::ok, 0.04, 0.07)}},
  };
  const auto s = summarize_across_runs(runs);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].model, "a");
  EXPECT_DOUBLE_EQ(s[0].mean_rank, 1.5);
  EXPECT_DOUBLE_EQ(s[0].win_rate, 0.5);
  EXPECT_EQ(s[0].n_failures, 1);
  EXPECT_DOUBLE_EQ(s[0].median_rmse, 0.01);
  EXPECT_DOUBLE_EQ(s[0].median_pred_rmse, 0.03);
  EXPECT_DOUBLE_EQ(s[1].mean_rank, 1.5);
  EXPECT_DOUBLE_EQ(s[1].median_rmse, 0.03);
  EXPECT_DOUBLE_EQ(s[1].median_abs_t90_rel_err, 0.1);

  const auto g = summarize_by_group(runs);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].group, "f=20");
  EXPECT_DOUBLE_EQ(g[0].models[0].mean_rank, 1.0);
  EXPECT_DOUBLE_EQ(g[1].models[0].mean_rank, 2.0);
  EXPECT_DOUBLE_EQ(g[1].models[1].win_rate, 1.0);
}

}  // namespace
}  // namespace sievebench::fitting
