// Weighted least squares (Curve::sigma) and held parameters (FitOptions::fixed) in the fit engine
// (fitting/fit.cpp): closed-form weighted estimates and standard errors, the direction in which
// weights move an estimate, recovery with a parameter held at its true value, the parameter count
// p in dof/AICc/BIC, and every way a --fix entry can be refused. Coverage of the resulting intervals
// is tested end to end in tests/cli/fit_csv_test.cpp (the intervals are computed in jobs/analysis).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fitting/model_registry.h"
#include "tests/fitting/synthetic.h"

namespace sievebench::fitting {
namespace {

FitResult fit_one(const std::string& model, const FitTarget& target, const FitOptions& opt) {
  return find_model(model).fit(target, 0, opt);
}

// The model's example curve on n samples over [0, end_s] with i.i.d. noise sd 0.01 on R (seeded).
FitTarget noisy_target(const std::string& model, double end_s, int n, std::uint64_t seed) {
  const ModelInfo& m = find_model(model);
  FitTarget target = testing::make_target(m, m.example_params, testing::time_grid(end_s, n));
  std::mt19937_64 rng(seed);
  testing::add_gaussian_noise(target, 0.01, rng);
  return target;
}

// ---- Known answer: first_order_residue with k held is linear in r_inf --------------------------------
// R(t) = e^{-kt} + r_inf (1 - e^{-kt}). With k fixed, y_i = R_i - e^{-k t_i} = r_inf x_i + e_i,
// x_i = 1 - e^{-k t_i}, a straight line through 0: the weighted LS estimate is
//   r_hat = sum w x y / sum w x^2,  w = 1/sigma_i^2,
// chi^2 = sum w (y - r_hat x)^2, SE_absolute = (sum w x^2)^-1/2 and SE_scaled = SE_absolute
// sqrt(chi^2/(N - 1)) (one estimated parameter). r_inf is fitted in logit space; the delta method is
// exact at the optimum for a model linear in the user parameter (J_user = J_q / (dr/dq)).
struct KnownAnswerCase {
  const char* name;
  double sigma0, sigma_slope;  // sigma_i = sigma0 + sigma_slope * t_i / t_end  (units of R)
  double r_inf;
  bool absolute;
};

class WeightedKnownAnswer : public ::testing::TestWithParam<KnownAnswerCase> {};

TEST_P(WeightedKnownAnswer, MatchesTheClosedFormLineThroughTheOrigin) {
  const KnownAnswerCase& c = GetParam();
  const double k = 0.8, t_end = 8.0;
  const std::vector<double> t = testing::time_grid(t_end, 41);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  Curve cv;
  cv.t_s = t;
  cv.initial = 1.0;
  cv.label = "known";
  double swxx = 0, swxy = 0;
  std::vector<double> x, y, w;
  for (double ti : t) {
    const double s = c.sigma0 + c.sigma_slope * ti / t_end;
    const double e = std::exp(-k * ti);
    const double r = e + c.r_inf * (1 - e) + (ti > 0 ? s * nd(rng) : 0.0);
    cv.remaining.push_back(r);
    cv.sigma.push_back(s);
    x.push_back(1 - e);
    y.push_back(r - e);
    w.push_back(1 / (s * s));
    swxx += w.back() * x.back() * x.back();
    swxy += w.back() * x.back() * y.back();
  }
  const double r_hat = swxy / swxx;
  double chi2 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) chi2 += w[i] * (y[i] - r_hat * x[i]) * (y[i] - r_hat * x[i]);
  const double n = static_cast<double>(t.size());
  const double se_abs = 1 / std::sqrt(swxx), se_scaled = se_abs * std::sqrt(chi2 / (n - 1));

  FitTarget target;
  target.curves.push_back(cv);
  FitOptions opt;
  opt.fixed = {{"first_order_residue", "k_per_s", k}};
  opt.absolute_sigma = c.absolute;
  const FitResult r = fit_one("first_order_residue", target, opt);
  ASSERT_TRUE(usable(r.status)) << r.message;
  EXPECT_TRUE(r.weighted);
  EXPECT_EQ(r.params[0], k);  // held exactly at the given value
  EXPECT_TRUE(std::isnan(r.std_errors[0]));
  EXPECT_EQ(r.fixed_mask, 1u);
  EXPECT_EQ(r.n_params, 1);
  EXPECT_EQ(r.se_method, c.absolute ? "wls_absolute" : "wls_wald");
  // The solver stops at a relative cost excess <= ftol = 1e-10 (fitting/least_squares.h): for a
  // quadratic cost that is an estimate within sqrt(2e-10 chi^2) ~ 1e-4 SE of r_hat (chi^2 ~ N = 41);
  // 1e-3 SE leaves a factor 10. SE and chi^2 depend on r only through chi^2 (relative change 1e-10 at
  // that distance): 1e-6 relative is far above rounding and far below any convention error
  // (a wrong dof changes SE_scaled by 1.2 %, a wrong scale by the factor sqrt(chi2/(N-1))).
  EXPECT_NEAR(r.params[1], r_hat, 1e-3 * se_abs);
  EXPECT_NEAR(r.chi2, chi2, 1e-6 * chi2);
  const double se = c.absolute ? se_abs : se_scaled;
  EXPECT_NEAR(r.std_errors[1], se, 1e-6 * se);
  // AIC on the weighted chi^2 with p = 1: absolute sigma: -2 ln L = chi^2 + const, k = p; scaled:
  // N ln(chi^2/N) with the common sigma scale estimated, k = p + 1.
  const double kk = c.absolute ? 1.0 : 2.0;
  const double aic = c.absolute ? chi2 + 2 * kk : n * std::log(chi2 / n) + 2 * kk;
  EXPECT_NEAR(r.aicc, aic + 2 * kk * (kk + 1) / (n - kk - 1), 1e-6 * std::abs(aic));
  EXPECT_NEAR(r.bic, (c.absolute ? chi2 : n * std::log(chi2 / n)) + kk * std::log(n), 1e-6 * std::abs(aic));
}

INSTANTIATE_TEST_SUITE_P(Cases, WeightedKnownAnswer,
                         ::testing::Values(KnownAnswerCase{"rising_scaled", 0.002, 0.008, 0.2, false},
                                           KnownAnswerCase{"rising_absolute", 0.002, 0.008, 0.2, true},
                                           KnownAnswerCase{"constant_absolute", 0.01, 0.0, 0.35, true},
                                           KnownAnswerCase{"falling_scaled", 0.03, -0.025, 0.1, false}),
                         [](const auto& tp) { return std::string(tp.param.name); });

// Unit sigmas reproduce the unweighted fit exactly (same residuals, same scaled covariance), and a
// common factor on every sigma changes neither the estimate nor the scaled SE (only relative sizes
// matter with scale_covar), while the absolute SE scales with it.
TEST(WeightedFit, UnitSigmaIsOlsAndACommonFactorOnlyMovesTheAbsoluteSe) {
  FitTarget target = noisy_target("weibull", 10.0, 61, 3);
  const FitResult ols = fit_one("weibull", target, {});
  FitTarget unit = target;
  unit.curves[0].sigma.assign(unit.curves[0].t_s.size(), 1.0);
  const FitResult wls = fit_one("weibull", unit, {});
  ASSERT_EQ(ols.status, FitStatus::ok) << ols.message;
  ASSERT_EQ(wls.status, FitStatus::ok) << wls.message;
  // Same problem, same starts: agreement to the solver tolerance (1e-9 relative is 10x above the
  // ftol-induced spread of ~1e-4 SE with SE/value ~ 1e-2).
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(wls.params[i], ols.params[i], 1e-9 * std::abs(ols.params[i]));
    EXPECT_NEAR(wls.std_errors[i], ols.std_errors[i], 1e-6 * ols.std_errors[i]);
  }
  EXPECT_NEAR(wls.chi2, ols.sse, 1e-9 * ols.sse);
  FitTarget scaled = target;
  scaled.curves[0].sigma.assign(scaled.curves[0].t_s.size(), 0.02);
  FitOptions abs_opt;
  abs_opt.absolute_sigma = true;
  const FitResult s1 = fit_one("weibull", scaled, {}), s2 = fit_one("weibull", scaled, abs_opt);
  // The scaled problem takes its own solver path (cost x 2500): estimates agree to ~1e-4 SE, which
  // moves an SE by ~1e-6 relative; 1e-4 relative still separates the conventions, which differ by the
  // factor sqrt(reduced chi^2) ~ 0.01/0.02 = 0.5.
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(s1.std_errors[i], ols.std_errors[i], 1e-4 * ols.std_errors[i]);
    // Absolute SE = SE_scaled / sqrt(reduced chi^2) with reduced chi^2 = SSE/(N-p)/0.02^2.
    const double red = s1.chi2 / (s1.n_points - s1.n_params);
    EXPECT_NEAR(s2.std_errors[i], s1.std_errors[i] / std::sqrt(red), 1e-4 * s2.std_errors[i]);
  }
}

// ---- Weights matter: precise early samples follow k = 1, imprecise late samples a slower k = 0.5 -----
// first_order (one rate) cannot follow both: R = e^{-t} for t < 1 s (sigma 0.001), then
// e^{-1} e^{-0.5 (t - 1)} (sigma 0.1), 61 samples on [0, 6] s. Unweighted, the late samples (5/6 of
// the points) pull k to 0.80 (grid search over k); with the precision ratio 1e4 the weighted fit
// follows the precise samples: k_w = 1.000 (grid). Asserted: k_w within 2 % of 1, k_u within
// [0.75, 0.85], so k_w - k_u ~ 0.2 in the expected direction. The misfit is by design (RMSE 0.06 on
// the weighted fit), so the poor_fit threshold is lifted.
TEST(WeightedFit, PreciseSamplesDominateAndMoveTheEstimateTheExpectedWay) {
  Curve cv;
  cv.initial = 1.0;
  cv.label = "mixed";
  for (int i = 0; i <= 60; ++i) {
    const double t = 0.1 * i;
    const bool early = t < 1.0 - 1e-9;
    cv.t_s.push_back(t);
    cv.remaining.push_back(early ? std::exp(-t) : std::exp(-1.0) * std::exp(-0.5 * (t - 1.0)));
    cv.sigma.push_back(early ? 0.001 : 0.1);
  }
  FitTarget unweighted, weighted;
  weighted.curves.push_back(cv);
  cv.sigma.clear();
  unweighted.curves.push_back(cv);
  FitOptions opt;
  opt.poor_fit_rmse = 0.2;
  const FitResult u = fit_one("first_order", unweighted, opt), w = fit_one("first_order", weighted, opt);
  ASSERT_TRUE(usable(u.status)) << u.message;
  ASSERT_TRUE(usable(w.status)) << w.message;
  EXPECT_NEAR(w.params[0], 1.0, 0.02);
  EXPECT_NEAR(u.params[0], 0.80, 0.05);
  EXPECT_GT(w.params[0] - u.params[0], 0.1);
  EXPECT_TRUE(w.weighted);
  EXPECT_FALSE(u.weighted);
  EXPECT_EQ(u.se_method, "ols_wald");
}

// Duplicate times merge by inverse-variance weighting: two samples at one time with sigmas s1, s2
// fit exactly like one sample at their weighted mean with sigma (1/s1^2 + 1/s2^2)^-1/2 (same chi^2
// up to a parameter-free constant, so the same estimate and SE).
TEST(WeightedFit, DuplicateTimesMergeByInverseVariance) {
  FitTarget base = noisy_target("first_order", 8.0, 33, 5);
  Curve& c = base.curves[0];
  c.sigma.assign(c.t_s.size(), 0.01);
  FitTarget dup = base, merged = base;
  const std::size_t j = 10;
  const double a = c.remaining[j] + 0.02, s_dup = 0.03;
  dup.curves[0].t_s.push_back(c.t_s[j]);
  dup.curves[0].remaining.push_back(a);
  dup.curves[0].sigma.push_back(s_dup);
  const double p1 = 1 / (0.01 * 0.01), p2 = 1 / (s_dup * s_dup);
  merged.curves[0].remaining[j] = (p1 * c.remaining[j] + p2 * a) / (p1 + p2);
  merged.curves[0].sigma[j] = 1 / std::sqrt(p1 + p2);
  const FitResult rd = fit_one("first_order", dup, {}), rm = fit_one("first_order", merged, {});
  FitOptions abs_opt;
  abs_opt.absolute_sigma = true;
  const FitResult ad = fit_one("first_order", dup, abs_opt), am = fit_one("first_order", merged, abs_opt);
  ASSERT_TRUE(usable(rd.status) && usable(rm.status));
  // Same optimum: the two solves stop within ~1e-4 SE of it (ftol 1e-10), so 1e-3 SE; the absolute
  // SE does not depend on chi^2, only on J at the estimate (relative change ~1e-6 there): 1e-5.
  EXPECT_NEAR(rd.params[0], rm.params[0], 1e-3 * am.std_errors[0]);
  EXPECT_NEAR(ad.std_errors[0], am.std_errors[0], 1e-5 * am.std_errors[0]);
  EXPECT_EQ(rd.n_points, rm.n_points);
}

TEST(WeightedFit, BadSigmaIsBadInput) {
  const ModelInfo& m = find_model("first_order");
  const FitTarget ok = testing::make_target(m, m.example_params, testing::time_grid(8.0, 33));
  for (double bad : {0.0, -0.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    FitTarget t = ok;
    t.curves[0].sigma.assign(t.curves[0].t_s.size(), 0.01);
    t.curves[0].sigma[5] = bad;
    const FitResult r = fit_one("first_order", t, {});
    EXPECT_EQ(r.status, FitStatus::bad_input) << bad;
    EXPECT_NE(r.message.find("sigma"), std::string::npos) << r.message;
  }
  FitTarget shorter = ok;
  shorter.curves[0].sigma.assign(3, 0.01);
  EXPECT_EQ(fit_one("first_order", shorter, {}).status, FitStatus::bad_input);
}

// ---- Held parameters ---------------------------------------------------------------------------------
// Noise-free Weibull data with n held at its true value: tau is recovered to 1e-6 relative (the
// recovery target of fit_test.cpp), n comes back exactly as given with no SE, p drops by one.
TEST(FixedParams, HoldingTheTrueValueRecoversTheOthers) {
  const ModelInfo& m = find_model("weibull");
  const FitTarget target = testing::make_target(m, m.example_params, testing::time_grid());
  FitOptions opt;
  opt.fixed = {{"weibull", "n", 0.7}};
  const FitResult r = fit_one("weibull", target, opt);
  ASSERT_EQ(r.status, FitStatus::ok) << r.message;
  EXPECT_NEAR(r.params[0], 3.0, 3e-6);
  EXPECT_EQ(r.params[1], 0.7);
  EXPECT_TRUE(std::isfinite(r.std_errors[0]));
  EXPECT_TRUE(std::isnan(r.std_errors[1]));
  EXPECT_EQ(r.fixed_mask, 2u);
  EXPECT_EQ(r.n_params, 1);
  EXPECT_EQ(r.bound_mask, 0u);
  // Correlations involving the held parameter are undefined.
  EXPECT_TRUE(std::isnan(r.correlation[1]));
  EXPECT_TRUE(std::isnan(r.correlation[3]));
}

// Coupled parameterisations: two_population k_slow = k_fast exp(-exp(q1)); holding k_fast (its own
// coordinate) leaves phi and k_slow free, holding both rates leaves phi. Noise-free data: recovery to
// 1e-6 relative as in fit_test.cpp.
TEST(FixedParams, CoupledParametersCanBeHeldTogether) {
  const ModelInfo& m = find_model("two_population");
  const FitTarget target = testing::make_target(m, m.example_params, testing::time_grid());
  FitOptions one, both;
  one.fixed = {{"two_population", "k_fast_per_s", 1.5}};
  both.fixed = {{"two_population", "k_slow_per_s", 0.15}, {"two_population", "k_fast_per_s", 1.5}};
  const FitResult r1 = fit_one("two_population", target, one), r2 = fit_one("two_population", target, both);
  ASSERT_EQ(r1.status, FitStatus::ok) << r1.message;
  ASSERT_EQ(r2.status, FitStatus::ok) << r2.message;
  EXPECT_NEAR(r1.params[0], 0.6, 6e-7);
  EXPECT_NEAR(r1.params[2], 0.15, 1.5e-7);
  EXPECT_EQ(r1.n_params, 2);
  EXPECT_NEAR(r2.params[0], 0.6, 6e-7);
  EXPECT_EQ(r2.params[1], 1.5);
  EXPECT_EQ(r2.params[2], 0.15);
  EXPECT_EQ(r2.n_params, 1);
  EXPECT_EQ(r2.fixed_mask, 6u);
}

// p, dof, AICc and BIC: the same noisy data, free and with n held; each AICc matches
// N ln(SSE/N) + 2k + 2k(k+1)/(N-k-1) with k = p + 1 and p = 2 resp. 1.
TEST(FixedParams, HeldParametersAreNotCountedInP) {
  FitTarget target = noisy_target("weibull", 10.0, 81, 9);
  FitOptions opt;
  opt.fixed = {{"weibull", "n", 0.7}};
  const FitResult free_fit = fit_one("weibull", target, {}), held = fit_one("weibull", target, opt);
  ASSERT_TRUE(usable(free_fit.status) && usable(held.status));
  EXPECT_EQ(free_fit.n_params, 2);
  EXPECT_EQ(held.n_params, 1);
  EXPECT_EQ(free_fit.n_points, held.n_points);
  for (const FitResult* r : {&free_fit, &held}) {
    const double n = r->n_points, k = r->n_params + 1.0;
    const double aic = n * std::log(r->sse / n) + 2 * k;
    EXPECT_NEAR(r->aicc, aic + 2 * k * (k + 1) / (n - k - 1), 1e-9 * std::abs(aic));
    EXPECT_NEAR(r->bic, n * std::log(r->sse / n) + k * std::log(n), 1e-9 * std::abs(aic));
  }
  // Holding n at a value other than the optimum can only raise the SSE.
  EXPECT_GE(held.sse, free_fit.sse * (1 - 1e-9));
}

// Every parameter held: the model is evaluated, dof = N, no SEs.
TEST(FixedParams, HoldingEveryParameterEvaluatesTheModel) {
  FitTarget target = noisy_target("first_order", 8.0, 41, 2);
  FitOptions opt;
  opt.fixed = {{"first_order", "k_per_s", 0.45}};
  const FitResult r = fit_one("first_order", target, opt);
  ASSERT_TRUE(usable(r.status)) << r.message;
  EXPECT_EQ(r.params[0], 0.45);
  EXPECT_EQ(r.n_params, 0);
  EXPECT_EQ(r.se_method, "none");
  double sse = 0;
  for (std::size_t i = 0; i < target.curves[0].t_s.size(); ++i) {
    const double e = std::exp(-0.45 * target.curves[0].t_s[i]) - target.curves[0].remaining[i];
    sse += e * e;
  }
  EXPECT_NEAR(r.sse, sse, 1e-12 * sse);  // evaluation only: rounding
  const double n = r.n_points;
  EXPECT_NEAR(r.aicc, n * std::log(sse / n) + 2 + 4 / (n - 2), 1e-9 * n);  // k = 0 + 1
}

struct BadFix {
  const char* name;
  std::vector<FixedParam> fixed;
  std::vector<std::string> models;
  std::size_t bad_index;
  const char* says;
};

class FixedParamErrors : public ::testing::TestWithParam<BadFix> {};

TEST_P(FixedParamErrors, AreRefusedBeforeFittingWithTheReason) {
  const BadFix& b = GetParam();
  std::size_t bad = 99;
  const std::string why = check_fixed_params(b.fixed, b.models, &bad);
  EXPECT_NE(why.find(b.says), std::string::npos) << why;
  EXPECT_EQ(bad, b.bad_index);
  const ModelInfo& m = find_model("weibull");
  FitOptions opt;
  opt.fixed = b.fixed;
  EXPECT_THROW(fit_models(testing::make_target(m, m.example_params, testing::time_grid()), b.models, opt),
               std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, FixedParamErrors,
    ::testing::Values(BadFix{"unknown_model", {{"weibul", "n", 1.0}}, {"weibull"}, 0, "unknown model 'weibul'"},
                      BadFix{"unknown_param", {{"weibull", "k", 1.2}}, {"weibull"}, 0, "has no parameter 'k'"},
                      BadFix{"not_fitted", {{"weibull", "n", 1.0}}, {"first_order"}, 0, "not among the models"},
                      BadFix{"twice", {{"weibull", "n", 1.0}, {"weibull", "n", 2.0}}, {"weibull"}, 1, "fixed twice"},
                      BadFix{"not_finite", {{"weibull", "n", std::numeric_limits<double>::infinity()}}, {"weibull"}, 0, "not a finite number"},
                      BadFix{"above_range", {{"first_order", "k_per_s", 1.0}, {"weibull", "n", 7.5}},
                             {"first_order", "weibull"}, 1, "outside the model's range [0.1, 5]"},
                      BadFix{"negative_rate", {{"weibull", "tau_s", -2.0}}, {"weibull"}, 0, "outside the model's range"},
                      BadFix{"coupled", {{"two_population", "k_slow_per_s", 0.1}}, {"two_population"}, 0,
                             "couples the fixed parameter(s) with k_fast_per_s"},
                      BadFix{"order_violated",
                             {{"two_population", "k_fast_per_s", 0.1}, {"two_population", "k_slow_per_s", 0.3}},
                             {"two_population"}, 0, "outside the model's range"}),
    [](const auto& tp) { return std::string(tp.param.name); });

}  // namespace
}  // namespace sievebench::fitting
