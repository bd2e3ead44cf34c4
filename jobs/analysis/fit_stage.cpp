#include "jobs/analysis/fit_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_listing.h"
#include "db/job_queue.h"
#include "db/migrations.h"
#include "db/result_store.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "fitting/model_registry.h"
#include "jobs/documents/scene_json.h"
#include "jobs/io/clock.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

// NaN/inf are not JSON: stored as null (fit_result_from_record reads them back as NaN).
json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
nlohmann::ordered_json ordered_number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

std::optional<double> finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

double number_or_nan(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : fitting::kNaN;
}

fitting::FitStatus parse_status(std::string_view text) {
  for (int i = 0; i <= static_cast<int>(fitting::FitStatus::non_monotone); ++i) {
    const auto s = static_cast<fitting::FitStatus>(i);
    if (fitting::to_string(s) == text) return s;
  }
  return fitting::FitStatus::bad_input;
}

std::optional<double> positive_number_at(const json& doc, const char* pointer) {
  const json::json_pointer p(pointer);
  if (!doc.contains(p) || !doc.at(p).is_number()) return std::nullopt;
  const double v = doc.at(p).get<double>();
  return std::isfinite(v) && v >= 0.0 ? std::optional<double>(v) : std::nullopt;
}

std::vector<std::string> models_from_json(std::string_view models_json) {
  std::vector<std::string> out;
  const json j = json::parse(models_json, nullptr, false);
  if (!j.is_array()) return out;
  for (const json& m : j) {
    if (m.is_string()) out.push_back(m.get<std::string>());
  }
  return out;
}

// Registry flag (a placeholder row of a run without curves has curve_index -1 too, but is no joint fit).
bool is_joint_model(const std::string& name) {
  for (const fitting::ModelInfo& m : fitting::registry()) {
    if (m.name == name) return m.joint;
  }
  return false;
}

struct RunContext {
  db::JobId job;
  db::SweepId sweep;
};

// run id -> its job and sweep (db::list_jobs carries run_id).
std::map<std::int64_t, RunContext> run_contexts(db::Connection& c, std::optional<db::SweepId> sweep) {
  db::JobListFilter f;
  f.sweep = sweep;
  std::map<std::int64_t, RunContext> out;
  for (const db::JobListRow& r : db::list_jobs(c, f)) {
    if (r.run_id) out[r.run_id->value] = {r.id, r.sweep_id};
  }
  return out;
}

RunFitReport fit_run_in_context(db::Connection& c, db::RunId run, const RunContext& ctx,
                                const FitStageOptions& options) {
  const std::optional<db::JobDetail> job = db::job_detail(c, ctx.job);
  const std::optional<db::SweepRow> sweep = db::get_sweep(c, ctx.sweep);
  if (!job || !sweep) throw std::runtime_error("run " + std::to_string(run.value) + ": its job or sweep is gone");
  return fit_run(c, run, job->job.params_json, sweep->fit_models_json, options);
}

}  // namespace

std::optional<fitting::DeckGeometry> deck_geometry_from_scene(std::string_view scene_json) {
  const json doc = json::parse(scene_json, nullptr, false);
  if (!doc.is_object()) return std::nullopt;
  const std::optional<double> a = positive_number_at(doc, kApertureMPointer);
  if (!a || *a <= 0.0) return std::nullopt;
  std::optional<double> w = positive_number_at(doc, kBarWidthMPointer);
  if (!w) w = positive_number_at(doc, kWireDiameterMPointer);
  fitting::DeckGeometry g;
  g.aperture_m = *a;
  g.wire_width_m = w ? *w : fitting::kNaN;
  return g;
}

RunTarget run_target(const std::vector<db::ResidualCurve>& classes, std::optional<fitting::DeckGeometry> deck) {
  RunTarget out;
  out.target.deck = deck;
  const bool have_aperture = deck && std::isfinite(deck->aperture_m);
  for (const db::ResidualCurve& rc : classes) {
    // A sphere (clump: its sieve diameter) can pass a clear square/round aperture only if d < a.
    if (have_aperture && !(rc.diameter_m < deck->aperture_m)) continue;
    if (!(rc.initial_mass_kg > 0.0) || rc.t_s.empty()) continue;
    fitting::Curve cv = fitting::curve_from_remaining(rc.t_s, rc.mass_kg, rc.name);
    cv.initial = rc.initial_mass_kg;
    cv.remaining_count.assign(rc.count.begin(), rc.count.end());
    cv.diameter_m = rc.diameter_m;
    out.target.curves.push_back(std::move(cv));
    out.scopes.push_back(rc.size_class);
  }
  if (out.target.curves.empty()) {
    out.note = classes.empty() ? "run has no size classes"
                               : "no size class with mass below the aperture (nothing can pass)";
    return out;
  }
  try {
    out.target.curves.push_back(fitting::combine_by_mass(out.target.curves, "undersize"));
    out.scopes.push_back(db::kScopeAllUndersize);
  } catch (const std::invalid_argument& e) {
    out.note = std::string("whole undersize not fitted: ") + e.what();
  }
  return out;
}

std::string interval_label(const std::string& class_name, double lower_m, double upper_m) {
  auto mm = [](double m) {
    std::ostringstream o;
    o.precision(4);
    o << m * 1e3;
    return o.str();
  };
  return class_name + "[" + mm(lower_m) + "-" + mm(upper_m) + " mm]";
}

RunTarget interval_target(const std::vector<db::IntervalCurve>& intervals, std::optional<fitting::DeckGeometry> deck) {
  RunTarget out;
  out.target.deck = deck;
  const bool have_aperture = deck && std::isfinite(deck->aperture_m);
  std::vector<std::string> no_mass, cannot_pass;
  for (const db::IntervalCurve& iv : intervals) {
    const std::string label = interval_label(iv.class_name, iv.lower_m, iv.upper_m);
    // Every particle of the interval has d >= lower_m: none can pass a clear aperture a <= lower_m.
    if (have_aperture && !(iv.lower_m < deck->aperture_m)) {
      cannot_pass.push_back(label);
      continue;
    }
    if (!(iv.initial_mass_kg > 0.0) || iv.t_s.empty()) {
      no_mass.push_back(label);
      continue;
    }
    fitting::Curve cv = fitting::curve_from_remaining(iv.t_s, iv.mass_kg, label);
    cv.initial = iv.initial_mass_kg;
    cv.remaining_count.assign(iv.count.begin(), iv.count.end());
    // Representative size for the geometry models (gaudin_trials, defined for 0 < d < a): the
    // midpoint of the part of the interval that can pass, [lower_m, min(upper_m, a)).
    cv.diameter_m = 0.5 * (iv.lower_m + (have_aperture ? std::min(iv.upper_m, deck->aperture_m) : iv.upper_m));
    out.target.curves.push_back(std::move(cv));
    out.scopes.push_back(iv.interval);
  }
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  if (!no_mass.empty()) out.note = "sieve intervals not fitted, no initial mass: " + list(no_mass);
  if (!cannot_pass.empty()) {
    out.note += std::string(out.note.empty() ? "" : "; ") +
                "sieve intervals not fitted, at or above the aperture (nothing can pass): " + list(cannot_pass);
  }
  return out;
}

std::vector<std::string> resolve_models(const std::vector<std::string>& models) {
  std::vector<std::string> out;
  if (models.empty()) {
    for (const fitting::ModelInfo& m : fitting::registry()) out.push_back(m.name);
    return out;
  }
  std::set<std::string> seen;
  for (const std::string& m : models) {
    fitting::find_model(m);  // throws std::invalid_argument listing the valid names
    if (seen.insert(m).second) out.push_back(m);
  }
  return out;
}

db::FitRecord to_fit_record(const fitting::FitResult& f, db::RunId run, int scope, double fitted_at) {
  db::FitRecord r;
  r.run_id = run;
  r.scope = scope;
  r.model = f.model;
  r.status = std::string(fitting::to_string(f.status));
  r.message = f.message;
  // Insertion order = the model's parameter order (ordered_json), so readers get it back.
  nlohmann::ordered_json params = nlohmann::ordered_json::object(), ses = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < f.param_names.size(); ++i) {
    params[f.param_names[i]] = ordered_number_or_null(i < f.params.size() ? f.params[i] : fitting::kNaN);
    ses[f.param_names[i]] = ordered_number_or_null(i < f.std_errors.size() ? f.std_errors[i] : fitting::kNaN);
  }
  r.params_json = params.dump();
  r.std_errors_json = ses.dump();
  r.se_method = f.se_method;
  json corr = json::array();
  for (double v : f.correlation) corr.push_back(number_or_null(v));
  const json extra = {
      {"curve_label", f.curve_label},
      {"joint", is_joint_model(f.model)},
      {"window_limited", f.window_limited},
      {"aic", number_or_null(f.aic)},
      {"lag1_autocorr", number_or_null(f.lag1_autocorr)},
      {"cond_j", number_or_null(f.cond_j)},
      {"bound_mask", f.bound_mask},
      {"correlation", corr},
      {"pred_t90_rel_err", number_or_null(f.pred_t90_rel_err)},
      {"n_params", f.n_params},
      {"n_starts", f.n_starts},
      {"n_starts_best", f.n_starts_best},
      {"termination", f.termination},
  };
  r.extra_json = extra.dump();
  r.n_points = f.n_points;
  r.sse = finite(f.sse);
  r.rmse = finite(f.rmse);
  r.max_abs_err = finite(f.max_abs_err);
  r.r2 = finite(f.r2);
  r.aicc = finite(f.aicc);
  r.bic = finite(f.bic);
  r.t50_rel_err = finite(f.t50_rel_err);
  r.t90_rel_err = finite(f.t90_rel_err);
  r.predictive_rmse = finite(f.pred_rmse);
  r.iterations = f.iterations;
  r.wall_time_s = f.wall_time_s;
  r.fitted_at = fitted_at;
  return r;
}

fitting::FitResult fit_result_from_record(const db::FitRecord& r) {
  fitting::FitResult f;
  f.model = r.model;
  f.curve_index = r.scope;
  f.status = parse_status(r.status);
  f.message = r.message;
  const auto params = nlohmann::ordered_json::parse(r.params_json, nullptr, false);
  const json ses = json::parse(r.std_errors_json, nullptr, false);
  if (params.is_object()) {
    for (const auto& [k, v] : params.items()) {
      f.param_names.push_back(k);
      f.params.push_back(v.is_number() ? v.get<double>() : fitting::kNaN);
      f.std_errors.push_back(ses.is_object() ? number_or_nan(ses, k.c_str()) : fitting::kNaN);
    }
  }
  f.se_method = r.se_method;
  const json extra = json::parse(r.extra_json, nullptr, false);
  if (extra.is_object()) {
    f.curve_label = extra.value("curve_label", std::string());
    f.window_limited = extra.value("window_limited", false);
    f.aic = number_or_nan(extra, "aic");
    f.lag1_autocorr = number_or_nan(extra, "lag1_autocorr");
    f.cond_j = number_or_nan(extra, "cond_j");
    f.pred_t90_rel_err = number_or_nan(extra, "pred_t90_rel_err");
    f.n_params = extra.value("n_params", 0);
    if (extra.value("joint", false)) f.curve_index = -1;
  }
  f.n_points = static_cast<int>(r.n_points);
  f.sse = r.sse.value_or(fitting::kNaN);
  f.rmse = r.rmse.value_or(fitting::kNaN);
  f.max_abs_err = r.max_abs_err.value_or(fitting::kNaN);
  f.r2 = r.r2.value_or(fitting::kNaN);
  f.aicc = r.aicc.value_or(fitting::kNaN);
  f.bic = r.bic.value_or(fitting::kNaN);
  f.t50_rel_err = r.t50_rel_err.value_or(fitting::kNaN);
  f.t90_rel_err = r.t90_rel_err.value_or(fitting::kNaN);
  f.pred_rmse = r.predictive_rmse.value_or(fitting::kNaN);
  f.iterations = static_cast<int>(r.iterations);
  f.wall_time_s = r.wall_time_s;
  return f;
}

RunFitReport fit_run(db::Connection& c, db::RunId run, std::string_view scene_json,
                     std::string_view sweep_models_json, const FitStageOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RunFitReport rep;
  rep.run = run;
  const std::vector<std::string> requested =
      resolve_models(options.models.empty() ? models_from_json(sweep_models_json) : options.models);
  // Models still to fit in one fit table (all requested with refit).
  auto missing = [&](const std::vector<db::FitRecord>& stored) {
    if (options.refit) return requested;
    std::set<std::string> done;
    for (const db::FitRecord& f : stored) done.insert(f.model);
    std::vector<std::string> todo;
    for (const std::string& m : requested)
      if (!done.count(m)) todo.push_back(m);
    return todo;
  };
  db::FitFilter ff;
  ff.run_id = run;
  const std::vector<std::string> todo = missing(options.refit ? std::vector<db::FitRecord>{} : db::list_fits(c, ff));
  rep.n_skipped = static_cast<int>(requested.size() - todo.size());
  const std::vector<db::IntervalCurve> intervals = db::load_interval_curves(c, run);
  const std::vector<std::string> interval_todo =
      intervals.empty() ? std::vector<std::string>{}
                        : missing(options.refit ? std::vector<db::FitRecord>{} : db::list_interval_fits(c, ff));
  if (todo.empty() && interval_todo.empty()) {
    if (options.models.empty()) db::clear_fits_pending(c, run);  // the sweep's models are all there
    return rep;
  }

  const std::optional<fitting::DeckGeometry> deck = deck_geometry_from_scene(scene_json);
  const SystemClock clock;
  auto add_note = [&](const std::string& note) {
    if (!note.empty()) rep.note += (rep.note.empty() ? "" : "; ") + note;
  };
  // fitting::fit_models on a target, each result stored by `store` under its curve's scope (`whole`:
  // a joint fit, or a curve the target does not list).
  auto fit_and_store = [&](const RunTarget& rt, const std::vector<std::string>& models, int whole,
                           db::FitId (*store)(db::Connection&, const db::FitRecord&)) {
    const std::vector<fitting::FitResult> fits = fitting::fit_models(rt.target, models, options.fit);
    const double now = clock.now_s();
    for (const fitting::FitResult& f : fits) {
      const int scope = f.curve_index >= 0 && static_cast<std::size_t>(f.curve_index) < rt.scopes.size()
                            ? rt.scopes[static_cast<std::size_t>(f.curve_index)]
                            : whole;
      store(c, to_fit_record(f, run, scope, now));
      ++rep.n_written;
      rep.n_usable += fitting::usable(f.status);
    }
    return static_cast<int>(fits.size());
  };
  if (!todo.empty()) {
    const RunTarget rt = run_target(db::load_residual_curves(c, run), deck);
    add_note(rt.note);
    if (rt.target.curves.empty()) {
      for (const std::string& m : todo) {
        fitting::FitResult f;
        f.model = m;
        f.status = fitting::FitStatus::bad_input;
        f.message = rt.note;
        db::upsert_fit(c, to_fit_record(f, run, db::kScopeAllUndersize, clock.now_s()));
        ++rep.n_written;
      }
    } else {
      fit_and_store(rt, todo, db::kScopeAllUndersize, &db::upsert_fit);
    }
  }
  if (!interval_todo.empty()) {
    // An interval that cannot be fitted (no initial mass, above the aperture) gets no row: its reason
    // is the note, never a row that reads as a model failure.
    const RunTarget it = interval_target(intervals, deck);
    add_note(it.note);
    if (!it.target.curves.empty())
      rep.n_interval_written = fit_and_store(it, interval_todo, db::kIntervalJoint, &db::upsert_interval_fit);
  }
  if (options.models.empty()) db::clear_fits_pending(c, run);  // the sweep's models are written
  rep.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

RunFitReport fit_run(db::Connection& c, db::RunId run, const FitStageOptions& options) {
  const auto contexts = run_contexts(c, std::nullopt);
  const auto it = contexts.find(run.value);
  if (it == contexts.end()) throw std::runtime_error("no run " + std::to_string(run.value) + " in the database");
  return fit_run_in_context(c, run, it->second, options);
}

std::vector<RunFitReport> fit_runs(db::Connection& c, const FitSelection& selection, const FitStageOptions& options,
                                   const std::function<void(const RunFitReport&)>& on_run) {
  if (!options.models.empty()) resolve_models(options.models);  // reject unknown names before any fit
  const auto contexts = run_contexts(c, selection.sweep);
  std::vector<db::RunId> runs;
  if (options.refit) {
    for (const auto& [id, ctx] : contexts) runs.push_back(db::RunId{id});
  } else {
    // Per sweep: its own model list (an empty list means every model, which SQL cannot expand).
    std::vector<db::SweepRow> sweeps;
    if (selection.sweep) {
      if (auto s = db::get_sweep(c, *selection.sweep)) sweeps.push_back(*s);
    } else {
      sweeps = db::list_sweeps(c);
    }
    std::set<std::int64_t> ids;
    for (const db::SweepRow& s : sweeps) {
      const std::vector<std::string> models =
          resolve_models(options.models.empty() ? models_from_json(s.fit_models_json) : options.models);
      for (db::RunId r : db::runs_missing_fits(c, s.id, models)) ids.insert(r.value);
    }
    for (std::int64_t id : ids) runs.push_back(db::RunId{id});
  }
  std::vector<RunFitReport> out;
  for (db::RunId r : runs) {
    const auto it = contexts.find(r.value);
    if (it == contexts.end()) continue;
    out.push_back(fit_run_in_context(c, r, it->second, options));
    out.back().position = out.size();
    out.back().total = runs.size();
    if (on_run) on_run(out.back());
  }
  return out;
}

std::vector<RunFitReport> fit_database(const std::string& db_path, const std::string& sweep_name_or_id,
                                       const FitStageOptions& options,
                                       const std::function<void(const RunFitReport&)>& on_run) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  db::Connection c = db::Connection::open(db_path);
  db::migrate(c);
  FitSelection sel;
  if (!sweep_name_or_id.empty()) {
    std::optional<db::SweepRow> s = db::find_sweep(c, sweep_name_or_id);
    if (!s && sweep_name_or_id.find_first_not_of("0123456789") == std::string::npos) {
      s = db::get_sweep(c, db::SweepId{std::stoll(sweep_name_or_id)});
    }
    if (!s) throw std::runtime_error("no sweep '" + sweep_name_or_id + "' in " + db_path);
    sel.sweep = s->id;
  }
  return fit_runs(c, sel, options, on_run);
}

}  // namespace sievebench::jobs
