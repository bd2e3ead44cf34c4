#pragma once

#include <array>
#include <cmath>
#include <string_view>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// K1, first-order batch kinetics: R(t) = exp(-k t), k > 0 in 1/s.
// Internal parameter q = [ln k]. First order as the leading approximation of batch sieving is verified
// (docs/screening-models.md §1, at-minerals.com); the attribution to Kluge is unverified, Gaudin's repeated
// trials give the same form (P2).
struct FirstOrder {
  static constexpr std::string_view kName = "first_order";
  static constexpr int kNumParams = 1;
  static constexpr bool kJoint = false;
  static constexpr std::array<std::string_view, 1> kParamNames{"k_per_s"};
  static constexpr std::string_view kEquation = "R(t) = exp(-k t)";
  static constexpr std::string_view kReference =
      "first-order batch screening kinetics (standard; Kluge attribution unverified)";
  static constexpr std::array<double, 1> kExample{0.4};

  static std::array<double, 1> lower() { return {kLogLo}; }
  static std::array<double, 1> upper() { return {kLogHi}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo&) {
    using std::exp;
    return exp(-exp(q[0]) * t_s);
  }
  template <class T>
  static void to_user(const T* q, T* u) {
    using std::exp;
    u[0] = exp(q[0]);
  }
  static void to_internal(const double* u, double* q) { q[0] = std::log(u[0]); }
  static void initial_guess(const StartData& d, double* q) {
    q[0] = std::log(loglinear_rate(d.first().t_s, d.first().r, 0.05, 0.95));
  }
};

}  // namespace sievebench::fitting
