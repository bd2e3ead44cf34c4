#pragma once

#include <array>
#include <cmath>
#include <string_view>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K5, conjugate rate process in series: undersize in the bed stratifies to the deck layer (rate k1),
// then passes (rate k2); R = A + B for A -> B -> C with B(0) = 0:
//   R(t) = (k2 exp(-k1 t) - k1 exp(-k2 t)) / (k2 - k1).
// R is symmetric in k1 <-> k2, so which rate is stratification and which is passage is NOT
// identifiable from R(t); the model reports the ordered pair k_slow <= k_fast. With
// k_fast = k_slow (1 + e^g):  R = e^(-k_slow t) [1 + k_slow t h(delta t)], delta = k_fast - k_slow,
// h(x) = (1 - e^-x)/x = -expm1(-x)/x, h -> 1 - x/2 + x^2/6 - x^3/24 for x < 1e-4 (error < 1e-18):
// the k1 = k2 limit (1 + k t) e^(-k t) is reached smoothly. Internal q = [ln k_slow, g].
// Series solution derived; attribution to Subasinghe, Schaap & Kelly (1990) / Soldinger unverified.
struct TwoStage {
  static constexpr std::string_view kName = "two_stage";
  static constexpr int kNumParams = 2;
  static constexpr bool kJoint = false;
  static constexpr std::array<std::string_view, 2> kParamNames{"k_slow_per_s", "k_fast_per_s"};
  static constexpr std::string_view kEquation = "R(t) = (k2 exp(-k1 t) - k1 exp(-k2 t)) / (k2 - k1)";
  static constexpr std::string_view kReference =
      "series stratification -> passage (conjugate rate process); derived, attribution unverified";
  static constexpr std::array<double, 2> kExample{0.3, 1.2};

  // k_fast/k_slow - 1 in [e^-12, e^7 ~ 1100]: beyond 1100 the curve is first order in k_slow to 0.1 %.
  static std::array<double, 2> lower() { return {kLogLo, -12.0}; }
  static std::array<double, 2> upper() { return {kLogHi, 7.0}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    using std::expm1;
    const T k = exp(q[0]);
    const T x = k * exp(q[1]) * t_s;  // delta t
    const T h = value_of(x) < 1e-4 ? T(1.0) - x / 2.0 + x * x / 6.0 - x * x * x / 24.0 : -expm1(-x) / x;
    return exp(-k * t_s) * (T(1.0) + k * t_s * h);
  }
  template <class T>
  static void to_user(const T* q, T* u) {
    using std::exp;
    u[0] = exp(q[0]);
    u[1] = u[0] * (T(1.0) + exp(q[1]));
  }
  static void to_internal(const double* u, double* q) {
    q[0] = std::log(u[0]);
    q[1] = std::log(u[1] / u[0] - 1.0);
  }
  // Equal rates: (1 + kt) e^-kt = 1/2 at kt = 1.678; start from k_slow = 0.8 k, k_fast = 2 k_slow.
  static void initial_guess(const StartData& d, double* q) {
    const double t50 = observed_passage_time(d.first().t_s, d.first().r, 0.5);
    const double k = std::isfinite(t50) && t50 > 0 ? 1.678 / t50 : 1.678 / std::log(2.0) *
                                                         fallback_rate(d.first().t_s, d.first().r);
    q[0] = std::log(0.8 * k);
    q[1] = 0.0;
  }
};

}  // namespace sievebench::fitting
