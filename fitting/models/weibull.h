#pragma once

#include <array>
#include <cmath>
#include <string_view>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K2, Weibull / Rosin-Rammler in time (Andreev-type): R(t) = exp(-(t/tau)^n), tau > 0 s, n > 0;
// equivalently exp(-k t^n) with k = tau^-n. Time-scale parameterisation: corr(ln tau, n) ~ 0.06 vs
// -0.99 for (ln k, n) (docs/fitting.md §3 pitfall 10). Internal q = [ln tau, n], n in [0.1, 5].
// "Most common empirical" sieving model: verified; the Andreev attribution is unverified.
// t = 0 is branched explicitly: (0/tau)^n with n < 1 has a NaN derivative (pitfall 1).
struct Weibull {
  static constexpr std::string_view kName = "weibull";
  static constexpr int kNumParams = 2;
  static constexpr bool kJoint = false;
  static constexpr std::array<std::string_view, 2> kParamNames{"tau_s", "n"};
  static constexpr std::string_view kEquation = "R(t) = exp(-(t/tau)^n)";
  static constexpr std::string_view kReference =
      "Weibull/Rosin-Rammler sieving curve (form verified as the common empirical model; Andreev attribution unverified)";
  static constexpr std::array<double, 2> kExample{3.0, 0.7};

  static std::array<double, 2> lower() { return {kLogLo, 0.1}; }
  static std::array<double, 2> upper() { return {kLogHi, 5.0}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    if (!(t_s > 0.0)) return T(1.0);
    return exp(-exp(q[1] * (std::log(t_s) - q[0])));
  }
  template <class T>
  static void to_user(const T* q, T* u) {
    using std::exp;
    u[0] = exp(q[0]);
    u[1] = q[1];
  }
  static void to_internal(const double* u, double* q) {
    q[0] = std::log(u[0]);
    q[1] = u[1];
  }
  static void initial_guess(const StartData& d, double* q) {
    const WeibullStart w = weibull_plot(d.first().t_s, d.first().r);
    q[0] = std::log(w.tau_s);
    q[1] = w.n;
  }
};

}  // namespace sievebench::fitting
