#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fitting/curve.h"
#include "fitting/fit_result.h"
#include "fitting/starts.h"

namespace sievebench::fitting {

// One registry row per process model (fitting/models/<model>.h). Parameters are described twice: the
// user parameters (param_names, physical units, what FitResult reports) and the internal
// parameterisation q used by the optimiser (log rates/time scales, logistic fractions, built-in
// orderings; bounds apply to q).
struct ModelInfo {
  std::string name;                      // registry keyword, snake_case
  int n_params = 0;
  std::vector<std::string> param_names;  // user parameters with units
  std::string equation;
  std::string reference;                 // citation with its verification status
  bool joint = false;                    // fits all class curves of a target at once (needs geometry)
  bool windowed = false;                 // fits a validity window only (not AICc-comparable)
  std::vector<double> example_params;    // representative user values inside the bounds (tests, bench)
  std::vector<double> lower_internal, upper_internal;

  std::vector<double> (*to_internal)(const std::vector<double>& user) = nullptr;
  std::vector<double> (*to_user)(const std::vector<double>& q) = nullptr;
  double (*predict_internal)(const double* q, double t_s, const CurveInfo&) = nullptr;
  // R and dR/dq by automatic differentiation (the same code path the fits use).
  void (*gradient_internal)(const double* q, double t_s, const CurveInfo&, double* value, double* grad) = nullptr;
  FitResult (*fit)(const FitTarget&, int curve_index, const FitOptions&) = nullptr;
  // "" when the FitOptions::fixed entries naming this model can be held (fitting/engine.h
  // hold_params), else why not, with *bad_index the offending entry.
  std::string (*check_fixed)(const std::vector<FixedParam>& fixed, std::size_t* bad_index) = nullptr;
};

// All registered models, in registry order.
const std::vector<ModelInfo>& registry();

// Registry row by keyword; throws std::invalid_argument listing the valid names when unknown.
const ModelInfo& find_model(std::string_view name);

// Comma-separated list of the registered keywords (for messages and --help).
std::string model_names();

// R(t) in user parameters.
double predict(const ModelInfo& m, const std::vector<double>& user_params, double t_s, const CurveInfo& info = {});

// THE entry point for the worker: every requested model on the target. Single-curve models give one
// FitResult per curve (curve_index = i); joint models one FitResult over the curves that have a
// diameter_m (curve_index = -1). Results are ordered by model_names, then curve. After all fits, a
// usable fit whose RMSE exceeds poor_fit_relative x the best usable full-curve RMSE of the same curve
// and poor_fit_floor becomes poor_fit. Throws std::invalid_argument for unknown model names (before
// fitting anything); never throws for bad data (statuses instead).
std::vector<FitResult> fit_models(const FitTarget& target, const std::vector<std::string>& model_names,
                                  const FitOptions& options = {});

// Checks FitOptions::fixed against the models to be fitted: every entry names one of model_names and
// one of its parameters, with a finite value inside the model's range, holdable (hold_params). Returns
// "" or the reason for the first bad entry (its index in *bad_index). fit_models throws
// std::invalid_argument with that reason before fitting anything.
std::string check_fixed_params(const std::vector<FixedParam>& fixed, const std::vector<std::string>& model_names,
                               std::size_t* bad_index = nullptr);

// For `sievebench fit-csv`: per-class curves on a common time base. remaining_by_class[c][i] is the
// amount of class c on the deck at t_s[i], as mass or fraction (each column is normalised to its first
// sample, so both work). When every column is a mass (looks_like_fraction false) and there are >= 2
// classes, the whole undersize (by mass, combine_by_mass) is appended as the last curve, labelled
// "undersize". diameters_m (optional, one per class) and deck enable joint models. sigma_by_class
// (optional; an empty entry = that class unweighted) is Curve::sigma per class in the unit of its
// column; the undersize gets sqrt(sum sigma^2) when every class has one.
std::vector<FitResult> fit_remaining_curves(const std::vector<double>& t_s,
                                            const std::vector<std::vector<double>>& remaining_by_class,
                                            const std::vector<std::string>& class_labels,
                                            const std::vector<std::string>& model_names,
                                            const FitOptions& options = {},
                                            const std::vector<double>& diameters_m = {},
                                            std::optional<DeckGeometry> deck = std::nullopt,
                                            const std::vector<std::vector<double>>& sigma_by_class = {});

// Quiets glog (used inside Ceres): minloglevel FATAL-only, stderr instead of log files. Call once at
// program start, before any fit; later calls are no-ops.
void silence_logging(const char* program_name = "sievebench");

}  // namespace sievebench::fitting
