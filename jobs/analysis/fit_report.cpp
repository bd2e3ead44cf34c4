#include "jobs/analysis/fit_report.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "fitting/fit_status.h"

namespace sievebench::jobs {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) return kNaN;
  // P. J. Acklam (2003), lower region p < 0.02425 and central region; symmetric upper region.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - lo) return -normal_quantile(1.0 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

namespace {

// P(|T| <= t) for Student's t with integer nu >= 1 (Abramowitz & Stegun 26.7.3 / 26.7.4: finite
// series in theta = atan(t / sqrt(nu))).
double t_central_probability(double t, int nu) {
  const double th = std::atan(t / std::sqrt(static_cast<double>(nu)));
  const double c2 = std::cos(th) * std::cos(th), sn = std::sin(th);
  if (nu % 2 == 0) {
    double term = 1.0, sum = 1.0;
    for (int k = 2; k <= nu - 2; k += 2) {
      term *= c2 * (k - 1) / k;
      sum += term;
    }
    return sn * sum;
  }
  if (nu == 1) return 2.0 * th / std::numbers::pi;
  double term = std::cos(th), sum = term;
  for (int k = 3; k <= nu - 2; k += 2) {
    term *= c2 * (k - 1) / k;
    sum += term;
  }
  return 2.0 / std::numbers::pi * (th + sn * sum);
}

// Cornish-Fisher expansion in the normal quantile (A&S 26.7.5, terms to nu^-4).
double t_quantile_expansion(double p, double nu) {
  const double z = normal_quantile(p), z2 = z * z;
  const double g1 = (z2 + 1.0) * z / 4.0;
  const double g2 = ((5.0 * z2 + 16.0) * z2 + 3.0) * z / 96.0;
  const double g3 = (((3.0 * z2 + 19.0) * z2 + 17.0) * z2 - 15.0) * z / 384.0;
  const double g4 = ((((79.0 * z2 + 776.0) * z2 + 1482.0) * z2 - 1920.0) * z2 - 945.0) * z / 92160.0;
  return z + g1 / nu + g2 / (nu * nu) + g3 / (nu * nu * nu) + g4 / (nu * nu * nu * nu);
}

}  // namespace

double student_t_quantile(double p, double nu) {
  if (!(p > 0.5 && p < 1.0) || !(nu > 0.0)) return kNaN;
  if (nu != std::floor(nu) || nu > 1000.0) return t_quantile_expansion(p, nu);
  // Integer dof: bisection on the exact central probability 2p - 1 (monotone in t).
  const int n = static_cast<int>(nu);
  double lo = 0.0, hi = 1.0;
  while (t_central_probability(hi, n) < 2.0 * p - 1.0 && hi < 1e12) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (t_central_probability(mid, n) < 2.0 * p - 1.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<Interval> wald_intervals(const fitting::FitResult& f, double level) {
  std::vector<Interval> out(f.params.size(), Interval{kNaN, kNaN});
  const int dof = f.n_points - f.n_params;
  if (dof < 1) return out;
  // Known (absolute) sigmas: the pivot is normal; otherwise Student's t with N - p dof.
  const double t = f.se_method == "wls_absolute" ? normal_quantile(0.5 * (1.0 + level))
                                                 : student_t_quantile(0.5 * (1.0 + level), dof);
  for (std::size_t i = 0; i < f.params.size() && i < f.std_errors.size(); ++i) {
    if (!std::isfinite(f.params[i]) || !std::isfinite(f.std_errors[i])) continue;
    out[i] = {f.params[i] - t * f.std_errors[i], f.params[i] + t * f.std_errors[i]};
  }
  return out;
}

ChiSquare chi_square(const fitting::FitResult& f) {
  const int dof = f.n_points - f.n_params;
  // Fits read back from a database carry no chi2: they are unweighted, chi2 = SSE.
  const double chi2 = std::isfinite(f.chi2) ? f.chi2 : f.sse;
  if (!std::isfinite(chi2) || dof < 1) return {std::isfinite(chi2) ? chi2 : kNaN, kNaN, dof};
  return {chi2, chi2 / dof, dof};
}

std::vector<ReportRank> rank_for_report(const std::vector<fitting::FitResult>& fits) {
  const std::vector<fitting::RankedFit> base = fitting::rank_within_run(fits);
  std::vector<ReportRank> out;
  int n_usable = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < fits.size(); ++i) {
    out.push_back({base[i], ""});
    if (!base[i].failed && std::isfinite(base[i].delta_aicc)) {
      ++n_usable;
      best = std::min(best, fits[i].aicc);
    }
  }
  std::vector<std::size_t> poor, none;
  for (std::size_t i = 0; i < fits.size(); ++i) {
    if (fits[i].window_limited) {
      out[i].note = "fitted on a validity window only: not AICc-comparable, not ranked";
      continue;
    }
    if (!base[i].failed && std::isfinite(base[i].delta_aicc)) continue;
    (std::isfinite(fits[i].aicc) ? poor : none).push_back(i);
  }
  std::stable_sort(poor.begin(), poor.end(), [&](std::size_t a, std::size_t b) { return fits[a].aicc < fits[b].aicc; });
  int rank = n_usable;
  for (std::size_t k = 0; k < poor.size(); ++k) {
    const std::size_t i = poor[k];
    if (k == 0 || fits[i].aicc > fits[poor[k - 1]].aicc) rank = n_usable + 1 + static_cast<int>(k);
    ReportRank& r = out[i];
    r.ranked.rank = rank;
    r.ranked.delta_aicc = std::isfinite(best) ? fits[i].aicc - best : kNaN;
    r.ranked.akaike_weight = 0.0;
    r.note = std::string(fitting::to_string(fits[i].status)) + ": ranked after the " + std::to_string(n_usable) +
             " usable fits by AICc (Akaike weight 0)";
  }
  const int last = n_usable + static_cast<int>(poor.size()) + 1;
  for (const std::size_t i : none) {
    out[i].ranked.rank = last;
    out[i].ranked.delta_aicc = kNaN;
    out[i].ranked.akaike_weight = 0.0;
    out[i].note = std::string(fitting::to_string(fits[i].status)) + ": no AICc, ranked last";
  }
  return out;
}

}  // namespace sievebench::jobs
