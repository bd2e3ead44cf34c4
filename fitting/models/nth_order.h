#pragma once

#include <array>
#include <cmath>
#include <string_view>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K8, general n-th order rate law dW/dt = -k W^n, in closed form for R = W/W0:
//   R(t) = [1 + (n - 1) k' t]^(-1/(n - 1)),  k' = k W0^(n-1) in 1/s,  n in [0.5, 3];
// written as R = exp(-L), L = log1p(eps x)/eps with eps = n - 1, x = k' t, which tends to x (first
// order) as n -> 1. For |eps x| < 1e-4 the series L = x (1 - y/2 + y^2/3 - y^3/4), y = eps x, is used
// (truncation error ~ y^4/5 < 2e-17 relative): smooth in n through n = 1. For n < 1 the material is
// exhausted at t* = 1/((1 - n) k'); R = 0 afterwards. Derived (docs/screening-models.md §1); contains
// K1 (n = 1) and the hyperbolic K7 (n = 2). Internal q = [ln k', n].
struct NthOrder {
  static constexpr std::string_view kName = "nth_order";
  static constexpr int kNumParams = 2;
  static constexpr bool kJoint = false;
  static constexpr std::array<std::string_view, 2> kParamNames{"k_prime_per_s", "n"};
  static constexpr std::string_view kEquation = "dR/dt = -k' R^n;  R(t) = [1 + (n-1) k' t]^(-1/(n-1))";
  static constexpr std::string_view kReference =
      "n-th order rate law, closed form derived (contains first order and the unverified hyperbolic form)";
  static constexpr std::array<double, 2> kExample{0.5, 1.8};

  static std::array<double, 2> lower() { return {kLogLo, 0.5}; }
  static std::array<double, 2> upper() { return {kLogHi, 3.0}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    using std::log1p;
    const T x = exp(q[0]) * t_s;
    const T eps = q[1] - 1.0;
    const T y = eps * x;
    const double yv = value_of(y);
    if (std::abs(yv) < 1e-4) return exp(-x * (T(1.0) - y / 2.0 + y * y / 3.0 - y * y * y / 4.0));
    if (yv <= -1.0) return T(0.0);
    return exp(-log1p(y) / eps);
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
    // dR/dt(0) = -k' for every n: the initial slope is a start for k' independent of n.
    q[0] = std::log(initial_slope(d.first().t_s, d.first().r));
    q[1] = 1.3;
  }
};

}  // namespace sievebench::fitting
