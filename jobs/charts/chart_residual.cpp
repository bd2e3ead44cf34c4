#include "jobs/charts/chart_residual.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/result_store.h"
#include "db/sqlite.h"
#include "fitting/fit_status.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/io/json_reader.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

bool usable_status(const std::string& status) {
  for (const auto s : {fitting::FitStatus::ok, fitting::FitStatus::at_bound, fitting::FitStatus::ambiguous}) {
    if (fitting::to_string(s) == status) return true;
  }
  return false;
}

std::size_t registry_index(const std::string& model) {
  const auto& reg = fitting::registry();
  for (std::size_t i = 0; i < reg.size(); ++i) {
    if (reg[i].name == model) return i;
  }
  return reg.size();
}

std::string millimetres(double d_m) {
  std::string s = number_text(std::round(d_m * 1e6) / 1e3);
  return s + " mm";
}

std::string panel_label(const fitting::Curve& curve, int scope) {
  if (scope == db::kScopeAllUndersize) return "whole undersize (passing classes by mass)";
  return "class " + std::to_string(scope) + " " + curve.label +
         (std::isfinite(curve.diameter_m) ? ", d = " + millimetres(curve.diameter_m) : std::string());
}

std::string scope_text(int scope) {
  return scope == db::kScopeAllUndersize ? std::string("undersize") : "class " + std::to_string(scope);
}

// Keeps the leading part of a windowed model's curve inside its validity window 1 - R <= 0.3.
void clip_to_window(ModelCurve& m) {
  std::size_t end = 0;
  while (end < m.remaining_fraction.size() && 1.0 - m.remaining_fraction[end] <= kPowerLawWindowMaxPassed) ++end;
  m.t_s.resize(end);
  m.remaining_fraction.resize(end);
}

std::string value_text(const json& v) { return v.is_number() ? number_text(v.get<double>()) : v.dump(); }

}  // namespace

ResidualChartInput residual_input(const std::vector<db::ResidualCurve>& classes, const std::vector<db::FitRecord>& fits,
                                  std::optional<fitting::DeckGeometry> deck, int n_grid) {
  ResidualChartInput in;
  const RunTarget rt = run_target(classes, deck);
  if (!rt.note.empty()) in.notes.push_back(rt.note);
  double t_end = 0.0;
  for (std::size_t i = 0; i < rt.target.curves.size(); ++i) {
    const fitting::Curve& cv = rt.target.curves[i];
    ResidualPanel p;
    p.scope = rt.scopes[i];
    p.label = panel_label(cv, p.scope);
    p.t_s = cv.t_s;
    for (double w : cv.remaining) p.remaining_fraction.push_back(cv.initial > 0.0 ? w / cv.initial : kChartNaN);
    if (!cv.t_s.empty()) t_end = std::max(t_end, *std::max_element(cv.t_s.begin(), cv.t_s.end()));
    in.panels.push_back(std::move(p));
  }
  const int n = std::max(n_grid, 2);
  std::vector<double> grid(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) grid[static_cast<std::size_t>(k)] = t_end * k / (n - 1);

  const auto info_for = [&](const fitting::Curve& cv) {
    fitting::CurveInfo ci;
    ci.diameter_m = cv.diameter_m;
    if (deck) {
      ci.aperture_m = deck->aperture_m;
      ci.wire_width_m = deck->wire_width_m;
    }
    return ci;
  };
  for (const db::FitRecord& rec : fits) {
    const fitting::ModelInfo* model = nullptr;
    try {
      model = &fitting::find_model(rec.model);
    } catch (const std::invalid_argument&) {
      in.notes.push_back("fit of unknown model '" + rec.model + "' (" + scope_text(rec.scope) + ") not drawn");
      continue;
    }
    const std::optional<std::vector<double>> params = stored_params(*model, rec.params_json);
    if (!params) {
      in.notes.push_back(rec.model + " (" + scope_text(rec.scope) + ", " + rec.status +
                         "): no finite stored parameters, not drawn");
      continue;
    }
    const bool usable = usable_status(rec.status);
    if (model->joint) {
      std::vector<double> mix(grid.size(), 0.0);
      double w0 = 0.0;
      for (std::size_t i = 0; i < rt.target.curves.size(); ++i) {
        const fitting::Curve& cv = rt.target.curves[i];
        if (rt.scopes[i] == db::kScopeAllUndersize) continue;
        ModelCurve m{rec.model, rec.status, usable, grid, evaluate_model(*model, *params, grid, info_for(cv))};
        for (std::size_t k = 0; k < grid.size(); ++k) mix[k] += cv.initial * m.remaining_fraction[k];
        w0 += cv.initial;
        in.panels[i].models.push_back(std::move(m));
      }
      for (std::size_t i = 0; i < rt.target.curves.size(); ++i) {
        if (rt.scopes[i] != db::kScopeAllUndersize || !(w0 > 0.0)) continue;
        ModelCurve m{rec.model, rec.status, usable, grid, mix};
        for (double& v : m.remaining_fraction) v /= w0;
        in.panels[i].models.push_back(std::move(m));
      }
      continue;
    }
    bool placed = false;
    for (std::size_t i = 0; i < rt.target.curves.size(); ++i) {
      if (rt.scopes[i] != rec.scope) continue;
      ModelCurve m{rec.model, rec.status, usable, grid,
                   evaluate_model(*model, *params, grid, info_for(rt.target.curves[i]))};
      if (model->windowed) clip_to_window(m);
      in.panels[i].models.push_back(std::move(m));
      placed = true;
    }
    if (!placed) in.notes.push_back(rec.model + " fit of " + scope_text(rec.scope) + ": no such curve in the run, not drawn");
  }
  for (ResidualPanel& p : in.panels) {
    std::stable_sort(p.models.begin(), p.models.end(), [](const ModelCurve& a, const ModelCurve& b) {
      return registry_index(a.model) < registry_index(b.model);
    });
  }
  return in;
}

ResidualChartInput load_residual_input(const std::string& db_path, std::int64_t job_id, int n_grid) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
  const std::optional<db::JobDetail> job = db::job_detail(c, db::JobId{job_id});
  if (!job) throw std::runtime_error("no job " + std::to_string(job_id) + " in " + db_path);
  const std::optional<db::RunId> run = db::run_for_job(c, db::JobId{job_id});
  if (!run) {
    throw std::runtime_error("job " + std::to_string(job_id) + " has no stored run (state " +
                             std::string(db::to_string(job->job.state)) + ")");
  }
  db::FitFilter ff;
  ff.run_id = *run;
  const std::vector<db::FitRecord> fits = db::list_fits(c, ff);
  ResidualChartInput in = residual_input(db::load_residual_curves(c, *run), fits,
                                         deck_geometry_from_scene(job->job.params_json), n_grid);
  in.sweep_name = job->job.sweep_name;
  in.job_id = job_id;
  in.run_id = run->value;
  in.seed = job->job.seed;
  const json axes = json::parse(job->job.axes_json, nullptr, false);
  if (axes.is_object()) {
    for (const auto& [pointer, value] : axes.items()) in.setting.emplace_back(pointer, value_text(value));
  }
  if (fits.empty()) in.notes.push_back("the run has no stored fits (run `sievebench fit`)");
  return in;
}

}  // namespace sievebench::jobs
