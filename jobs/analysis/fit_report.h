// What a fit report shows beyond the fit (`sievebench fit-csv`, the HTML report): Wald confidence
// intervals, chi-square statistics and a ranking in which poor fits are ordered instead of tied.
#pragma once

#include <string>
#include <vector>

#include "fitting/fit_result.h"
#include "fitting/select.h"

namespace sievebench::jobs {

// Quantile of Student's t distribution with nu > 0 degrees of freedom at probability p in (0.5, 1):
// for integer nu <= 1000 by bisection on the exact finite-series CDF (Abramowitz & Stegun 26.7.3/4,
// relative 1e-12); otherwise the Cornish-Fisher expansion in the normal quantile (A&S 26.7.5, to
// nu^-4; |error| < 1e-9 at nu > 1000). NaN outside the domain.
double student_t_quantile(double p, double nu);

// Standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
double normal_quantile(double p);

// Wald interval of each parameter: params[i] -/+ t_{(1+level)/2, N-p} std_errors[i] (dof = n_points -
// n_params; NaN where the SE is NaN or dof < 1); the normal quantile instead of t for se_method
// "wls_absolute" (sigmas known). Local (linearised) intervals: their coverage holds
// for small, independent, equal-variance noise (tested in simulation); for DEM curves they are too
// narrow like the SEs (fitting/fit_result.h).
struct Interval {
  double lo, hi;
};
std::vector<Interval> wald_intervals(const fitting::FitResult& fit, double level = 0.95);

// lmfit's convention: chi2 = FitResult::chi2 (sum of (residual/sigma)^2 for weighted fits, the SSE
// otherwise), reduced_chi2 = chi2 / (N - p); NaN when not fitted or N <= p.
struct ChiSquare {
  double chi2, reduced_chi2;
  int dof;
};
ChiSquare chi_square(const fitting::FitResult& fit);

// Ranks of fits of ONE curve: fitting::rank_within_run for the usable fits (rank 1 = lowest AICc,
// delta_aicc, Akaike weights over the usable fits), then the fits that are not usable (e.g.
// poor_fit) but have a finite AICc, ranked after every usable fit by their AICc, with delta_aicc
// against the best usable fit (weight 0), then the fits without an AICc, tied last. Window-limited
// fits keep rank 0 (not ranked). `note` says why a
// fit is ranked where it is ("" for usable fits).
struct ReportRank {
  fitting::RankedFit ranked;
  std::string note;
};
std::vector<ReportRank> rank_for_report(const std::vector<fitting::FitResult>& fits);

}  // namespace sievebench::jobs
