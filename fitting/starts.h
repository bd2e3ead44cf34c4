#pragma once

#include <vector>

#include "fitting/curve.h"

namespace sievebench::fitting {

// Per-curve data a model sees besides t: class diameter and deck geometry (NaN when not applicable).
struct CurveInfo {
  double diameter_m = kNaN;
  double aperture_m = kNaN;
  double wire_width_m = kNaN;
};

// Everything an initial guess may look at: the prepared curves of the fit and their CurveInfo.
struct StartData {
  const std::vector<PreparedCurve>* curves = nullptr;
  std::vector<CurveInfo> info;
  const PreparedCurve& first() const { return curves->front(); }
};

// Data-driven start helpers (docs/fitting.md §5.3). All return rates in 1/s and never fail: they fall
// back to ln 2 / t50 (t50 from the last sample when not reached) when the data give no usable line.

// Least-squares line ln R = b - k t over lo < R < hi; returns k, writes b.
double loglinear_rate(const std::vector<double>& t, const std::vector<double>& r, double lo, double hi,
                      double* intercept = nullptr);

// Weibull plot ln(-ln R) = n ln t - n ln tau over 0.05 < R < 0.95; n clamped to [0.15, 4.5].
struct WeibullStart {
  double tau_s;
  double n;
};
WeibullStart weibull_plot(const std::vector<double>& t, const std::vector<double>& r);

// Initial passage rate -dR/dt from a line through the first 10 % of the samples (at least 3), 1/s.
double initial_slope(const std::vector<double>& t, const std::vector<double>& r);

// Fallback rate ln 2 / t50 (t50 extrapolated first-order from the last sample when not reached).
double fallback_rate(const std::vector<double>& t, const std::vector<double>& r);

}  // namespace sievebench::fitting
