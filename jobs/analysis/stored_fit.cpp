#include "jobs/analysis/stored_fit.h"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

namespace sievebench::jobs {

std::vector<double> evaluate_model(const fitting::ModelInfo& model, const std::vector<double>& params,
                                   const std::vector<double>& t_s, const fitting::CurveInfo& info) {
  std::vector<double> r;
  r.reserve(t_s.size());
  for (double t : t_s) {
    const double v = fitting::predict(model, params, t, info);
    r.push_back(std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN());
  }
  return r;
}

std::optional<std::vector<double>> stored_params(const fitting::ModelInfo& model, const std::string& params_json) {
  const nlohmann::json j = nlohmann::json::parse(params_json, nullptr, false);
  if (!j.is_object()) return std::nullopt;
  std::vector<double> out;
  for (const std::string& name : model.param_names) {
    const auto it = j.find(name);
    if (it == j.end() || !it->is_number() || !std::isfinite(it->get<double>())) return std::nullopt;
    out.push_back(it->get<double>());
  }
  return out;
}

}  // namespace sievebench::jobs
