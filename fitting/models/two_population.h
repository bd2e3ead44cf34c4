#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <vector>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K6, two populations passing in parallel: R(t) = phi exp(-k_fast t) + (1 - phi) exp(-k_slow t).
// The ordering k_fast > k_slow is built in: internal q = [ln k_fast, d, logit phi] with
// k_slow = k_fast exp(-e^d) (docs/fitting.md §5.2; removes the label-swap symmetry). phi is the fast fraction.
// Candidate form for Standish (1985) -- that attribution is UNVERIFIED (docs/screening-models.md §1, §3).
struct TwoPopulation {
  static constexpr std::string_view kName = "two_population";
  static constexpr int kNumParams = 3;
  static constexpr bool kJoint = false;
  static constexpr std::array<std::string_view, 3> kParamNames{"phi", "k_fast_per_s", "k_slow_per_s"};
  static constexpr std::string_view kEquation = "R(t) = phi exp(-k_fast t) + (1 - phi) exp(-k_slow t), k_fast > k_slow";
  static constexpr std::string_view kReference =
      "two parallel first-order populations (candidate for Standish 1985; attribution unverified)";
  static constexpr std::array<double, 3> kExample{0.6, 1.5, 0.15};

  // k_slow/k_fast in [e^-e^3 ~ 2e-9, e^-e^-5 ~ 0.993]; phi in [3e-4, 0.9997].
  static std::array<double, 3> lower() { return {kLogLo, -5.0, -8.0}; }
  static std::array<double, 3> upper() { return {kLogHi, 3.0, 8.0}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    const T k_fast = exp(q[0]);
    const T k_slow = k_fast * exp(-exp(q[1]));
    const T phi = logistic(q[2]);
    return phi * exp(-k_fast * t_s) + (T(1.0) - phi) * exp(-k_slow * t_s);
  }
  template <class T>
  static void to_user(const T* q, T* u) {
    using std::exp;
    u[0] = logistic(q[2]);
    u[1] = exp(q[0]);
    u[2] = u[1] * exp(-exp(q[1]));
  }
  static void to_internal(const double* u, double* q) {
    q[0] = std::log(u[1]);
    q[1] = std::log(std::log(u[1] / u[2]));
    q[2] = logit(u[0]);
  }
  // Curve peeling: log-linear tail (R < 0.3) gives k_slow and 1 - phi; the early excess over the tail
  // line gives k_fast (docs/fitting.md §5.3).
  static void initial_guess(const StartData& d, double* q) {
    const auto& c = d.first();
    double b = 0.0;
    double k_slow = loglinear_rate(c.t_s, c.r, 1e-4, 0.3, &b);
    double slow_frac = std::clamp(std::exp(b), 0.05, 0.95);
    std::vector<double> excess(c.r.size());
    for (std::size_t i = 0; i < c.r.size(); ++i)
      excess[i] = (c.r[i] - slow_frac * std::exp(-k_slow * c.t_s[i])) / (1.0 - slow_frac);
    double k_fast = loglinear_rate(c.t_s, excess, 0.05, 0.95);
    if (!(k_fast > 1.5 * k_slow)) k_fast = 3.0 * k_slow;
    q[0] = std::log(k_fast);
    q[1] = std::log(std::log(k_fast / k_slow));
    q[2] = logit(1.0 - slow_frac);
  }
};

}  // namespace sievebench::fitting
