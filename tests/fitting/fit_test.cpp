// The fit over the whole registry: exact recovery from noise-free data (automatic starts), statuses
// for degenerate input (never a crash), determinism, invariances, Poisson path, fit-csv helper.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fitting/model_registry.h"
#include "tests/fitting/synthetic.h"

namespace sievebench::fitting {
namespace {

FitResult fit_one(const std::string& model, const FitTarget& target, int curve = 0, FitOptions opt = {}) {
  const ModelInfo& m = find_model(model);
  return m.fit(target, m.joint ? -1 : curve, opt);
}

class FittingRecovery : public ::testing::TestWithParam<std::string> {};

// Noise-free data from the example parameters: the automatic start + multi-start must reach them to
// 1e-6 relative (the brief's target; the optimiser tolerances 1e-10..1e-12 give far better), with a
// usable status, R^2 = 1 and RMSE ~ 0.
TEST_P(FittingRecovery, NoiseFreeRecoveryToOnePpm) {
  const ModelInfo& m = find_model(GetParam());
  const FitTarget target = testing::make_target(m, m.example_params, testing::time_grid());
  const FitResult r = fit_one(m.name, target);
  ASSERT_EQ(r.status, FitStatus::ok) << r.message;
  for (int i = 0; i < m.n_params; ++i)
    EXPECT_NEAR(r.params[i], m.example_params[i], 1e-6 * std::abs(m.example_params[i])) << m.param_names[i];
  EXPECT_LT(r.rmse, 1e-8);
  EXPECT_GT(r.n_starts, 0);
  EXPECT_GE(r.n_starts_best, 1);
}

// Same, from a second parameter set obtained by scaling every rate by 3 (time by 1/3): the starts are
// data-driven, so nothing is tuned to the example values.
TEST_P(FittingRecovery, RecoveryAfterTimeRescaling) {
  const ModelInfo& m = find_model(GetParam());
  std::vector<double> t = testing::time_grid();
  for (double& v : t) v /= 3.0;
  const FitTarget target = testing::make_target(m, m.example_params, testing::time_grid());
  FitTarget fast = target;
  for (Curve& c : fast.curves) c.t_s = t;
  const FitResult a = fit_one(m.name, target);
  const FitResult b = fit_one(m.name, fast);
  ASSERT_EQ(a.status, FitStatus::ok) << a.message;
  ASSERT_EQ(b.status, FitStatus::ok) << b.message;
  for (int i = 0; i < m.n_params; ++i) {
    const std::string& n = m.param_names[i];
    const bool is_rate = n.find("per_s") != std::string::npos && n != "c_per_s_pow_b";
    const bool is_time = n.size() > 2 && n.substr(n.size() - 2) == "_s" && !is_rate;
    const double expect = is_rate ? 3.0 * a.params[i] : is_time ? a.params[i] / 3.0 : a.params[i];
    if (n == "c_per_s_pow_b") continue;  // c scales as 3^b
    EXPECT_NEAR(b.params[i], expect, 1e-6 * std::abs(expect)) << n;
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, FittingRecovery, ::testing::ValuesIn([] {
                           std::vector<std::string> v;
                           for (const ModelInfo& m : registry()) v.push_back(m.name);
                           return v;
                         }()),
                         [](const auto& pinfo) { return pinfo.param; });

FitTarget single(std::vector<double> t, std::vector<double> w) {
  FitTarget target;
  target.curves.push_back(curve_from_remaining(std::move(t), std::move(w), "c"));
  return target;
}

FitTarget first_order_target(double k = 0.4) {
  std::vector<double> t = testing::time_grid(), w;
  for (double ti : t) w.push_back(2.5 * std::exp(-k * ti));  // a mass, W0 = 2.5 kg
  return single(t, w);
}

std::vector<FitResult> fit_all(const FitTarget& target) {
  std::vector<std::string> names;
  for (const ModelInfo& m : registry()) names.push_back(m.name);
  return fit_models(target, names);
}

// Every degenerate input yields its documented status for EVERY model, and no model crashes.
void expect_all(const FitTarget& target, FitStatus expected, const char* what) {
  for (const FitResult& r : fit_all(target)) {
    if (r.curve_index == -1) continue;  // joint model: bad_input (no geometry), checked separately
    EXPECT_EQ(r.status, expected) << what << ": " << r.model << " got " << to_string(r.status) << " (" << r.message << ")";
    EXPECT_FALSE(r.message.empty());
  }
}

TEST(FittingDegenerate, FlatCurveIsNoPassage) {
  std::vector<double> t = testing::time_grid();
  expect_all(single(t, std::vector<double>(t.size(), 1.0)), FitStatus::no_passage, "flat");
}

TEST(FittingDegenerate, EverythingPassedAtFirstSampleIsInstantPassage) {
  std::vector<double> t = testing::time_grid(), w(t.size(), 0.0);
  w[0] = 1.0;
  expect_all(single(t, w), FitStatus::instant_passage, "instant");
}

TEST(FittingDegenerate, NonFiniteValuesAreBadInput) {
  FitTarget a = first_order_target();
  a.curves[0].remaining[17] = std::numeric_limits<double>::quiet_NaN();
  expect_all(a, FitStatus::bad_input, "NaN");
  FitTarget b = first_order_target();
  b.curves[0].t_s[3] = std::numeric_limits<double>::infinity();
  expect_all(b, FitStatus::bad_input, "inf");
}

TEST(FittingDegenerate, AllZeroMassIsBadInput) {
  std::vector<double> t = testing::time_grid();
  expect_all(single(t, std::vector<double>(t.size(), 0.0)), FitStatus::bad_input, "zero");
  const FitResult r = fit_models(single(t, std::vector<double>(t.size(), 0.0)), {"weibull"}).front();
  EXPECT_NE(r.message.find("all-zero"), std::string::npos) << r.message;
}

TEST(FittingDegenerate, FewerPointsThanParametersIsTooFewPoints) {
  expect_all(single({0.0, 1.0}, {1.0, 0.5}), FitStatus::too_few_points, "2 points");
  expect_all(single({}, {}), FitStatus::too_few_points, "0 points");
}

TEST(FittingDegenerate, LengthMismatchAndNegativeValuesAreBadInput) {
  expect_all(single({0.0, 1.0, 2.0}, {1.0, 0.5}), FitStatus::bad_input, "mismatch");
  FitTarget neg = first_order_target();
  neg.curves[0].remaining[40] = -0.1;
  expect_all(neg, FitStatus::bad_input, "negative");
}

// A 10 % step back up (mass returning to the deck) is non_monotone ...
TEST(FittingDegenerate, LargeRiseIsNonMonotone) {
  FitTarget a = first_order_target();
  for (std::size_t i = 150; i < a.curves[0].remaining.size(); ++i) a.curves[0].remaining[i] += 0.25;  // 10 % of W0
  expect_all(a, FitStatus::non_monotone, "jump");
}

// ... while small i.i.d. noise (sigma = 0.5 % of W0) making the curve non-monotone is fitted normally.
TEST(FittingDegenerate, NonMonotoneNoiseIsFittedNormally) {
  FitTarget a = first_order_target();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 0.005 * 2.5);
  for (std::size_t i = 1; i < a.curves[0].remaining.size(); ++i) a.curves[0].remaining[i] += nd(rng);
  const FitResult r = fit_models(a, {"first_order"}).front();
  EXPECT_EQ(r.status, FitStatus::ok) << r.message;
  // i.i.d. noise, N = 300: SE(k)/k ~ 1 %, so 5 % is > 4 SE.
  EXPECT_NEAR(r.params[0], 0.4, 0.02);
}

// Unsorted times with a duplicate are sorted and merged: same estimate as the clean curve.
TEST(FittingDegenerate, UnsortedAndDuplicateTimes) {
  FitTarget a = first_order_target();
  Curve& c = a.curves[0];
  std::swap(c.t_s[10], c.t_s[200]);
  std::swap(c.remaining[10], c.remaining[200]);
  c.t_s.push_back(c.t_s[5]);
  c.remaining.push_back(c.remaining[5]);
  const FitResult r = fit_models(a, {"first_order"}).front();
  ASSERT_EQ(r.status, FitStatus::ok) << r.message;
  EXPECT_NEAR(r.params[0], 0.4, 1e-8);
  EXPECT_EQ(r.n_points, testing::kSamples);
}

// Exact first-order data: first_order_residue drives R_inf to its lower bound (logit -10, R_inf =
// 4.5e-5); k then absorbs that floor, biased by O(R_inf_min / mean R) ~ 1e-4 relative, hence 1e-3.
TEST(FittingDegenerate, ParameterAtBoundIsReported) {
  const FitResult r = fit_models(first_order_target(), {"first_order_residue"}).front();
  EXPECT_EQ(r.status, FitStatus::at_bound) << r.message;
  EXPECT_EQ(r.bound_mask, 2u);
  EXPECT_TRUE(std::isnan(r.std_errors[1]));
  EXPECT_NEAR(r.params[0], 0.4, 4e-4);
}

TEST(FittingDegenerate, JointModelWithoutGeometryIsBadInput) {
  const FitResult r = fit_models(first_order_target(), {"gaudin_trials"}).front();
  EXPECT_EQ(r.status, FitStatus::bad_input);
  EXPECT_NE(r.message.find("deck"), std::string::npos) << r.message;
}

TEST(FittingDegenerate, PoissonWithoutCountsIsBadInput) {
  FitOptions o;
  o.error_model = ErrorModel::poisson_increments;
  const FitResult r = fit_models(first_order_target(), {"weibull"}, o).front();
  EXPECT_EQ(r.status, FitStatus::bad_input);
  EXPECT_NE(r.message.find("remaining_count"), std::string::npos) << r.message;
}

// Nothing reaches stderr for any degenerate input, even without silence_logging(): Ceres is never
// handed data it would warn about (docs/fitting.md §3 pitfalls 1-3).
TEST(FittingDegenerate, NoStderrOutputForDegenerateInputs) {
  std::vector<double> t = testing::time_grid();
  std::vector<FitTarget> targets{single(t, std::vector<double>(t.size(), 1.0)),
                                 single(t, std::vector<double>(t.size(), 0.0)), single({0.0, 1.0}, {1.0, 0.5})};
  FitTarget nan = first_order_target();
  nan.curves[0].remaining[3] = std::numeric_limits<double>::quiet_NaN();
  targets.push_back(nan);
  ::testing::internal::CaptureStderr();
  for (const FitTarget& x : targets) fit_all(x);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// Poisson increment fit on seeded counting data (N0 = 5000 particles, Weibull example): usable, SEs
// from the Fisher information, estimates within 4 SE of the truth (|z| > 4 has probability 6e-5: a
// failure is a regression), predictive error available.
TEST(FittingBehaviour, PoissonFitOnCountingData) {
  const ModelInfo& m = find_model("weibull");
  std::mt19937_64 rng(11);
  const FitTarget x = testing::make_counting_target(m, m.example_params, testing::time_grid(), 5000, rng);
  FitOptions o;
  o.error_model = ErrorModel::poisson_increments;
  const FitResult r = fit_models(x, {"weibull"}, o).front();
  ASSERT_EQ(r.status, FitStatus::ok) << r.message;
  EXPECT_EQ(r.se_method, "poisson_fisher");
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(std::isfinite(r.std_errors[i]));
    EXPECT_NEAR(r.params[i], m.example_params[i], 4.0 * r.std_errors[i]) << m.param_names[i];
  }
  EXPECT_TRUE(std::isfinite(r.pred_rmse));
  EXPECT_TRUE(std::isfinite(r.aicc));
}

// Identical input -> identical output (seeded multi-start, single-threaded Ceres).
TEST(FittingBehaviour, Deterministic) {
  FitTarget a = first_order_target();
  std::mt19937_64 rng(3);
  testing::add_gaussian_noise(a, 0.01, rng);
  const std::vector<FitResult> x = fit_all(a), y = fit_all(a);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].status, y[i].status);
    for (std::size_t k = 0; k < x[i].params.size(); ++k)
      if (!std::isnan(x[i].params[k])) {
        EXPECT_EQ(x[i].params[k], y[i].params[k]) << x[i].model;
      }
    if (!std::isnan(x[i].sse)) {
      EXPECT_EQ(x[i].sse, y[i].sse);
    }
  }
}

// Mass scaling W -> c W leaves every fit unchanged (normalised by W0).
TEST(FittingBehaviour, MassScaleInvariance) {
  FitTarget a = first_order_target();
  std::mt19937_64 rng(5);
  testing::add_gaussian_noise(a, 0.01, rng);
  FitTarget b = a;
  for (double& v : b.curves[0].remaining) v *= 1000.0;
  const FitResult ra = fit_models(a, {"weibull"}).front(), rb = fit_models(b, {"weibull"}).front();
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(ra.params[i], rb.params[i], 1e-8 * std::abs(ra.params[i]));
}

// Metrics on an exact first-order curve: t50/t90 errors ~ 0 (interpolation error of the observed t_x
// on a 1/30 s grid: |d2R/dt2| dt^2/8 / |dR/dt| ~ 2e-5 relative), predictive error ~ 0, AICc finite.
TEST(FittingBehaviour, MetricsOnExactData) {
  const FitResult r = fit_models(first_order_target(), {"first_order"}).front();
  ASSERT_EQ(r.status, FitStatus::ok);
  EXPECT_NEAR(r.t50_rel_err, 0.0, 1e-4);
  EXPECT_NEAR(r.t90_rel_err, 0.0, 1e-4);
  EXPECT_NEAR(r.pred_rmse, 0.0, 1e-8);
  EXPECT_NEAR(r.pred_t90_rel_err, 0.0, 1e-4);
  EXPECT_TRUE(std::isfinite(r.aicc));
  EXPECT_NEAR(r.r2, 1.0, 1e-12);
  EXPECT_EQ(r.se_method, "ols_wald");
}

// A wrong model on clearly non-first-order data is flagged relative to the best model on the curve.
TEST(FittingBehaviour, RelativePoorFit) {
  const ModelInfo& tp = find_model("two_population");
  FitTarget a = testing::make_target(tp, {0.5, 4.0, 0.05}, testing::time_grid());
  const std::vector<FitResult> rs = fit_models(a, {"first_order", "two_population"});
  EXPECT_EQ(rs[0].status, FitStatus::poor_fit) << rs[0].rmse << " " << rs[1].rmse;
  EXPECT_EQ(rs[1].status, FitStatus::ok) << rs[1].message;
}

// fit_models: one result per (single-curve model, curve); joint models once over classes with a
// diameter; the mass-combined undersize curve (no diameter) is fitted by single-curve models only.
TEST(FittingBehaviour, FitModelsLayoutAndUndersize) {
  const ModelInfo& g = find_model("gaudin_trials");
  FitTarget target = testing::make_target(g, g.example_params, testing::time_grid());
  for (Curve& c : target.curves) for (double& v : c.remaining) v *= 0.2;  // masses, 0.2 kg per class
  for (Curve& c : target.curves) c.initial = 0.2;
  target.curves.push_back(combine_by_mass(target.curves));
  const std::vector<FitResult> rs = fit_models(target, {"first_order", "gaudin_trials"});
  ASSERT_EQ(rs.size(), 5u);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(rs[static_cast<std::size_t>(c)].curve_index, c);
  EXPECT_EQ(rs[4].curve_index, -1);
  EXPECT_EQ(rs[4].status, FitStatus::ok) << rs[4].message;
  EXPECT_EQ(rs[4].n_points, 3 * testing::kSamples);
  EXPECT_NEAR(rs[4].params[0], g.example_params[0], 1e-6 * g.example_params[0]);
  EXPECT_EQ(rs[3].curve_label, "undersize");
}

TEST(FittingBehaviour, FitRemainingCurvesAutoDetectsUnits) {
  std::vector<double> t = testing::time_grid();
  std::vector<double> a, b;
  for (double ti : t) { a.push_back(0.3 * std::exp(-0.5 * ti)); b.push_back(0.1 * std::exp(-0.1 * ti)); }
  const std::vector<FitResult> mass = fit_remaining_curves(t, {a, b}, {"fine", "coarse"}, {"first_order"});
  ASSERT_EQ(mass.size(), 3u);  // two classes + undersize
  EXPECT_NEAR(mass[0].params[0], 0.5, 1e-7);
  EXPECT_NEAR(mass[1].params[0], 0.1, 1e-7);
  EXPECT_EQ(mass[2].curve_label, "undersize");
  for (double& v : a) v /= 0.3;
  for (double& v : b) v /= 0.1;
  const std::vector<FitResult> frac = fit_remaining_curves(t, {a, b}, {"fine", "coarse"}, {"first_order"});
  ASSERT_EQ(frac.size(), 2u);  // fractions cannot be combined by mass
  EXPECT_NEAR(frac[0].params[0], 0.5, 1e-7);
}

TEST(FittingCurveHelpers, CombineByMassWeightsByInitialMass) {
  Curve a = curve_from_remaining({0, 1, 2}, {2.0, 1.0, 0.5}, "a");
  Curve b = curve_from_remaining({0, 1, 2}, {1.0, 1.0, 1.0}, "b");
  const Curve u = combine_by_mass({a, b});
  EXPECT_DOUBLE_EQ(u.initial, 3.0);
  EXPECT_DOUBLE_EQ(u.remaining[1], 2.0);
  Curve c = curve_from_remaining({0, 1, 3}, {1, 1, 1}, "c");
  EXPECT_THROW(combine_by_mass({a, c}), std::invalid_argument);
  EXPECT_TRUE(looks_like_fraction({1.0, 0.5}));
  EXPECT_FALSE(looks_like_fraction({2.0, 0.5}));
}

TEST(FittingCurveHelpers, ObservedPassageTimeInterpolates) {
  EXPECT_DOUBLE_EQ(observed_passage_time({0, 1, 2}, {1.0, 0.6, 0.4}, 0.5), 1.5);
  EXPECT_TRUE(std::isnan(observed_passage_time({0, 1}, {1.0, 0.8}, 0.5)));
}

}  // namespace
}  // namespace sievebench::fitting
