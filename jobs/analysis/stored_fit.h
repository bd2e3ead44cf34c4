// A stored fit as a curve: its parameters read back from fits.params_json and the model evaluated
// from them. Used by the prediction surfaces (jobs/analysis/prediction.h) and the charts.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fitting/model_registry.h"

namespace sievebench::jobs {

// R(t) of `model` with user parameters `params` at each of `t_s`; NaN where the model gives no
// finite value.
std::vector<double> evaluate_model(const fitting::ModelInfo& model, const std::vector<double>& params,
                                   const std::vector<double>& t_s, const fitting::CurveInfo& info);

// User parameters of a stored fit in the model's param_names order; nullopt if one is missing or not
// a finite number.
std::optional<std::vector<double>> stored_params(const fitting::ModelInfo& model, const std::string& params_json);

}  // namespace sievebench::jobs
