#pragma once

#include <string_view>

namespace sievebench::fitting {

// Outcome of one fit. A fit is `ok` only if every check in fitting/fit.cpp passed; otherwise the first
// failing status (in the order below, degenerate-input checks first) is stored. Ceres' own
// termination type is never trusted alone (docs/fitting.md §5.5).
enum class FitStatus {
  ok,               // converged (own relative-offset check), interior, well conditioned, RMSE acceptable
  at_bound,         // usable; some parameter within 1e-6 of the bound span; its SE is NaN (conditional cov.)
  ambiguous,        // usable; column-scaled cond(J) >= 1e8 or |corr| >= 0.9999: SEs are NaN
  poor_fit,         // RMSE on R > FitOptions::poor_fit_rmse, or (fit_models) > poor_fit_relative x best
  not_converged,    // Ceres NO_CONVERGENCE after a retry, or the relative-offset criterion failed
  eval_failed,      // Ceres FAILURE, non-finite cost, parameters or Jacobian
  too_few_points,   // N < max(p + 2, 8) (after windowing for windowed models)
  bad_input,        // non-finite values, length mismatch, W0 <= 0 (all-zero mass), negative values, ...
  no_passage,       // total drop of R < max(3 sigma_hat, 0.01): nothing to fit
  instant_passage,  // R < 0.01 at the first sample after t = 0: only a lower bound on the rate exists
  non_monotone,     // R rises above its running minimum by > max(0.05, 8 sigma_hat): mass returns
};

std::string_view to_string(FitStatus s);

// True for fits whose parameters may be used (ok, at_bound, ambiguous); everything else counts as a
// failure (worst rank) in fitting/select.h.
constexpr bool usable(FitStatus s) {
  return s == FitStatus::ok || s == FitStatus::at_bound || s == FitStatus::ambiguous;
}

}  // namespace sievebench::fitting
