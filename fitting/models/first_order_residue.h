#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <vector>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K1b, first order with an unscreenable residue: R(t) = R_inf + (1 - R_inf) exp(-k t), 0 <= R_inf < 1.
// Internal q = [ln k, logit R_inf]. Widely used form; no verified original attribution
// (docs/screening-models.md §1: "unverified (widely used)"). R_inf is only identifiable when the window
// reaches the plateau; otherwise the fit reports at_bound or ambiguous.
struct FirstOrderResidue {
  static constexpr std::string_view kName = "first_order_residue";
  static constexpr int kNumParams = 2;
  static constexpr bool kJoint = false;
  static constexpr std::array<std::string_view, 2> kParamNames{"k_per_s", "r_inf"};
  static constexpr std::string_view kEquation = "R(t) = R_inf + (1 - R_inf) exp(-k t)";
  static constexpr std::string_view kReference = "first order with unscreenable residue (attribution unverified)";
  static constexpr std::array<double, 2> kExample{0.6, 0.15};

  // R_inf in [4.5e-5, 0.9975] (logit -10 ... 6).
  static std::array<double, 2> lower() { return {kLogLo, -10.0}; }
  static std::array<double, 2> upper() { return {kLogHi, 6.0}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    const T r_inf = logistic(q[1]);
    return r_inf + (T(1.0) - r_inf) * exp(-exp(q[0]) * t_s);
  }
  template <class T>
  static void to_user(const T* q, T* u) {
    using std::exp;
    u[0] = exp(q[0]);
    u[1] = logistic(q[1]);
  }
  static void to_internal(const double* u, double* q) {
    q[0] = std::log(u[0]);
    q[1] = logit(u[1]);
  }
  static void initial_guess(const StartData& d, double* q) {
    const auto& c = d.first();
    const double r_min = *std::min_element(c.r.begin(), c.r.end());
    const double r_inf = std::clamp(0.9 * r_min, 0.005, 0.9);
    std::vector<double> z(c.r.size());
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = (c.r[i] - r_inf) / (1.0 - r_inf);
    q[0] = std::log(loglinear_rate(c.t_s, z, 0.05, 0.95));
    q[1] = logit(r_inf);
  }
};

}  // namespace sievebench::fitting
