#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fitting/curve.h"
#include "fitting/fit_status.h"

namespace sievebench::fitting {

// Error model of the fit (docs/fitting.md §5.4).
enum class ErrorModel {
  // Ordinary least squares on R(t). Standard errors s^2 (J^T J)^-1 are valid for independent,
  // equal-variance noise on R. For DEM curves (cumulative counts, lag-1 autocorrelation ~0.93) they are
  // ~10x too small: use replicate runs for uncertainty, or the Poisson model below.
  residual_ols,
  // Poisson likelihood of the passed counts per sampling interval plus the survivors at t_end, by IRLS
  // (weights 1/mu from the previous solve; the fixed point is the Poisson ML estimate). Needs
  // Curve::remaining_count with a sample at t = 0; the fitted and reported curve is then the COUNT
  // fraction N(t)/N0. SEs from the Fisher information (J_w^T J_w)^-1, no s^2 rescaling; they calibrate
  // when passage events are independent. AIC/BIC use the Poisson deviance.
  poisson_increments,
};

// A user parameter held at a value instead of fitted (`fit-csv --fix MODEL.PARAM=VALUE`). Entries
// name a model of the registry and one of its param_names; entries of other models are ignored by a
// fit. Held through the internal coordinates that parameter depends on alone (SubsetManifold): a
// parameter whose internal coordinates also drive another parameter (two_population k_slow_per_s is
// k_fast_per_s times a ratio) can only be held together with that one (check_fixed_params).
struct FixedParam {
  std::string model;
  std::string param;
  double value = kNaN;  // user units of that parameter
};

struct FitOptions {
  ErrorModel error_model = ErrorModel::residual_ols;
  int n_starts = 6;               // data-driven start + seeded jitters (+/-1 on every internal parameter)
  int n_agree_stop = 2;           // stop once this many starts reach the best cost (relative 1e-8)
  std::uint64_t seed = 20240601;  // multi-start seed (combined with the model name): reproducible fits
  int max_iterations = 300;       // active bounds need ~80 iterations (docs/fitting.md §3 pitfall 7)
  bool predictive = true;         // also fit t <= t_mid and predict t > t_mid (pred_* fields)
  int irls_passes = 4;            // Poisson weight updates
  double poor_fit_rmse = 0.05;    // absolute RMSE on R above which a fit is poor_fit [J]
  double poor_fit_relative = 5.0; // fit_models: RMSE > this x best RMSE of the same curve ...
  double poor_fit_floor = 0.01;   // ... and RMSE > this -> poor_fit [J]
  // With Curve::sigma (weighted least squares): false = covariance s^2 (J_w^T J_w)^-1 scaled by the
  // reduced chi^2 (lmfit scale_covar=True, scipy absolute_sigma=False: only the relative sizes of the
  // sigmas matter); true = (J_w^T J_w)^-1, the sigmas taken as absolute standard deviations (scipy
  // absolute_sigma=True), intervals from the normal quantile and AIC from chi^2 itself.
  bool absolute_sigma = false;
  std::vector<FixedParam> fixed;  // parameters held instead of fitted
};

// One fit of one model to one curve (or, for joint models, to all class curves of a target).
struct FitResult {
  std::string model;
  int curve_index = -1;       // index into FitTarget::curves; -1 = joint fit over the class curves
  std::string curve_label;
  FitStatus status = FitStatus::bad_input;
  std::string message;        // why the status is not ok (plus notes on the predictive refit); else empty

  std::vector<std::string> param_names;  // with units, e.g. "k_per_s", "tau_s", "n", "r_inf", "phi"
  std::vector<double> params;            // user units; NaN when not fitted
  // Standard errors of `params`: delta method G Cov_q G^T on the internal parameterisation q, with
  // Cov_q = s^2 (J^T J)^-1 (OLS, s^2 = SSE/(N - p)) or (J_w^T J_w)^-1 (Poisson) from our own SVD of the
  // checked Jacobian. Local (Wald) uncertainty only: no profile intervals. Parameters at a bound are held
  // fixed (conditional covariance) and get NaN, as do parameters held by FitOptions::fixed; all SEs are
  // NaN for `ambiguous` fits. Weighted fits: J_w = J / sigma_R row-wise, s^2 = chi^2/(N - p) or 1 (absolute_sigma).
  std::vector<double> std_errors;
  // "ols_wald"; "wls_wald" (weighted by 1/sigma^2, scaled by the reduced chi^2); "wls_absolute"
  // (weighted, sigma absolute: (J_w^T J_w)^-1); "poisson_fisher"; "none" (no SEs, e.g. every parameter fixed)
  std::string se_method;
  std::vector<double> correlation;       // row-major p x p correlation of `params` (NaN if no SEs)
  double cond_j = kNaN;                  // column-scaled condition number of J at the optimum (free columns)
  std::uint32_t bound_mask = 0;          // bit i set: internal parameter i at a bound

  int n_points = 0;      // data points fitted (summed over curves of a joint fit)
  int n_params = 0;      // p: parameters estimated (held ones not counted), for dof = N - p and AIC
  std::uint32_t fixed_mask = 0;  // bit i set: user parameter i held at its FitOptions::fixed value (SE NaN)
  bool weighted = false;         // residuals divided by Curve::sigma (weighted least squares)
  // chi^2 = sum ((R_model - R)/sigma_R)^2 when weighted, else the SSE (lmfit without uncertainties).
  double chi2 = kNaN;
  // Curve-shape metrics on R (count fraction for Poisson fits), over the fitted points:
  double sse = kNaN, rmse = kNaN, max_abs_err = kNaN;
  double r2 = kNaN;      // stored for readers; never used for ranking
  double lag1_autocorr = kNaN;
  // Information criteria, k = p + 1 (sigma counted) for OLS: AIC = N ln(SSE/N) + 2k (SSE/N floored at
  // 1e-30 for exact fits), AICc = AIC + 2k(k+1)/(N-k-1), BIC = N ln(SSE/N) + k ln N; weighted with
  // scaled covariance: chi^2 replaces the SSE (the common scale of the sigmas is estimated, k = p + 1);
  // weighted with absolute sigma and Poisson: chi^2 resp. the deviance replaces N ln(SSE/N) and k = p.
  double aic = kNaN, aicc = kNaN, bic = kNaN;
  // (model t_x - observed t_x)/observed t_x, x = 50 %, 90 % passed; NaN if not reached in the data or
  // by the model. Joint fits: the per-class value of largest magnitude.
  double t50_rel_err = kNaN, t90_rel_err = kNaN;
  // Out of sample: refit on t <= t_0 + (t_end - t_0)/2, predict t > that: RMSE on R and t90 error.
  double pred_rmse = kNaN, pred_t90_rel_err = kNaN;

  int iterations = 0;        // Ceres iterations summed over all solves
  int n_starts = 0;          // starts tried
  int n_starts_best = 0;     // starts reaching the best cost (relative 1e-8)
  std::string termination;   // Ceres termination of the best solve + its message
  double wall_time_s = 0.0;
  bool window_limited = false;  // fitted on a validity window only (power_law): not AICc-comparable
};

}  // namespace sievebench::fitting
