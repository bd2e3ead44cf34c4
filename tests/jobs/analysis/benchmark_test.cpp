// The replicate-aware benchmark on synthetic sweeps whose truth is known: curves drawn from a model
// with binomial passage noise (every particle passes independently, the DEM's own kind of noise) at
// several operating points and seeds, fitted with the real fitting code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "fitting/model_registry.h"
#include "jobs/analysis/ranking.h"

namespace sievebench::jobs {
namespace {

// Weibull passage times t = tau (-ln U)^(1/n): R(t) = exp(-(t/tau)^n) in expectation.
std::vector<double> weibull_curve(std::mt19937_64& rng, int n_particles, double tau, double n,
                                  const std::vector<double>& t) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> life(static_cast<std::size_t>(n_particles));
  for (double& x : life) x = tau * std::pow(-std::log(1.0 - u(rng)), 1.0 / n);
  std::sort(life.begin(), life.end());
  std::vector<double> r;
  for (double tt : t) {
    const auto passed = std::upper_bound(life.begin(), life.end(), tt) - life.begin();
    r.push_back(1.0 - static_cast<double>(passed) / n_particles);
  }
  return r;
}

SeedModelFit fit_seed(const std::string& model, const std::vector<double>& t, const std::vector<double>& r) {
  fitting::FitOptions o;
  o.predictive = false;
  fitting::FitTarget target;
  target.curves.push_back(fitting::curve_from_remaining(t, r, "c"));
  const fitting::ModelInfo& info = fitting::find_model(model);
  const fitting::FitResult f = info.fit(target, 0, o);
  SeedModelFit s;
  s.aicc = fitting::usable(f.status) ? f.aicc : fitting::kNaN;
  s.evaluable = fitting::usable(f.status) || f.status == fitting::FitStatus::poor_fit;
  for (double v : f.params) s.evaluable = s.evaluable && std::isfinite(v);
  if (s.evaluable)
    for (double tt : t) s.predicted.push_back(std::clamp(fitting::predict(info, f.params, tt), 0.0, 1.0));
  return s;
}

// One synthetic study: n_points operating points (tau varies), n_seeds seeds each; Weibull truth
// with n = 0.6 (clearly not first order). Models: weibull (the truth), weibull_copy (the same fits
// under a second name: identical curves), nth_order, first_order (visibly wrong: e^-kt cannot bend
// like a stretched exponential).
Benchmark synthetic_study(std::uint64_t seed, int n_points = 10, int n_seeds = 3) {
  std::mt19937_64 rng(seed);
  std::vector<double> t;
  for (int i = 0; i <= 60; ++i) t.push_back(0.05 * i);
  const std::vector<std::string> fitted{"weibull", "nth_order", "first_order"};
  const std::vector<std::string> names{"weibull", "weibull_copy", "nth_order", "first_order"};
  std::vector<BlockData> blocks;
  for (int p = 0; p < n_points; ++p) {
    const double tau = 0.4 + 0.08 * p;
    BlockData b;
    b.point = p;
    b.curve = "c";
    b.fits.resize(names.size());
    for (int s = 0; s < n_seeds; ++s) {
      b.observed.push_back(weibull_curve(rng, 1500, tau, 0.6, t));
      std::vector<SeedModelFit> f;
      for (const auto& m : fitted) f.push_back(fit_seed(m, t, b.observed.back()));
      b.fits[0].push_back(f[0]);
      b.fits[1].push_back(f[0]);
      b.fits[2].push_back(f[1]);
      b.fits[3].push_back(f[2]);
    }
    blocks.push_back(std::move(b));
  }
  BenchmarkOptions o;
  o.n_resamples = 1000;
  return benchmark_blocks(names, blocks, o);
}

const ModelBenchmark& model(const Benchmark& b, const std::string& name) {
  for (const auto& m : b.models)
    if (m.model == name) return m;
  throw std::runtime_error("no model " + name);
}

// Over 20 independent studies: the true model is in the best group in >= 18 (probability >= 0.9;
// if the true probability were only 0.9, P(>= 18 of 20) = 0.68, so this does not pass by luck for a
// method near the limit but does not flake for one well above it), the wrong model is never in it,
// and the identical pair always shares a group with Wilcoxon p = 1 between them.
TEST(SyntheticSweep, TruthInBestGroupWrongModelNever) {
  int truth_best = 0;
  for (int rep = 0; rep < 20; ++rep) {
    const Benchmark b = synthetic_study(100 + static_cast<std::uint64_t>(rep));
    ASSERT_EQ(b.n_points, 10);
    ASSERT_EQ(b.n_seeds, 3);
    ASSERT_FALSE(b.too_few_points) << b.verdict;
    truth_best += model(b, "weibull").group == 0;
    EXPECT_NE(model(b, "first_order").group, 0) << "rep " << rep << ": " << b.verdict;
    EXPECT_EQ(model(b, "weibull").group, model(b, "weibull_copy").group);
    EXPECT_DOUBLE_EQ(model(b, "weibull").mean_rank, model(b, "weibull_copy").mean_rank);
    // The true model predicts another seed about as well as the mean curve does: error / floor
    // near 1 (expected sqrt(1 + fit variance / replicate variance) < 1.3 for 2 parameters and
    // 1500 particles), the wrong model far above it.
    EXPECT_GT(model(b, "weibull").error_over_noise_floor, 0.9);
    EXPECT_LT(model(b, "weibull").error_over_noise_floor, 1.5);
    EXPECT_GT(model(b, "first_order").error_over_noise_floor, 3.0);
    // Intervals bracket the point estimates.
    for (const auto& m : b.models) {
      EXPECT_LE(m.mean_rank_lo, m.mean_rank);
      EXPECT_GE(m.mean_rank_hi, m.mean_rank);
      EXPECT_LE(m.win_rate_lo, m.win_rate);
      EXPECT_GE(m.win_rate_hi, m.win_rate);
    }
  }
  EXPECT_GE(truth_best, 18);
}

TEST(SyntheticSweep, TooFewPointsIsSaid) {
  const Benchmark b = synthetic_study(5, 2, 3);
  EXPECT_TRUE(b.too_few_points);
  EXPECT_NE(b.verdict.find("too few points (2)"), std::string::npos) << b.verdict;
}

TEST(SyntheticSweep, SingleSeedBlocksAreSkippedForCrossSeed) {
  const Benchmark b = synthetic_study(6, 3, 1);
  EXPECT_EQ(b.n_blocks, 0);
  EXPECT_EQ(b.n_skipped_blocks, 3);
  EXPECT_TRUE(b.models.empty());
  EXPECT_NE(b.verdict.find(">= 2 seeds"), std::string::npos);
}

TEST(Benchmark, FailuresRankWorst) {
  BlockData b;
  b.observed = {{1.0, 0.5, 0.2}, {1.0, 0.6, 0.3}};
  SeedModelFit good{true, {1.0, 0.55, 0.25}, fitting::kNaN};
  SeedModelFit failed;
  b.fits = {{good, good}, {good, failed}};
  std::vector<BlockData> blocks;
  for (int p = 0; p < 3; ++p) {
    b.point = p;
    blocks.push_back(b);
  }
  BenchmarkOptions o;
  o.n_resamples = 1000;
  const Benchmark r = benchmark_blocks({"a", "b"}, blocks, o);
  EXPECT_EQ(model(r, "a").mean_rank, 1.0);
  EXPECT_EQ(model(r, "b").mean_rank, 2.0);
  EXPECT_EQ(model(r, "b").n_failures, 3);
  EXPECT_TRUE(std::isnan(model(r, "b").cross_seed_error));
  // Floor of the two seeds: d = +-(x1 - x2), loo_rms = RMS(x1 - x2) = sqrt((0 + 0.01 + 0.01)/3).
  ASSERT_EQ(r.noise.size(), 3u);
  EXPECT_NEAR(r.noise[0].loo_rms, std::sqrt(0.02 / 3), 1e-15);
  EXPECT_NEAR(r.noise[0].sigma, std::sqrt(0.02 / 3) * std::sqrt(0.5), 1e-15);
}

TEST(ParameterSpread, SeedSdAndMedianSe) {
  std::vector<ParameterSample> s;
  for (double v : {1.0, 2.0, 3.0}) s.push_back({0, -1, "m", "k_per_s", v, 0.1});
  for (double v : {5.0, 5.0}) s.push_back({1, -1, "m", "k_per_s", v, 0.3});
  s.push_back({2, -1, "m", "k_per_s", 9.0, 0.2});  // one seed: no spread
  const auto p = parameter_spread(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].n_blocks, 2);
  EXPECT_DOUBLE_EQ(p[0].mean, 3.5);       // median of 2 and 5
  EXPECT_DOUBLE_EQ(p[0].seed_sd, 0.5);    // median of 1 and 0
  EXPECT_DOUBLE_EQ(p[0].median_wald_se, 0.2);
  EXPECT_DOUBLE_EQ(p[0].sd_over_se, 2.5);
}

}  // namespace
}  // namespace sievebench::jobs
