#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K4, batch analogue of Ferrara & Preti's crowded regime with a constant oversize mass W_o:
// dW/dt = -k W / (W_o + W). With a = W0/W_o and kappa = k/W_o (1/s) this integrates to the implicit
//   ln R + a (R - 1) = -kappa t,
// near-constant rate while W >> W_o (crowded), first order with rate kappa once W << W_o (separated).
// Solved inside the residual: u = a R satisfies u + ln u = a + ln a - kappa t; Newton in double on
// v = ln u (e^v + v = C, monotone; first-order asymptotic starts v0 = ln C - ln C/(C + 1) for C >= 1,
// v0 = C - e^C/(1 + e^C) for C < 1 leave ~3 quadratic steps to round-off), then ONE Newton
// step in the Jet type from the converged value: the Newton map has zero derivative at its fixed
// point, so the Jet part equals the implicit-function derivative exactly (docs/fitting.md §3 pitfall 12).
// Batch equations DERIVED here, not checked against Ferrara & Preti (1975) or Ferrara, Preti &
// Schena (1988). Here a is fitted (an effective W0/W_o); internal q = [ln kappa, ln a].
struct FerraraPreti {
  static constexpr std::string_view kName = "ferrara_preti";
  static constexpr int kNumParams = 2;
  static constexpr bool kJoint = false;
  static constexpr std::array<std::string_view, 2> kParamNames{"kappa_per_s", "a"};
  static constexpr std::string_view kEquation = "ln R + a (R - 1) = -kappa t  (dW/dt = -k W/(W_o + W), a = W0/W_o, kappa = k/W_o)";
  static constexpr std::string_view kReference =
      "Ferrara & Preti (1975) crowded-screening rate law, batch analogue derived (not checked against the paper)";
  static constexpr std::array<double, 2> kExample{0.8, 4.0};

  // a in [1e-3, 1e3]: at a = 1e-3 the law is first order to 0.1 %, at a = 1e3 a constant rate over
  // 99.9 % of the passage; beyond, the cost is flat and the optimiser only crawls.
  static std::array<double, 2> lower() { return {kLogLo, -6.907755278982137}; }
  static std::array<double, 2> upper() { return {kLogHi, 6.907755278982137}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    const T a = exp(q[1]);
    const T c = a + q[1] - exp(q[0]) * t_s;  // a + ln a - kappa t
    const double cv = value_of(c);
    double v = cv < 1.0 ? cv - std::exp(cv) / (1.0 + std::exp(cv)) : std::log(cv) - std::log(cv) / (cv + 1.0);
    for (int it = 0; it < 60; ++it) {
      const double ev = std::exp(v);
      const double step = (ev + v - cv) / (ev + 1.0);
      v -= step;
      if (std::abs(step) <= 1e-15 * (1.0 + std::abs(v))) break;
    }
    const T vt = T(v) - (T(std::exp(v)) + T(v) - c) / (T(std::exp(v)) + T(1.0));
    return exp(vt) / a;
  }
  template <class T>
  static void to_user(const T* q, T* u) {
    using std::exp;
    u[0] = exp(q[0]);
    u[1] = exp(q[1]);
  }
  static void to_internal(const double* u, double* q) {
    q[0] = std::log(u[0]);
    q[1] = std::log(u[1]);
  }
  // Late-time (R < 0.3) first-order rate ~ kappa; initial slope -dR/dt(0) = kappa/(1 + a).
  static void initial_guess(const StartData& d, double* q) {
    const auto& c = d.first();
    const double kappa = loglinear_rate(c.t_s, c.r, 1e-4, 0.3);
    const double s0 = initial_slope(c.t_s, c.r);
    const double a = std::clamp(kappa / s0 - 1.0, 0.05, 50.0);
    q[0] = std::log(kappa);
    q[1] = std::log(a);
  }
};

}  // namespace sievebench::fitting
