#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fitting/curve.h"
#include "fitting/fit_result.h"
#include "fitting/starts.h"

namespace ceres {
class CostFunction;
}

namespace sievebench::fitting {

// Data a residual functor reads. Residuals per curve with n samples: n (OLS: R_model - R at every
// sample; Poisson: n - 1 interval increments plus the survivors at t_end), each times weights[j].
struct ResidualData {
  std::vector<PreparedCurve> curves;
  std::vector<CurveInfo> info;
  bool poisson = false;
  std::vector<double> weights;  // one per residual; updated between IRLS solves
  std::size_t n_residuals = 0;
};

// Type-erased model operations; built from a model struct by fitting/fit_model.h.
struct ModelOps {
  std::string name;
  std::vector<std::string> param_names;
  int n_params = 0;
  bool joint = false;
  std::size_t (*window_end)(const std::vector<double>& r) = nullptr;  // windowed models only
  ceres::CostFunction* (*make_cost)(const ResidualData*) = nullptr;
  double (*predict)(const double* q, double t_s, const CurveInfo&) = nullptr;
  void (*to_user)(const double* q, double* u, double* du_dq) = nullptr;  // du_dq row-major p x p
  void (*to_internal)(const double* u, double* q) = nullptr;
  void (*initial_guess)(const StartData&, double* q) = nullptr;
  // Optional (models with assumptions beyond the curve shape, gaudin_trials): which assumption the
  // data contradict, as one sentence, or "" when none is detected; prefixed to the message of a fit
  // that is not ok. Never changes a status.
  std::string (*diagnose)(const StartData&, const double* q) = nullptr;
  std::vector<double> lower, upper;  // internal bounds
  std::vector<double> example;       // representative user parameters (kExample)
};

// Internal coordinates held constant for the FitOptions::fixed entries of one model.
struct HeldParams {
  std::vector<bool> held;        // per internal coordinate
  std::vector<double> q;         // held value (internal), NaN where free
  std::vector<double> user;      // fixed user values (reported exactly as given), NaN where free
  std::uint32_t user_mask = 0;   // bit i: user parameter i fixed
  int n_user = 0;                // user parameters fixed (subtracted from p)
};
// Resolves the entries of `fixed` naming ops.name: a set S of user parameters can be held when the
// internal coordinates they depend on (non-zero columns of du/dq at the example parameters: the
// parameterisations are structural, a zero is exact) are exactly |S| many; those coordinates are then
// set from to_internal and checked to reproduce the values and to lie within the internal bounds.
// Returns "" or why not (unknown parameter, duplicate, not a number, outside the range, coupled),
// with *bad_index (if given) the offending entry of `fixed`.
std::string hold_params(const ModelOps& ops, const std::vector<FixedParam>& fixed, HeldParams& out,
                        std::size_t* bad_index = nullptr);

// The whole fit of one model (fitting/fit.cpp): validation, windowing, multi-start, IRLS, checks,
// covariance, metrics, predictive refit. curve_index selects the curve for single-curve models and
// is ignored (-1) for joint models, which use every curve with a finite diameter_m.
FitResult run_fit(const ModelOps& ops, const FitTarget& target, int curve_index, const FitOptions& opt);

}  // namespace sievebench::fitting
