#pragma once

#include <cmath>

#include <ceres/jet.h>

namespace sievebench::fitting {

// Value part of a scalar used in model code: the double itself, or a Jet's real part. Used where a
// model solves an equation in double and then takes one Newton step in the Jet type (ferrara_preti).
inline double value_of(double x) { return x; }
template <class T, int N>
double value_of(const ceres::Jet<T, N>& x) { return value_of(x.a); }

// Logistic function 1/(1 + e^-x), evaluated without overflow for either sign.
template <class T>
T logistic(const T& x) {
  using std::exp;
  if (value_of(x) >= 0.0) return T(1.0) / (T(1.0) + exp(-x));
  const T e = exp(x);
  return e / (T(1.0) + e);
}

inline double logit(double p) { return std::log(p / (1.0 - p)); }

// Internal log-rate/log-time bounds: 1e-6 ... 1e6 in SI units. A safety net well outside any physical
// screening rate (docs/fitting.md §5.2), not part of a model.
inline constexpr double kLogLo = -13.815510557964274;  // ln 1e-6
inline constexpr double kLogHi = 13.815510557964274;   // ln 1e6

}  // namespace sievebench::fitting
