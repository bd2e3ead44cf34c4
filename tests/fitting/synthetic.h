#pragma once

// Synthetic curves for the fitting tests and the benchmark, generated from any registry model with
// its example parameters: single-curve models get one curve; joint models get three classes on an
// a = 10 mm, w = 2 mm square mesh (d = 5, 7, 8.5 mm).

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fitting/model_registry.h"

namespace sievebench::fitting::testing {

inline constexpr double kEndS = 10.0;
inline constexpr int kSamples = 301;
inline const DeckGeometry kDeck{0.010, 0.002};
inline const std::vector<double> kDiameters{0.005, 0.007, 0.0085};

inline std::vector<double> time_grid(double end_s = kEndS, int n = kSamples) {
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) t[static_cast<std::size_t>(i)] = end_s * i / (n - 1);
  return t;
}

inline std::vector<CurveInfo> example_infos(const ModelInfo& m) {
  if (!m.joint) return {CurveInfo{}};
  std::vector<CurveInfo> v;
  for (double d : kDiameters) v.push_back({d, kDeck.aperture_m, kDeck.wire_width_m});
  return v;
}

// Noise-free target from user parameters (R as a fraction, W0 = 1).
inline FitTarget make_target(const ModelInfo& m, const std::vector<double>& user, const std::vector<double>& t) {
  FitTarget target;
  const std::vector<double> q = m.to_internal(user);
  const std::vector<CurveInfo> infos = example_infos(m);
  for (std::size_t c = 0; c < infos.size(); ++c) {
    Curve cv;
    cv.t_s = t;
    for (double ti : t) cv.remaining.push_back(m.predict_internal(q.data(), ti, infos[c]));
    cv.initial = 1.0;
    cv.label = "class " + std::to_string(c);
    if (m.joint) cv.diameter_m = kDiameters[c];
    target.curves.push_back(cv);
  }
  if (m.joint) target.deck = kDeck;
  return target;
}

// Adds i.i.d. Gaussian noise (sd sigma, in units of R) to every sample except t = 0.
inline void add_gaussian_noise(FitTarget& target, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, sigma);
  for (Curve& c : target.curves)
    for (std::size_t i = 0; i < c.remaining.size(); ++i)
      if (c.t_s[i] > 0) c.remaining[i] += nd(rng);
}

// Counting data: n0 particles per curve, each with passage time drawn from the model's R(t) (bin of
// the sample grid found from a uniform U: passed by t_i iff U > R(t_i)). remaining = count/n0.
inline FitTarget make_counting_target(const ModelInfo& m, const std::vector<double>& user, const std::vector<double>& t,
                                      int n0, std::mt19937_64& rng) {
  FitTarget target = make_target(m, user, t);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (Curve& c : target.curves) {
    const std::vector<double> r = c.remaining;  // non-increasing model values on the grid
    std::vector<double> count(t.size(), 0.0);
    for (int p = 0; p < n0; ++p) {
      const double x = u(rng);
      // number of samples at which the particle is still on the deck: R(t_i) >= x
      const auto it = std::partition_point(r.begin(), r.end(), [&](double v) { return v >= x; });
      for (auto k = r.begin(); k != it; ++k) count[static_cast<std::size_t>(k - r.begin())] += 1.0;
    }
    c.remaining_count = count;
    for (std::size_t i = 0; i < t.size(); ++i) c.remaining[i] = count[i] / n0;
    c.initial = 1.0;
  }
  return target;
}

}  // namespace sievebench::fitting::testing
