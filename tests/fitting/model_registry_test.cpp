// Model functions over the whole registry (value-parameterised: a new registry row is covered with no
// test edits): R(0) = 1, monotone, bounded; autodiff gradient = central differences; parameter maps
// round-trip; special limits (n -> 1, k1 -> k2, Ferrara-Preti closed form).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fitting/model_registry.h"
#include "tests/fitting/synthetic.h"

namespace sievebench::fitting {
namespace {

using testing::example_infos;

class FittingEveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  const ModelInfo& m() const { return find_model(GetParam()); }
};

std::vector<std::string> all_names() {
  std::vector<std::string> v;
  for (const ModelInfo& m : registry()) v.push_back(m.name);
  return v;
}

TEST_P(FittingEveryModel, MetadataIsComplete) {
  EXPECT_EQ(m().param_names.size(), static_cast<std::size_t>(m().n_params));
  EXPECT_EQ(m().example_params.size(), static_cast<std::size_t>(m().n_params));
  EXPECT_FALSE(m().equation.empty());
  EXPECT_FALSE(m().reference.empty());
  for (int i = 0; i < m().n_params; ++i) EXPECT_LT(m().lower_internal[i], m().upper_internal[i]);
}

// to_user(to_internal(u)) = u to round-off; the example lies strictly inside the internal bounds.
TEST_P(FittingEveryModel, ParameterMapsRoundTrip) {
  const std::vector<double> q = m().to_internal(m().example_params);
  const std::vector<double> u = m().to_user(q);
  for (int i = 0; i < m().n_params; ++i) {
    EXPECT_NEAR(u[i], m().example_params[i], 1e-12 * std::abs(m().example_params[i]));
    EXPECT_GT(q[i], m().lower_internal[i]);
    EXPECT_LT(q[i], m().upper_internal[i]);
  }
}

// R(0) = 1 exactly; non-increasing and within [0, 1] on the test window (power law: on its window).
TEST_P(FittingEveryModel, ResidualFractionIsAMonotoneFraction) {
  const std::vector<double> q = m().to_internal(m().example_params);
  for (const CurveInfo& ci : example_infos(m())) {
    EXPECT_DOUBLE_EQ(m().predict_internal(q.data(), 0.0, ci), 1.0);
    double prev = 1.0;
    for (double t : testing::time_grid()) {
      const double r = m().predict_internal(q.data(), t, ci);
      if (m().windowed && 1.0 - r > 0.3) break;
      EXPECT_LE(r, prev + 1e-15) << "t = " << t;
      EXPECT_GE(r, 0.0);
      prev = r;
    }
  }
}

// Autodiff gradient dR/dq vs central differences, h = 1e-6 (1 + |q|): truncation error O(h^2 R''')
// ~ 1e-12 and round-off ~ 1e-16/h = 1e-10, so 1e-7 absolute + 1e-6 relative is a safe two-sided band.
// Points include t = 0 (pitfall 1) and late times.
TEST_P(FittingEveryModel, AutodiffGradientMatchesCentralDifferences) {
  const std::vector<double> q0 = m().to_internal(m().example_params);
  const int p = m().n_params;
  for (const CurveInfo& ci : example_infos(m())) {
    for (double t : {0.0, 0.01, 0.5, 1.7, 4.0, 9.0}) {
      double v = 0;
      std::vector<double> g(static_cast<std::size_t>(p));
      m().gradient_internal(q0.data(), t, ci, &v, g.data());
      EXPECT_DOUBLE_EQ(v, m().predict_internal(q0.data(), t, ci));
      for (int k = 0; k < p; ++k) {
        std::vector<double> qp = q0, qm = q0;
        const double h = 1e-6 * (1.0 + std::abs(q0[k]));
        qp[k] += h;
        qm[k] -= h;
        const double num = (m().predict_internal(qp.data(), t, ci) - m().predict_internal(qm.data(), t, ci)) / (2 * h);
        EXPECT_NEAR(g[k], num, 1e-7 + 1e-6 * std::abs(num)) << "t = " << t << " param " << k;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, FittingEveryModel, ::testing::ValuesIn(all_names()),
                         [](const auto& pinfo) { return pinfo.param; });

TEST(FittingModelRegistry, UnknownModelNameListsValidOnes) {
  try {
    find_model("weibul");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown model 'weibul'"), std::string::npos);
    for (const ModelInfo& m : registry()) EXPECT_NE(what.find(m.name), std::string::npos) << m.name;
  }
  EXPECT_THROW(fit_models(FitTarget{}, {"first_order", "nope"}), std::invalid_argument);
}

// nth_order at n = 1 is exactly first order; at n = 1 +/- 1e-9 (series branch) it equals the closed
// form exp(-log1p(eps x)/eps) evaluated directly (accurate there: log1p has no cancellation) to 1e-15;
// and the closed form is continuous across the series switch |eps x| = 1e-4 (both branches ~1e-16).
TEST(FittingModelLimits, NthOrderTendsToFirstOrderSmoothly) {
  const ModelInfo& m = find_model("nth_order");
  EXPECT_NEAR(predict(m, {0.5, 1.0}, 3.0), std::exp(-1.5), 1e-15);
  for (double eps : {1e-9, -1e-9}) {
    const double r = predict(m, {0.5, 1.0 + eps}, 3.0);
    EXPECT_NEAR(r, std::exp(-std::log1p(eps * 1.5) / eps), 1e-15) << "eps = " << eps;
  }
  const double k = 0.5, t = 2.0, x = k * t;
  const double below = predict(m, {k, 1.0 + 0.99e-4 / x}, t), above = predict(m, {k, 1.0 + 1.01e-4 / x}, t);
  const double exact_b = std::exp(-std::log1p(0.99e-4) / (0.99e-4 / x));
  const double exact_a = std::exp(-std::log1p(1.01e-4) / (1.01e-4 / x));
  EXPECT_NEAR(below, exact_b, 1e-14);
  EXPECT_NEAR(above, exact_a, 1e-14);
  // n = 2 is the hyperbolic law R = 1/(1 + k t).
  EXPECT_NEAR(predict(m, {0.5, 2.0}, 4.0), 1.0 / 3.0, 1e-14);
}

// two_stage with k_fast -> k_slow tends to (1 + k t) e^(-k t); at a gap of 1e-3 the exact series form
// (k2 e^-k1t - k1 e^-k2t)/(k2 - k1) is reproduced to 1e-12 (cancellation in the naive form ~1e-13).
TEST(FittingModelLimits, TwoStageEqualRateLimit) {
  const ModelInfo& m = find_model("two_stage");
  const double k = 0.4, t = 3.0;
  const double lim = (1 + k * t) * std::exp(-k * t);
  EXPECT_NEAR(predict(m, {k, k * (1 + 1e-12)}, t), lim, 1e-12);
  const double k2 = k * 1.001;
  const double naive = (k2 * std::exp(-k * t) - k * std::exp(-k2 * t)) / (k2 - k);
  EXPECT_NEAR(predict(m, {k, k2}, t), naive, 1e-12);
}

// Ferrara-Preti implicit form against the Lambert-W value quoted in docs/screening-models.md §3: a = 5,
// kappa t = 0.5 gives R = 0.91727 (5 digits quoted, hence 1e-5); and the residual of
// ln R + a (R - 1) + kappa t is zero to round-off.
TEST(FittingModelLimits, FerraraPretiSolvesItsImplicitEquation) {
  const ModelInfo& m = find_model("ferrara_preti");
  const double r = predict(m, {0.5, 5.0}, 1.0);
  EXPECT_NEAR(r, 0.91727, 1e-5);
  for (double a : {0.01, 1.0, 5.0, 200.0})
    for (double kt : {0.0, 0.3, 2.0, 20.0}) {
      const double rr = predict(m, {1.0, a}, kt);
      EXPECT_NEAR(std::log(rr) + a * (rr - 1.0) + kt, 0.0, 1e-12 * (1.0 + kt + a)) << a << " " << kt;
    }
}

// gaudin_trials: p = ((a - d)/(a + w))^2 at m = 2, and R = (1 - p)^(nu t).
TEST(FittingModelLimits, GaudinTrialsGeometry) {
  const ModelInfo& m = find_model("gaudin_trials");
  const CurveInfo ci{0.004, 0.010, 0.002};
  const double p = std::pow((0.010 - 0.004) / 0.012, 2);
  EXPECT_NEAR(predict(m, {5.0, 2.0}, 1.3, ci), std::pow(1 - p, 5.0 * 1.3), 1e-14);
}

}  // namespace
}  // namespace sievebench::fitting
