#include "fitting/starts.h"

#include <algorithm>
#include <cmath>

namespace sievebench::fitting {

namespace {

struct Line {
  double slope = kNaN;
  double intercept = kNaN;
  int n = 0;
};

Line fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  Line l;
  l.n = static_cast<int>(x.size());
  if (x.size() < 2) return l;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) { mx += x[i]; my += y[i]; }
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0)) return l;
  l.slope = sxy / sxx;
  l.intercept = my - l.slope * mx;
  return l;
}

}  // namespace

double fallback_rate(const std::vector<double>& t, const std::vector<double>& r) {
  const double t50 = observed_passage_time(t, r, 0.5);
  if (std::isfinite(t50) && t50 > 0) return std::log(2.0) / t50;
  const double tl = t.back(), rl = std::clamp(r.back(), 1e-6, 0.999);
  return tl > 0 ? -std::log(rl) / tl : 1.0;
}

double loglinear_rate(const std::vector<double>& t, const std::vector<double>& r, double lo, double hi,
                      double* intercept) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (r[i] > lo && r[i] < hi) { x.push_back(t[i]); y.push_back(std::log(r[i])); }
  }
  const Line l = fit_line(x, y);
  if (l.n >= 3 && std::isfinite(l.slope) && l.slope < 0) {
    if (intercept) *intercept = l.intercept;
    return -l.slope;
  }
  if (intercept) *intercept = 0.0;
  return fallback_rate(t, r);
}

WeibullStart weibull_plot(const std::vector<double>& t, const std::vector<double>& r) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > 0 && r[i] > 0.05 && r[i] < 0.95) { x.push_back(std::log(t[i])); y.push_back(std::log(-std::log(r[i]))); }
  }
  const Line l = fit_line(x, y);
  if (l.n >= 3 && std::isfinite(l.slope) && l.slope > 0) {
    const double n = std::clamp(l.slope, 0.15, 4.5);
    // intercept = -n ln tau, evaluated with the clamped n through the data centroid
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < x.size(); ++i) { mx += x[i]; my += y[i]; }
    mx /= static_cast<double>(x.size());
    my /= static_cast<double>(x.size());
    return {std::exp(mx - my / n), n};
  }
  return {1.0 / fallback_rate(t, r), 1.0};
}

double initial_slope(const std::vector<double>& t, const std::vector<double>& r) {
  const std::size_t m = std::max<std::size_t>(3, t.size() / 10);
  std::vector<double> x(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(std::min(m, t.size())));
  std::vector<double> y(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(x.size()));
  const Line l = fit_line(x, y);
  if (std::isfinite(l.slope) && l.slope < 0) return -l.slope;
  return fallback_rate(t, r) * 0.5;
}

}  // namespace sievebench::fitting
