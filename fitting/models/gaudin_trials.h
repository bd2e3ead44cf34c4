#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "fitting/models/model_support.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// P2 with P1/P4 geometry: probabilistic repeated trials, fitted JOINTLY over all passing classes of a
// run. Per class i (diameter d_i < aperture a, wire/bar width w):
//   p_i = ((a - d_i)/(a + w))^m,   R_i(t) = (1 - p_i)^(nu t) = exp(nu t ln(1 - p_i)).
// nu = trial (presentation) frequency in 1/s, m = exponent (m = 2 is Gaudin's square-mesh value: the
// no-wire form (1 - d/a)^2 is verified, the open-area factor (a/(a+w))^2 is derived; a free m is the
// fit-friendly Subasinghe-type generalisation whose original equations are UNVERIFIED,
// docs/screening-models.md §1-§2). Needs >= 2 classes with distinct diameters (else nu and m are confounded).
// Internal q = [ln nu, m], m in [0.5, 8].
struct GaudinTrials {
  static constexpr std::string_view kName = "gaudin_trials";
  static constexpr int kNumParams = 2;
  static constexpr bool kJoint = true;
  static constexpr std::array<std::string_view, 2> kParamNames{"nu_per_s", "m"};
  static constexpr std::string_view kEquation = "R_i(t) = (1 - p_i)^(nu t), p_i = ((a - d_i)/(a + w))^m";
  static constexpr std::string_view kReference =
      "Gaudin (1939) repeated-trial passage; square-mesh p verified for m = 2 without wires, wire factor derived, free m unverified (Subasinghe-type)";
  static constexpr std::array<double, 2> kExample{3.0, 2.0};

  static std::array<double, 2> lower() { return {kLogLo, 0.5}; }
  static std::array<double, 2> upper() { return {kLogHi, 8.0}; }

  template <class T>
  static T residual_fraction(const T* q, double t_s, const CurveInfo& c) {
    using std::exp;
    using std::log1p;
    const double base = (c.aperture_m - c.diameter_m) / (c.aperture_m + c.wire_width_m);  // in (0, 1)
    const T p = exp(q[1] * std::log(base));
    return exp(exp(q[0]) * t_s * log1p(-p));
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
  // Least-squares slope of ly on lx (NaN without spread in lx): the m that per-class rates imply.
  static double loglog_slope(const std::vector<double>& lx, const std::vector<double>& ly) {
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) { mx += lx[i]; my += ly[i]; }
    mx /= static_cast<double>(lx.size());
    my /= static_cast<double>(lx.size());
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) { sxx += (lx[i] - mx) * (lx[i] - mx); sxy += (lx[i] - mx) * (ly[i] - my); }
    return sxx > 0 && std::isfinite(sxy / sxx) ? sxy / sxx : std::numeric_limits<double>::quiet_NaN();
  }
  // Per class first-order rate k_i ~ -nu ln(1 - p_i); m from the log-log slope of k_i against base_i
  // (k_i ~ nu p_i for small p), nu as the median of k_i / (-ln(1 - p_i)).
  static void initial_guess(const StartData& d, double* q) {
    std::vector<double> lx, ly;
    for (std::size_t i = 0; i < d.curves->size(); ++i) {
      const auto& c = (*d.curves)[i];
      const CurveInfo& ci = d.info[i];
      lx.push_back(std::log((ci.aperture_m - ci.diameter_m) / (ci.aperture_m + ci.wire_width_m)));
      ly.push_back(std::log(loglinear_rate(c.t_s, c.r, 0.05, 0.95)));
    }
    double m = 2.0;
    const double slope = loglog_slope(lx, ly);
    if (std::isfinite(slope)) m = std::clamp(slope, 0.6, 7.5);
    std::vector<double> nus;
    for (std::size_t i = 0; i < lx.size(); ++i) nus.push_back(std::exp(ly[i]) / -std::log1p(-std::exp(m * lx[i])));
    std::nth_element(nus.begin(), nus.begin() + static_cast<std::ptrdiff_t>(nus.size() / 2), nus.end());
    q[0] = std::log(nus[nus.size() / 2]);
    q[1] = m;
  }

  // Which assumption of repeated independent trials the data contradict (demo finding: on the
  // example scene every class curve is S-shaped, Weibull-plot n ~ 1.2-1.6, a start-up lag while
  // the bed loosens; and the near-size class passes at ~half the fines' rate where the square-mesh
  // geometry with m = 2 predicts 1/16). Two checks on the per-class data:
  // * constant trial rate from t = 0: the Weibull-plot slope n_i of each class must be near 1;
  //   |n_i - 1| > 0.2 is reported [J: the Weibull-plot slope of a first-order curve with ~100
  //   particles scatters by ~0.05-0.1];
  // * size dependence: the per-class first-order rates must scale as base_i^m with m inside the
  //   model's bounds [0.5, 8]; the m they imply (log-log slope) is reported when it lies outside, or
  //   when the fitted m sits on a bound.
  static std::string diagnose(const StartData& d, const double* q) {
    std::ostringstream out;
    out.precision(3);
    std::string sep;
    double worst_n = 1.0;
    std::string worst_label;
    std::vector<double> lx, ly;
    for (std::size_t i = 0; i < d.curves->size(); ++i) {
      const auto& c = (*d.curves)[i];
      const CurveInfo& ci = d.info[i];
      const double n = weibull_plot(c.t_s, c.r).n;
      if (std::abs(n - 1.0) > std::abs(worst_n - 1.0)) {
        worst_n = n;
        worst_label = c.label;
      }
      lx.push_back(std::log((ci.aperture_m - ci.diameter_m) / (ci.aperture_m + ci.wire_width_m)));
      ly.push_back(std::log(loglinear_rate(c.t_s, c.r, 0.05, 0.95)));
    }
    if (std::abs(worst_n - 1.0) > 0.2) {
      out << "assumption fails: constant trial rate from t = 0 (class '" << worst_label
          << "' follows exp(-(t/tau)^n) with Weibull-plot n = " << worst_n
          << (worst_n > 1.0 ? ", a start-up lag" : ", a slowing rate") << "; independent repeated trials need n = 1)";
      sep = "; ";
    }
    const double m_implied = loglog_slope(lx, ly);
    const auto lo = lower(), hi = upper();
    const bool m_on_bound = q[1] <= lo[1] + 1e-6 * (hi[1] - lo[1]) || q[1] >= hi[1] - 1e-6 * (hi[1] - lo[1]);
    if (std::isfinite(m_implied) && (m_implied < lo[1] || m_implied > hi[1] || m_on_bound)) {
      out << sep << "assumption fails: size dependence p_i = ((a - d_i)/(a + w))^m (per-class first-order rates imply m = "
          << m_implied << "; the model allows [" << lo[1] << ", " << hi[1] << "], Gaudin's square mesh has m = 2)";
    }
    return out.str();
  }
};

}  // namespace sievebench::fitting
