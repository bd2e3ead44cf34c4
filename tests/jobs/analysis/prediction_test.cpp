// Response surfaces (jobs/analysis/prediction.h) on synthetic sweeps whose truth is known: first-order
// passage R = exp(−k t) with a smooth k(x) over two axes and log-normal run-to-run scatter of k, so
// the model is exact and the 95 % band for one new run must cover about 95 % of the runs.
#include "jobs/analysis/prediction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "jobs/documents/design.h"

namespace sievebench::jobs {
namespace {

constexpr double kScatter = 0.08;  // sd of ln k between seeds

double true_k(const std::vector<double>& u) { return 0.6 + 0.8 * u[0] + 0.5 * u[1] * u[1]; }

PredictionData synthetic(std::size_t n_points, int seeds, std::uint64_t rng_seed) {
  PredictionData d;
  d.sweep_name = "synthetic";
  d.model = "first_order";
  d.axes = {{"/motion/frequency_hz", {15, 35, false, false}}, {"/motion/amplitude_m", {0.001, 0.003, true, false}}};
  d.scopes = {{-1, "undersize", fitting::kNaN, 1.0}};
  for (int i = 0; i <= 40; ++i) d.t_s.push_back(0.1 * i);
  std::mt19937_64 rng(rng_seed);
  std::normal_distribution<double> z;
  const auto unit = latin_hypercube(n_points, 2, rng_seed);
  for (std::size_t i = 0; i < n_points; ++i) {
    const std::vector<double> x{design_value(d.axes[0].range, unit[i][0]), design_value(d.axes[1].range, unit[i][1])};
    for (int s = 0; s < seeds; ++s) {
      PredictionRun r;
      r.job_id = static_cast<std::int64_t>(i * 10 + static_cast<std::size_t>(s));
      r.seed = static_cast<std::uint64_t>(s + 1);
      r.x = x;
      const double k = true_k(unit[i]) * std::exp(kScatter * z(rng));
      r.params.emplace_back(-1, std::vector<double>{k});
      ScopeCurve c;
      c.scope = -1;
      c.t_s = d.t_s;
      for (double t : d.t_s) c.remaining_fraction.push_back(std::exp(-k * t));
      r.curves.push_back(c);
      d.runs.push_back(r);
    }
  }
  return d;
}

TEST(Prediction, InteriorPointRecoversTheTrueParameterAndCurve) {
  const PredictionData d = synthetic(14, 3, 4);
  const ResponseModel rm = ResponseModel::fit(d);
  const std::vector<double> x{25.0, design_value(d.axes[1].range, 0.5)};
  const Prediction p = rm.predict(x);
  EXPECT_FALSE(p.extrapolation);
  ASSERT_EQ(p.parameters.size(), 1u);
  const ParameterEstimate& k = p.parameters[0].second.at(0);
  EXPECT_EQ(k.name, "k_per_s");
  const double truth = true_k({0.5, 0.5});
  // 3 sd of the surface plus 3 % for the small smoothing bias of a 14-point surface on a curved k.
  EXPECT_NEAR(k.mean, truth, 3.0 * k.sd + 0.03 * truth) << k.sd;
  EXPECT_GT(k.sd, 0.0);
  EXPECT_LT(k.sd, 0.1 * truth);  // 42 runs with 8 % scatter pin k down far better than 10 %
  ASSERT_EQ(p.curves.size(), 1u);
  const PredictedCurve& c = p.curves[0];
  EXPECT_EQ(c.label, "undersize");
  for (std::size_t i = 0; i < c.t_s.size(); ++i) {
    EXPECT_NEAR(c.remaining_fraction[i], std::exp(-k.mean * c.t_s[i]), 1e-12);
    EXPECT_LE(c.lower[i], c.remaining_fraction[i] + 1e-12);
    EXPECT_GE(c.upper[i], c.remaining_fraction[i] - 1e-12);
    // The true mean curve lies inside the one-run band (the band is wider than the mean's uncertainty).
    const double r = std::exp(-truth * c.t_s[i]);
    EXPECT_GE(r, c.lower[i] - 1e-9) << i;
    EXPECT_LE(r, c.upper[i] + 1e-9) << i;
  }
  EXPECT_GT(p.surrogate.cv_rmse, 0.0);
  EXPECT_EQ(p.candidates.size(), 3u);
}

TEST(Prediction, SameSeedSameBandOutsideHullFlagged) {
  const PredictionData d = synthetic(10, 2, 8);
  const ResponseModel rm = ResponseModel::fit(d);
  const std::vector<double> x{22.0, 0.0017};
  const Prediction a = rm.predict(x), b = rm.predict(x);
  EXPECT_EQ(a.curves[0].lower, b.curves[0].lower);
  EXPECT_EQ(a.curves[0].upper, b.curves[0].upper);
  EXPECT_TRUE(rm.predict({50.0, 0.002}).extrapolation);
  EXPECT_TRUE(rm.predict({25.0, 0.0001}).extrapolation);
}

// Leave-one-point-out on data where the model is exact: the band is a 95 % band for one run, so the
// share of single-run samples inside is ~0.95 up to the surface error (which widens the band honestly)
// and the correlation of samples within a run (one k per run: a run is in or out almost as a whole,
// so the effective sample is the 60 runs, binomial sd ~0.03). Accepted: [0.85, 1.0].
TEST(Prediction, ValidationBandCoversRunsAtAboutItsNominalRate) {
  const PredictionData d = synthetic(20, 3, 21);
  const Validation v = validate(d);
  ASSERT_EQ(v.n_points, 20);
  EXPECT_GE(v.inside_band_fraction, 0.85);
  EXPECT_LE(v.inside_band_fraction, 1.0);
  for (const ValidationPoint& p : v.points) {
    EXPECT_EQ(p.n_seeds, 3);
    EXPECT_TRUE(std::isfinite(p.noise_floor));
    EXPECT_GT(p.noise_floor, 0.0);
    EXPECT_LE(p.rms_delta_r, p.max_abs_delta_r + 1e-15);
  }
  // Noise floor: one run's sd of R. With sd(ln k) = 0.08, sd R(t) ≈ 0.08 k t e^{−k t} ≤ 0.08/e = 0.029
  // (max over t); three seeds estimate it with ~50 % error, hence the factor-2 band.
  EXPECT_GT(v.median_noise_floor, 0.029 / 2.0);
  EXPECT_LT(v.median_noise_floor, 0.029 * 2.0);
  // The prediction of an unseen point is within a few noise floors of its seed mean.
  EXPECT_LT(v.median_ratio_to_noise_floor, 3.0);
}

TEST(Prediction, TooFewPointsIsAClearError) {
  const PredictionData d = synthetic(2, 3, 1);
  EXPECT_THROW(ResponseModel::fit(d), std::invalid_argument);
}

// Independent 2-D hull test: Andrew's monotone chain, then "left of every edge".
bool inside_2d(std::vector<std::vector<double>> p, const std::vector<double>& q) {
  std::sort(p.begin(), p.end());
  const auto cross = [](const std::vector<double>& o, const std::vector<double>& a, const std::vector<double>& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<std::vector<double>> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (cross(h[i], h[(i + 1) % h.size()], q) < 0) return false;
  }
  return true;
}

TEST(Prediction, ConvexHullTestAgreesWithAnExactTwoDimensionalHull) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int inside = 0;
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<std::vector<double>> pts(10, std::vector<double>(2));
    for (auto& p : pts) p = {u(rng), u(rng)};
    for (int q = 0; q < 50; ++q) {
      const std::vector<double> x{1.2 * u(rng) - 0.1, 1.2 * u(rng) - 0.1};
      const bool expected = inside_2d(pts, x);
      EXPECT_EQ(in_convex_hull(pts, x), expected) << x[0] << " " << x[1];
      inside += expected;
    }
  }
  EXPECT_GT(inside, 100);  // both outcomes exercised
  EXPECT_LT(inside, 900);
}

TEST(Prediction, ConvexHullInThreeDimensionsAndOnTheBoundary) {
  std::vector<std::vector<double>> cube;
  for (int i = 0; i < 8; ++i) cube.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  EXPECT_TRUE(in_convex_hull(cube, {0.5, 0.5, 0.5}));
  EXPECT_TRUE(in_convex_hull(cube, {1.0, 0.3, 0.0}));  // on a face
  EXPECT_TRUE(in_convex_hull(cube, {1.0, 1.0, 1.0}));  // a vertex
  EXPECT_FALSE(in_convex_hull(cube, {1.01, 0.5, 0.5}));
  EXPECT_FALSE(in_convex_hull(cube, {-0.2, 0.5, 0.5}));
  const std::vector<std::vector<double>> line{{0.0, 0.0}, {1.0, 1.0}};
  EXPECT_TRUE(in_convex_hull(line, {0.5, 0.5}));
  EXPECT_FALSE(in_convex_hull(line, {0.5, 0.6}));
}

TEST(Prediction, ParseAtNamesTheProblem) {
  const std::vector<PredictionAxis> axes{{"/motion/frequency_hz", {15, 35, false, false}},
                                         {"/motion/amplitude_m", {0.001, 0.003, true, false}}};
  EXPECT_EQ(parse_at(axes, {"frequency_hz=27", "/motion/amplitude_m=0.0018"}), (std::vector<double>{27, 0.0018}));
  const auto message = [&](const std::vector<std::string>& at) {
    try {
      parse_at(axes, at);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({"frequency_hz=27"}).find("/motion/amplitude_m"), std::string::npos);
  EXPECT_NE(message({"speed=3", "amplitude_m=0.002"}).find("speed"), std::string::npos);
  EXPECT_NE(message({"frequency_hz=fast", "amplitude_m=0.002"}).find("fast"), std::string::npos);
  EXPECT_NE(message({"frequency_hz=27", "amplitude_m=-1"}).find("log"), std::string::npos);
}

}  // namespace
}  // namespace sievebench::jobs
