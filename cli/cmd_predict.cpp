// `sievebench predict --sweep S --at AXIS=VALUE ... [--model M] [--format table|csv|json]`: the
// residual curves R(t) one process model predicts at an operating point the sweep did not simulate,
// from surrogates of its parameters over the swept axes (jobs/analysis/prediction.h: formulas, band, noise).
// `--validate`: leave-one-point-out over the design instead (no --at). `--measured FILE.csv` (the
// `fit-csv` layout, cli/batch_csv.h) compares a measured curve with the prediction.
//
// JSON (--format json): {"model", "at": {pointer: value}, "extrapolation", "parameters": {name:
// {"mean", "sd"}} (the whole undersize, or the joint fit), "parameters_by_scope": {scope: {...}},
// "curves": [{"scope", "t_s", "remaining_fraction", "lower", "upper"}], "surrogate": {"kind",
// "cv_rmse", "candidates"}, "measured" (with --measured)}; with --validate: {"points": [{"at",
// "max_abs_delta_r", "rms_delta_r", "inside_band_fraction", "noise_floor", "n_seeds", "extrapolation",
// "surrogate"}], "summary": {...}}.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/batch_csv.h"
#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/table.h"
#include "jobs/io/input_file.h"
#include "jobs/analysis/prediction.h"

namespace sievebench::cli {

std::string validate_model_name(const std::string& name);  // cli/cmd_fit.cpp

namespace {

using ojson = nlohmann::ordered_json;

ojson num(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

ojson numbers(const std::vector<double>& v) {
  ojson a = ojson::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

// People's tables: 4 significant digits.
Cell short_cell(double v) {
  if (!std::isfinite(v)) return Cell();
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return Cell(std::string(buf));
}

ojson estimates_json(const std::vector<jobs::ParameterEstimate>& est) {
  ojson o = ojson::object();
  for (const auto& e : est) o[e.name] = {{"mean", num(e.mean)}, {"sd", num(e.sd)}};
  return o;
}

ojson at_json(const std::vector<std::pair<std::string, double>>& at) {
  ojson o = ojson::object();
  for (const auto& [p, v] : at) o[p] = v;
  return o;
}

// The parameters shown at the top level: the whole undersize (or the joint fit stored there).
const std::vector<jobs::ParameterEstimate>* headline_parameters(const jobs::Prediction& p) {
  for (const auto& [scope, est] : p.parameters) {
    if (scope == "undersize") return &est;
  }
  return p.parameters.empty() ? nullptr : &p.parameters.front().second;
}

std::string at_text(const std::vector<std::pair<std::string, double>>& at) {
  std::string s;
  for (const auto& [p, v] : at) s += (s.empty() ? "" : ", ") + p + " = " + cell_text(short_cell(v));
  return s;
}

int print_prediction(const jobs::Prediction& p, const std::vector<jobs::MeasuredComparison>& measured, bool with_measured,
                     Format format) {
  if (p.extrapolation) {
    std::cerr << "sievebench predict: warning: the point lies outside the convex hull of the design points "
                 "(extrapolation): the surface is not supported by data there\n";
  }
  Table params{{"scope", "parameter", "mean", "sd"}, {}};
  for (const auto& [scope, est] : p.parameters) {
    for (const auto& e : est) {
      params.rows.push_back({scope, e.name, format == Format::table ? short_cell(e.mean) : number_cell(e.mean),
                             format == Format::table ? short_cell(e.sd) : number_cell(e.sd)});
    }
  }
  Table cmp{{"scope", "n_samples", "max_abs_delta_r", "inside_band_fraction", "fit_status", "fitted_parameters"}, {}};
  for (const auto& m : measured) {
    std::string fitted;
    for (const auto& e : m.fitted) fitted += (fitted.empty() ? "" : "; ") + e.name + "=" + cell_text(short_cell(e.mean));
    cmp.rows.push_back({m.scope, static_cast<std::int64_t>(m.n_samples), short_cell(m.max_abs_delta_r),
                        short_cell(m.inside_band_fraction), m.fit_status, fitted});
  }
  if (format == Format::json) {
    ojson out{{"model", p.model}, {"at", at_json(p.at)}, {"extrapolation", p.extrapolation}};
    const auto* head = headline_parameters(p);
    out["parameters"] = head ? estimates_json(*head) : ojson::object();
    ojson by_scope = ojson::object();
    for (const auto& [scope, est] : p.parameters) by_scope[scope] = estimates_json(est);
    out["parameters_by_scope"] = by_scope;
    ojson curves = ojson::array();
    for (const auto& c : p.curves) {
      curves.push_back({{"scope", c.label},
                        {"t_s", numbers(c.t_s)},
                        {"remaining_fraction", numbers(c.remaining_fraction)},
                        {"lower", numbers(c.lower)},
                        {"upper", numbers(c.upper)}});
    }
    out["curves"] = curves;
    ojson candidates = ojson::array();
    for (const auto& c : p.candidates) candidates.push_back({{"kind", jobs::to_string(c.kind)}, {"cv_rmse", num(c.cv_rmse)}});
    out["surrogate"] = {{"kind", jobs::to_string(p.surrogate.kind)}, {"cv_rmse", num(p.surrogate.cv_rmse)},
                        {"candidates", candidates}};
    if (with_measured) {
      ojson m = ojson::array();
      for (const auto& c : measured) {
        m.push_back({{"scope", c.scope}, {"n_samples", c.n_samples}, {"max_abs_delta_r", num(c.max_abs_delta_r)},
                     {"inside_band_fraction", num(c.inside_band_fraction)}, {"fit_status", c.fit_status},
                     {"fitted", estimates_json(c.fitted)}});
      }
      out["measured"] = m;
    }
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  if (format == Format::csv) {
    Table curves{{"scope", "t_s", "remaining_fraction", "lower", "upper"}, {}};
    for (const auto& c : p.curves) {
      for (std::size_t i = 0; i < c.t_s.size(); ++i) {
        curves.rows.push_back({c.label, number_cell(c.t_s[i]), number_cell(c.remaining_fraction[i]),
                               number_cell(c.lower[i]), number_cell(c.upper[i])});
      }
    }
    std::vector<std::pair<std::string, Table>> sections{{"parameters", params}, {"curves", curves}};
    if (with_measured) sections.emplace_back("measured", cmp);
    print_sections(sections, format, std::cout);
    return kExitOk;
  }
  std::cout << "model " << p.model << " at " << at_text(p.at) << (p.extrapolation ? "  [EXTRAPOLATION]" : "") << "\n"
            << "surrogate " << jobs::to_string(p.surrogate.kind) << ", leave-one-point-out curve RMSE "
            << cell_text(short_cell(p.surrogate.cv_rmse)) << " (";
  for (std::size_t i = 0; i < p.candidates.size(); ++i) {
    std::cout << (i ? ", " : "") << jobs::to_string(p.candidates[i].kind) << " " << cell_text(short_cell(p.candidates[i].cv_rmse));
  }
  std::cout << ")\nband: 95 % for one new DEM run (surface uncertainty + replicate scatter)\n\n";
  // At most 11 of the sample times, evenly spread.
  Table curves{{"t_s"}, {}};
  for (const auto& c : p.curves) curves.columns.push_back(c.label + " R [2.5%, 97.5%]");
  if (!p.curves.empty()) {
    const std::size_t n = p.curves.front().t_s.size();
    const std::size_t step = std::max<std::size_t>(1, (n + 9) / 10);
    for (std::size_t i = 0; i < n; i += step) {
      std::vector<Cell> row{short_cell(p.curves.front().t_s[i])};
      for (const auto& c : p.curves) {
        row.push_back(cell_text(short_cell(c.remaining_fraction[i])) + " [" + cell_text(short_cell(c.lower[i])) + ", " +
                      cell_text(short_cell(c.upper[i])) + "]");
      }
      curves.rows.push_back(std::move(row));
    }
  }
  std::vector<std::pair<std::string, Table>> sections{{"parameters", params}, {"curves", curves}};
  if (with_measured) sections.emplace_back("measured", cmp);
  print_sections(sections, format, std::cout);
  return kExitOk;
}

int print_validation(const jobs::Validation& v, const std::string& model, Format format) {
  if (format == Format::json) {
    ojson points = ojson::array();
    for (const auto& p : v.points) {
      points.push_back({{"at", at_json(p.at)},
                        {"max_abs_delta_r", num(p.max_abs_delta_r)},
                        {"rms_delta_r", num(p.rms_delta_r)},
                        {"inside_band_fraction", num(p.inside_band_fraction)},
                        {"noise_floor", num(p.noise_floor)},
                        {"n_seeds", p.n_seeds},
                        {"extrapolation", p.extrapolation},
                        {"surrogate", p.kind}});
    }
    ojson out{{"model", model}, {"points", points}};
    out["summary"] = {{"n_points", v.n_points},
                      {"median_max_abs_delta_r", num(v.median_max_abs_delta_r)},
                      {"max_max_abs_delta_r", num(v.max_max_abs_delta_r)},
                      {"median_rms_delta_r", num(v.median_rms_delta_r)},
                      {"median_noise_floor", num(v.median_noise_floor)},
                      {"median_ratio_to_noise_floor", num(v.median_ratio_to_noise_floor)},
                      {"inside_band_fraction", num(v.inside_band_fraction)},
                      {"notes", v.notes}};
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  const bool people = format == Format::table;
  const auto cell = [&](double x) { return people ? short_cell(x) : number_cell(x); };
  Table t{{}, {}};
  if (!v.points.empty()) {
    for (const auto& [pointer, value] : v.points.front().at) t.columns.push_back(pointer);
  }
  for (const char* c : {"n_seeds", "max_abs_delta_r", "rms_delta_r", "inside_band_fraction", "noise_floor",
                        "ratio_to_noise_floor", "extrapolation", "surrogate"}) {
    t.columns.emplace_back(c);
  }
  for (const auto& p : v.points) {
    std::vector<Cell> row;
    for (const auto& [pointer, value] : p.at) row.push_back(cell(value));
    row.push_back(static_cast<std::int64_t>(p.n_seeds));
    row.push_back(cell(p.max_abs_delta_r));
    row.push_back(cell(p.rms_delta_r));
    row.push_back(cell(p.inside_band_fraction));
    row.push_back(cell(p.noise_floor));
    row.push_back(cell(p.noise_floor > 0.0 ? p.max_abs_delta_r / p.noise_floor : std::nan("")));
    row.push_back(std::string(p.extrapolation ? "yes" : "no"));
    row.push_back(p.kind);
    t.rows.push_back(std::move(row));
  }
  if (people) {
    std::cout << "leave-one-point-out validation of model " << model << ": " << v.n_points
              << " points; each predicted without its own runs, against its seed-mean DEM curves (t > 0)\n"
              << "median max |dR| " << cell_text(short_cell(v.median_max_abs_delta_r)) << ", worst "
              << cell_text(short_cell(v.max_max_abs_delta_r)) << "; median noise floor (one run's sd) "
              << cell_text(short_cell(v.median_noise_floor)) << "; median ratio "
              << cell_text(short_cell(v.median_ratio_to_noise_floor)) << "; DEM samples inside the 95 % band "
              << cell_text(short_cell(v.inside_band_fraction)) << "\n\n";
  }
  for (const auto& n : v.notes) std::cerr << "sievebench predict: note: " << n << "\n";
  print_sections({{"points", t}}, format, std::cout);
  return kExitOk;
}

}  // namespace

Action setup_predict(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep, model, measured;
    std::vector<std::string> at;
    bool validate = false;
    int samples = jobs::kNSamples;
    std::uint64_t seed = 1;
    std::string kind_name;
    Format format = Format::table;
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_option("--sweep", o->sweep, "sweep name or id")->required();
  app.add_option("--at", o->at, "AXIS=VALUE, once per swept axis (AXIS: JSON Pointer or its last token)");
  app.add_option("--model", o->model, "process model (default: the best-ranked model of the best group of `rank`)")
      ->check(CLI::Validator(validate_model_name, "MODEL"));
  app.add_flag("--validate", o->validate, "leave-one-point-out validation over the design instead of --at");
  app.add_option("--measured", o->measured, "a measured curve (fit-csv layout) to compare with the prediction");
  app.add_option("--samples", o->samples, "parameter samples for the band")->check(CLI::Range(50, 100000))->default_str("500");
  app.add_option("--seed", o->seed, "seed of the band's sampler")->default_str("1");
  app.add_option("--surrogate", o->kind_name, "force a surrogate: gp_matern52, gp_squared_exponential, quadratic "
                                              "(default: the lowest leave-one-point-out error)")
      ->check(CLI::IsMember({"gp_matern52", "gp_squared_exponential", "quadratic"}));
  add_format_option(app, o->format);
  return [o]() {
    if (o->validate && (!o->at.empty() || !o->measured.empty())) {
      std::cerr << "sievebench predict: --validate takes no --at or --measured\n";
      return kExitUsage;
    }
    if (!o->validate && o->at.empty()) {
      std::cerr << "sievebench predict: give --at AXIS=VALUE for every swept axis, or --validate\n";
      return kExitUsage;
    }
    const std::string model = o->model.empty() ? jobs::default_prediction_model(o->db, o->sweep) : o->model;
    const jobs::PredictionData data = jobs::load_prediction_data(o->db, o->sweep, model);
    jobs::PredictOptions po;
    po.n_samples = o->samples;
    po.seed = o->seed;
    const std::map<std::string, jobs::SurrogateKind> kinds{
        {"gp_matern52", jobs::SurrogateKind::gp_matern52},
        {"gp_squared_exponential", jobs::SurrogateKind::gp_squared_exponential},
        {"quadratic", jobs::SurrogateKind::quadratic}};
    if (!o->kind_name.empty()) po.kind = kinds.at(o->kind_name);
    if (o->validate) return print_validation(jobs::validate(data, po), model, o->format);
    std::vector<double> x;
    try {
      x = jobs::parse_at(data.axes, o->at);
    } catch (const std::invalid_argument& e) {
      std::cerr << "sievebench predict: " << e.what() << "\n";
      return kExitUsage;
    }
    const jobs::ResponseModel rm = jobs::ResponseModel::fit(data, po);
    const jobs::Prediction p = rm.predict(x);
    std::vector<jobs::MeasuredComparison> measured;
    if (!o->measured.empty()) {
      std::istringstream in(jobs::read_input_file(o->measured, "batch CSV", jobs::kMaxCsvInputBytes));
      const BatchCsv csv = read_batch_csv(in, o->measured);
      measured = jobs::compare_measured(p, model, csv.t_s, csv.remaining, csv.class_names);
      if (measured.empty()) {
        std::cerr << "sievebench predict: note: no column of " << o->measured
                  << " is named like a predicted curve (class names, or the whole undersize from mass columns)\n";
      }
    }
    return print_prediction(p, measured, !o->measured.empty(), o->format);
  };
}

}  // namespace sievebench::cli
