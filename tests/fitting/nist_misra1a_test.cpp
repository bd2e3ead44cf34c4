// NIST StRD Misra1a known answer through the project's least-squares core (same Ceres settings and own
// SVD covariance as every model fit). Data and certified values vendored in data/misra1a.txt.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <ceres/autodiff_cost_function.h>

#include "fitting/least_squares.h"

namespace sievebench::fitting {
namespace {

struct Data {
  std::vector<double> x, y;
};

Data load() {
  Data d;
  std::ifstream in(std::string(SIEVEBENCH_SOURCE_DIR) + "/tests/fitting/data/misra1a.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double y = 0, x = 0;
    ss >> y >> x;
    d.y.push_back(y);
    d.x.push_back(x);
  }
  return d;
}

// y = b1 (1 - exp(-b2 x)): the "passed mass" form of first-order screening.
struct Misra1a {
  const Data* d;
  template <class T>
  bool operator()(const T* b, T* r) const {
    using std::exp;
    for (std::size_t i = 0; i < d->x.size(); ++i) r[i] = b[0] * (T(1.0) - exp(-b[1] * d->x[i])) - T(d->y[i]);
    return true;
  }
};

// Log relative error (LRE) as in Ceres' examples/nist.cc: -log10(|x - c|/|c|).
double lre(double x, double c) {
  const double e = std::abs(x - c) / std::abs(c);
  return e == 0 ? 16.0 : -std::log10(e);
}

constexpr double kB1 = 2.3894212918E+02, kB2 = 5.5015643181E-04;
constexpr double kSd1 = 2.7070075241E+00, kSd2 = 7.2668688436E-06;
constexpr double kRss = 1.2455138894E-01;

class FittingMisra1a : public ::testing::TestWithParam<std::vector<double>> {};

// From both NIST starts, parameters, RSS and standard errors (our own SVD covariance s^2 (J^T J)^-1) to
// the certified 11 digits, allowing the last one to differ by rounding: LRE >= 10. The model fits use
// looser tolerances (SolveSettings defaults, ftol 1e-10, enough for statistics); here they are pushed
// to round-off so the certified digits are reachable: same problem class, same Ceres configuration.
TEST_P(FittingMisra1a, ReproducesCertifiedValues) {
  const Data d = load();
  ASSERT_EQ(d.x.size(), 14u);
  const double inf = std::numeric_limits<double>::infinity();
  BoundedProblem prob(new ceres::AutoDiffCostFunction<Misra1a, ceres::DYNAMIC, 2>(new Misra1a{&d}, 14), {-inf, -inf},
                      {inf, inf});
  SolveSettings tight;
  tight.function_tolerance = 1e-16;
  tight.parameter_tolerance = 1e-16;
  tight.gradient_tolerance = 1e-30;
  const SolveOutcome so = prob.solve(GetParam(), tight);
  ASSERT_TRUE(so.finite && !so.failed) << so.termination;
  EXPECT_GE(lre(so.x[0], kB1), 10.0) << so.x[0];
  EXPECT_GE(lre(so.x[1], kB2), 10.0) << so.x[1];
  EXPECT_GE(lre(2.0 * so.cost, kRss), 10.0) << 2.0 * so.cost;
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ASSERT_TRUE(prob.evaluate(so.x, r, J));
  const double s2 = r.squaredNorm() / (14 - 2);
  const CovarianceResult cov = covariance_from_jacobian(J, r, {false, false}, s2);
  EXPECT_GE(lre(std::sqrt(cov.cov(0, 0)), kSd1), 10.0) << std::sqrt(cov.cov(0, 0));
  EXPECT_GE(lre(std::sqrt(cov.cov(1, 1)), kSd2), 10.0) << std::sqrt(cov.cov(1, 1));
  EXPECT_LT(cov.relative_offset, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(NistStarts, FittingMisra1a,
                         ::testing::Values(std::vector<double>{500.0, 1e-4}, std::vector<double>{250.0, 5e-4}));

// Our own check of the typed-in data, independent of any solver: the certified parameters must be a
// stationary point of the RSS of THIS data and give the certified RSS. Stationarity as the cosine
// between r and each Jacobian column: rounding the certified b to 11 digits alone gives ~6e-9; one
// mistyped digit (0.01 in a y) gives ~1e-2. RSS to 1e-9 relative (certified to 11 digits).
TEST(FittingMisra1aData, CertifiedValuesAreTheOptimumOfTheVendoredData) {
  const Data d = load();
  ASSERT_EQ(d.x.size(), 14u);
  double rss = 0, g1 = 0, g2 = 0, n1 = 0, n2 = 0;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    const double e = std::exp(-kB2 * d.x[i]);
    const double r = kB1 * (1 - e) - d.y[i];
    const double j1 = 1 - e, j2 = kB1 * d.x[i] * e;
    rss += r * r;
    g1 += r * j1;
    g2 += r * j2;
    n1 += j1 * j1;
    n2 += j2 * j2;
  }
  EXPECT_NEAR(rss, kRss, 1e-9 * kRss);
  EXPECT_LT(std::abs(g1) / std::sqrt(n1 * rss), 1e-7);
  EXPECT_LT(std::abs(g2) / std::sqrt(n2 * rss), 1e-7);
}

}  // namespace
}  // namespace sievebench::fitting
