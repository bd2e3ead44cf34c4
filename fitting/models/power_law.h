#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>
#include <vector>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K3, short-time power law for the passed fraction: E(t) = 1 - R(t) = c t^b, c in s^-b, b > 0.
// Valid only while E << 1. WINDOW RULE [judgement, docs/fitting.md §6.1]: the fit uses the samples from the
// start up to (excluding) the first sample with E > 0.3; metrics, AICc and t_x refer to that window
// only, so this model is excluded from AICc ranking against full-curve models and has no t50/t90 or
// predictive error. Internal q = [ln tau_E, b] with c = tau_E^-b (tau_E = time at which the power law
// would reach E = 1): a time-scale parameterisation, far less correlated than (ln c, b).
// The early near-constant rate is verified; the Whitby (1958) attribution is unverified.
struct PowerLaw {
  static constexpr std::string_view kName = "power_law";
  static constexpr int kNumParams = 2;
  static constexpr bool kJoint = false;
  static constexpr double kWindowMaxPassed = 0.3;
  static constexpr std::array<std::string_view, 2> kParamNames{"c_per_s_pow_b", "b"};
  static constexpr std::string_view kEquation = "E(t) = 1 - R(t) = c t^b  on the window E <= 0.3";
  static constexpr std::string_view kReference =
      "early-time power law of sieving (near-constant early rate verified; Whitby attribution unverified)";
  static constexpr std::array<double, 2> kExample{0.12, 0.8};

  static std::array<double, 2> lower() { return {kLogLo, 0.05}; }
  static std::array<double, 2> upper() { return {kLogHi, 3.0}; }

  static std::size_t window_end(const std::vector<double>& r) {
    for (std::size_t i = 0; i < r.size(); ++i)
      if (1.0 - r[i] > kWindowMaxPassed) return i;
    return r.size();
  }
  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    if (!(t_s > 0.0)) return T(1.0);
    return T(1.0) - exp(q[1] * (std::log(t_s) - q[0]));
  }
  template <class T>
  static void to_user(const T* q, T* u) {
    using std::exp;
    u[0] = exp(-q[1] * q[0]);
    u[1] = q[1];
  }
  static void to_internal(const double* u, double* q) {
    q[0] = -std::log(u[0]) / u[1];
    q[1] = u[1];
  }
  // Line ln E = ln c + b ln t over the window points with E > 0.
  static void initial_guess(const StartData& d, double* q) {
    const auto& c = d.first();
    std::vector<double> x, y;
    for (std::size_t i = 0; i < c.t_s.size(); ++i) {
      const double e = 1.0 - c.r[i];
      if (c.t_s[i] > 0 && e > 1e-6) { x.push_back(std::log(c.t_s[i])); y.push_back(std::log(e)); }
    }
    double b = 1.0, lnc = std::log(std::max(1e-6, (1.0 - c.r.back()) / std::max(c.t_s.back(), 1e-9)));
    if (x.size() >= 3) {
      double mx = 0, my = 0;
      for (std::size_t i = 0; i < x.size(); ++i) { mx += x[i]; my += y[i]; }
      mx /= static_cast<double>(x.size());
      my /= static_cast<double>(x.size());
      double sxx = 0, sxy = 0;
      for (std::size_t i = 0; i < x.size(); ++i) { sxx += (x[i] - mx) * (x[i] - mx); sxy += (x[i] - mx) * (y[i] - my); }
      if (sxx > 0 && sxy / sxx > 0) {
        b = std::clamp(sxy / sxx, 0.1, 2.5);
        lnc = my - b * mx;
      }
    }
    q[0] = -lnc / b;
    q[1] = b;
  }
};

}  // namespace sievebench::fitting
