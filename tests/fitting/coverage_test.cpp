// Calibration of the reported standard errors over the registry, under the noise model each error
// model is valid for:
//  * residual_ols: i.i.d. Gaussian noise on R (sigma = 0.01) -> Wald 95 % intervals must cover the
//    true user parameters in 90-98 % of replicates. The window ends where the lowest curve reaches
//    R = 0.06 (at most 10 s), so noisy samples stay positive (P(R < 0) < 1e-8 per sample): negative
//    remaining amounts are bad_input by contract;
//  * poisson_increments: counting data (independent particle passage times, N0 = 2000 per curve) ->
//    the same band;
//  * documenting test: OLS intervals on the SAME counting data under-cover badly (residuals of a
//    cumulative count are autocorrelated), so "simplifying" the Poisson SEs away turns this red.
// Band: with M replicates the binomial SD of a 95 % coverage is sqrt(.95 .05 / M) (1.1 % at M = 400,
// 1.5 % at M = 200); 90-98 % is the brief's band, >= 2 SD either side. Fixed seeds: a failure is a
// regression, not a flake.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "fitting/model_registry.h"
#include "tests/fitting/synthetic.h"

namespace sievebench::fitting {
namespace {

struct Coverage {
  std::vector<int> hit;
  std::vector<double> sum_se, sum_err2;
  int usable = 0, total = 0;
};

template <class MakeTarget>
Coverage run(const ModelInfo& m, int replicates, const FitOptions& opt, MakeTarget make) {
  Coverage c;
  const std::size_t p = static_cast<std::size_t>(m.n_params);
  c.hit.assign(p, 0);
  c.sum_se.assign(p, 0.0);
  c.sum_err2.assign(p, 0.0);
  std::mt19937_64 rng(1234567 + std::hash<std::string>{}(m.name) % 1000);
  for (int k = 0; k < replicates; ++k) {
    const FitTarget target = make(rng);
    const FitResult r = m.fit(target, m.joint ? -1 : 0, opt);
    ++c.total;
    if (!usable(r.status)) continue;
    ++c.usable;
    for (std::size_t i = 0; i < p; ++i) {
      const double e = r.params[i] - m.example_params[i];
      if (std::isfinite(r.std_errors[i]) && std::abs(e) <= 1.959964 * r.std_errors[i]) ++c.hit[i];
      c.sum_se[i] += r.std_errors[i];
      c.sum_err2[i] += e * e;
    }
  }
  return c;
}

void report(const char* what, const ModelInfo& m, const Coverage& c) {
  for (std::size_t i = 0; i < c.hit.size(); ++i) {
    std::printf("[coverage %s] %-20s %-16s cover %.3f  sd_emp/mean_se %.3f  usable %d/%d\n", what, m.name.c_str(),
                m.param_names[i].c_str(), static_cast<double>(c.hit[i]) / c.total,
                std::sqrt(c.sum_err2[i] / c.usable) / (c.sum_se[i] / c.usable), c.usable, c.total);
  }
}

class FittingCoverage : public ::testing::TestWithParam<std::string> {};

TEST_P(FittingCoverage, OlsWaldIntervalsUnderIidGaussianNoise) {
  const ModelInfo& m = find_model(GetParam());
  FitOptions opt;
  opt.predictive = false;
  const std::vector<double> q = m.to_internal(m.example_params);
  double end_s = testing::kEndS;
  for (const CurveInfo& ci : testing::example_infos(m))
    for (double tt = 0.0; tt < end_s; tt += 1e-3)
      if (m.predict_internal(q.data(), tt, ci) < 0.06) {
        end_s = tt;
        break;
      }
  const std::vector<double> t = testing::time_grid(end_s);
  const FitTarget clean = testing::make_target(m, m.example_params, t);
  const Coverage c = run(m, 400, opt, [&](std::mt19937_64& rng) {
    FitTarget x = clean;
    testing::add_gaussian_noise(x, 0.01, rng);
    return x;
  });
  report("ols/gauss", m, c);
  for (std::size_t i = 0; i < c.hit.size(); ++i) {
    const double cov = static_cast<double>(c.hit[i]) / c.total;  // unusable fits count as misses
    EXPECT_GE(cov, 0.90) << m.param_names[i];
    EXPECT_LE(cov, 0.98) << m.param_names[i];
  }
}

TEST_P(FittingCoverage, PoissonIntervalsUnderCountingNoise) {
  const ModelInfo& m = find_model(GetParam());
  FitOptions opt;
  opt.predictive = false;
  opt.error_model = ErrorModel::poisson_increments;
  const std::vector<double> t = testing::time_grid();
  const Coverage c = run(m, 200, opt, [&](std::mt19937_64& rng) {
    return testing::make_counting_target(m, m.example_params, t, 2000, rng);
  });
  report("poisson/counts", m, c);
  for (std::size_t i = 0; i < c.hit.size(); ++i) {
    const double cov = static_cast<double>(c.hit[i]) / c.total;
    EXPECT_GE(cov, 0.90) << m.param_names[i];
    EXPECT_LE(cov, 0.98) << m.param_names[i];
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, FittingCoverage, ::testing::ValuesIn([] {
                           std::vector<std::string> v;
                           for (const ModelInfo& m : registry()) v.push_back(m.name);
                           return v;
                         }()),
                         [](const auto& pinfo) { return pinfo.param; });

// docs/fitting.md §5.4 measured 11-22 % coverage for OLS on cumulative counts; we assert < 60 % for both
// Weibull parameters (N0 = 2000, M = 100) -- far outside any calibrated band.
TEST(FittingCoverageDocumenting, OlsOnCumulativeCountsUnderCovers) {
  const ModelInfo& m = find_model("weibull");
  FitOptions opt;
  opt.predictive = false;
  const std::vector<double> t = testing::time_grid();
  const Coverage c = run(m, 100, opt, [&](std::mt19937_64& rng) {
    return testing::make_counting_target(m, m.example_params, t, 2000, rng);
  });
  report("ols/counts", m, c);
  for (std::size_t i = 0; i < c.hit.size(); ++i) EXPECT_LT(static_cast<double>(c.hit[i]) / c.total, 0.60);
}

}  // namespace
}  // namespace sievebench::fitting
