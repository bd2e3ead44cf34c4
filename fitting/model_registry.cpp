#include "fitting/model_registry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "fitting/fit_model.h"
#include "fitting/models/ferrara_preti.h"
#include "fitting/models/first_order.h"
#include "fitting/models/first_order_residue.h"
#include "fitting/models/gaudin_trials.h"
#include "fitting/models/nth_order.h"
#include "fitting/models/power_law.h"
#include "fitting/models/two_population.h"
#include "fitting/models/two_stage.h"
#include "fitting/models/weibull.h"

namespace sievebench::fitting {

namespace {

template <class M>
ModelInfo row() {
  using Ops = OpsFor<M>;
  ModelInfo m;
  m.name = std::string(M::kName);
  m.n_params = M::kNumParams;
  for (auto n : M::kParamNames) m.param_names.emplace_back(n);
  m.equation = std::string(M::kEquation);
  m.reference = std::string(M::kReference);
  m.joint = M::kJoint;
  m.windowed = requires(const std::vector<double>& r) { M::window_end(r); };
  m.example_params.assign(M::kExample.begin(), M::kExample.end());
  const auto lo = M::lower(), hi = M::upper();
  m.lower_internal.assign(lo.begin(), lo.end());
  m.upper_internal.assign(hi.begin(), hi.end());
  m.to_internal = [](const std::vector<double>& u) {
    std::vector<double> q(M::kNumParams);
    M::to_internal(u.data(), q.data());
    return q;
  };
  m.to_user = [](const std::vector<double>& q) {
    std::vector<double> u(M::kNumParams);
    M::to_user(q.data(), u.data());
    return u;
  };
  m.predict_internal = &Ops::predict;
  m.gradient_internal = &Ops::gradient;
  m.fit = &Ops::fit;
  m.check_fixed = &Ops::check_fixed;
  return m;
}

// THE model table: one row per model. Adding a model = one header in fitting/models/ + one row here.
std::vector<ModelInfo> build_registry() {
  return {
      row<FirstOrder>(),   row<FirstOrderResidue>(), row<Weibull>(),      row<NthOrder>(),
      row<TwoPopulation>(), row<TwoStage>(),         row<FerraraPreti>(), row<GaudinTrials>(),
      row<PowerLaw>(),
  };
}

}  // namespace

const std::vector<ModelInfo>& registry() {
  static const std::vector<ModelInfo> kRegistry = build_registry();
  return kRegistry;
}

std::string model_names() {
  std::string s;
  for (const ModelInfo& m : registry()) s += (s.empty() ? "" : ", ") + m.name;
  return s;
}

const ModelInfo& find_model(std::string_view name) {
  for (const ModelInfo& m : registry())
    if (m.name == name) return m;
  throw std::invalid_argument("unknown model '" + std::string(name) + "'; valid models: " + model_names());
}

double predict(const ModelInfo& m, const std::vector<double>& user_params, double t_s, const CurveInfo& info) {
  const std::vector<double> q = m.to_internal(user_params);
  return m.predict_internal(q.data(), t_s, info);
}

std::string check_fixed_params(const std::vector<FixedParam>& fixed, const std::vector<std::string>& names,
                               std::size_t* bad_index) {
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    auto fail = [&](std::string why) {
      if (bad_index) *bad_index = k;
      return why;
    };
    const ModelInfo* m = nullptr;
    for (const ModelInfo& r : registry())
      if (r.name == fixed[k].model) m = &r;
    if (!m) return fail("unknown model '" + fixed[k].model + "'; valid models: " + model_names());
    if (std::find(names.begin(), names.end(), m->name) == names.end())
      return fail("model " + m->name + " is not among the models fitted");
  }
  for (const std::string& n : names) {
    const std::string why = find_model(n).check_fixed(fixed, bad_index);
    if (!why.empty()) return why;
  }
  return "";
}

std::vector<FitResult> fit_models(const FitTarget& target, const std::vector<std::string>& names,
                                  const FitOptions& options) {
  std::vector<const ModelInfo*> models;
  for (const std::string& n : names) models.push_back(&find_model(n));
  if (const std::string why = check_fixed_params(options.fixed, names); !why.empty()) throw std::invalid_argument(why);
  std::vector<FitResult> out;
  for (const ModelInfo* m : models) {
    if (m->joint) {
      out.push_back(m->fit(target, -1, options));
    } else {
      for (std::size_t c = 0; c < target.curves.size(); ++c) out.push_back(m->fit(target, static_cast<int>(c), options));
    }
  }
  std::map<int, double> best;
  for (const FitResult& r : out) {
    if (r.curve_index < 0 || r.window_limited || !usable(r.status) || !std::isfinite(r.rmse)) continue;
    auto [it, inserted] = best.emplace(r.curve_index, r.rmse);
    if (!inserted) it->second = std::min(it->second, r.rmse);
  }
  for (FitResult& r : out) {
    if (r.curve_index < 0 || r.window_limited || !usable(r.status)) continue;
    const double b = best[r.curve_index];
    if (r.rmse > options.poor_fit_relative * b && r.rmse > options.poor_fit_floor) {
      r.status = FitStatus::poor_fit;
      r.message = "RMSE " + std::to_string(r.rmse) + " > " + std::to_string(options.poor_fit_relative) +
                  " x the best RMSE on this curve (" + std::to_string(b) + ")";
    }
  }
  return out;
}

std::vector<FitResult> fit_remaining_curves(const std::vector<double>& t_s,
                                            const std::vector<std::vector<double>>& remaining_by_class,
                                            const std::vector<std::string>& class_labels,
                                            const std::vector<std::string>& names, const FitOptions& options,
                                            const std::vector<double>& diameters_m, std::optional<DeckGeometry> deck,
                                            const std::vector<std::vector<double>>& sigma_by_class) {
  FitTarget target;
  target.deck = deck;
  bool all_mass = remaining_by_class.size() >= 2;
  for (std::size_t c = 0; c < remaining_by_class.size(); ++c) {
    Curve cv = curve_from_remaining(t_s, remaining_by_class[c],
                                    c < class_labels.size() ? class_labels[c] : "class " + std::to_string(c));
    if (c < diameters_m.size()) cv.diameter_m = diameters_m[c];
    if (c < sigma_by_class.size()) cv.sigma = sigma_by_class[c];
    all_mass = all_mass && !looks_like_fraction(cv.remaining) && cv.remaining.size() == t_s.size() &&
               !cv.remaining.empty() && std::isfinite(cv.remaining.front()) && cv.remaining.front() >= 0;
    target.curves.push_back(std::move(cv));
  }
  if (all_mass) target.curves.push_back(combine_by_mass(target.curves, "undersize"));
  return fit_models(target, names, options);
}

}  // namespace sievebench::fitting
