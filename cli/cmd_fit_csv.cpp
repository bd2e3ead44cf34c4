// `sievebench fit-csv DATA.csv [--models a,b] [--format] [--aperture-m A --bar-width-m W
// --diameters-m d1,d2,..] [--sigma-column [CLASS=]COLUMN ...] [--absolute-sigma]
// [--fix MODEL.PARAM=VALUE ...]`: every model fitted to a measured batch-sieving curve (no DEM, no
// database; layout in cli/batch_csv.h). --sigma-column names the column holding the 1-sigma
// uncertainty of a class column (same unit): that curve is fitted by weighted least squares
// (chi^2 = sum ((R_model - R)/sigma_R)^2, sigma_R = sigma / W0); covariance scaled by the reduced chi^2
// unless --absolute-sigma (fitting/fit_result.h FitOptions::absolute_sigma). --fix holds a model
// parameter at a value (not counted in p; fitting::FixedParam). Each class column is one curve; when every column is a mass
// and there are >= 2 classes, the whole undersize (sum by mass) is fitted too. Joint models
// (gaudin_trials) need the deck geometry and one diameter per class; without them they are skipped
// when no model list is given, and a usage error when requested.
//
// Output: "fits" (one row per model and curve: status, parameters with standard errors, RMSE, R²,
// AICc, BIC, reduced χ², rank within the curve, Akaike weight, out-of-sample error), "parameters"
// (value, standard error, 95 % Wald interval; a "fixed" column with --fix), "correlations" (pairwise
// parameter correlations) and "models" (the ranking report of `sievebench rank`, one comparison per
// curve); with --sigma-column the fits gain a "weights" column. Fits that are not
// usable (poor_fit, ...) but have an AICc are ranked after the usable ones by AICc
// (jobs/analysis/fit_report.h). --chart DIR draws the measured curves with every fit
// (DIR/fit_<file>.{csv,gp,png,svg,pdf}).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/batch_csv.h"
#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/table.h"
#include "fitting/fit_status.h"
#include "fitting/model_registry.h"
#include "fitting/select.h"
#include "jobs/analysis/fit_report.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/charts/chart.h"
#include "jobs/charts/chart_output.h"
#include "jobs/charts/chart_residual.h"
#include "jobs/io/input_file.h"
#include "jobs/analysis/ranking.h"

namespace sievebench::cli {

std::string validate_model_name(const std::string& name);  // cli/cmd_fit.cpp
std::pair<int, int> parse_chart_size(const std::string& text);  // cli/cmd_chart.cpp

namespace {

bool is_fixed(const fitting::FitResult& f, std::size_t i) { return i < 32 && (f.fixed_mask >> i & 1u); }

std::string params_text(const fitting::FitResult& f) {
  std::ostringstream o;
  o.precision(5);
  for (std::size_t i = 0; i < f.param_names.size(); ++i) {
    if (i) o << "; ";
    o << f.param_names[i] << "=" << f.params[i];
    if (is_fixed(f, i)) o << " (fixed)";
    if (i < f.std_errors.size() && std::isfinite(f.std_errors[i])) o << " (se " << f.std_errors[i] << ")";
  }
  return o.str();
}

// `--sigma-column` values: "CLASS=COLUMN", or "COLUMN" when the file has one class column.
struct SigmaSpec {
  std::string raw, class_name, column;
};

std::optional<SigmaSpec> parse_sigma_spec(const std::string& raw) {
  SigmaSpec s{raw, "", raw};
  const std::size_t eq = raw.find('=');
  if (eq != std::string::npos) {
    s.class_name = raw.substr(0, eq);
    s.column = raw.substr(eq + 1);
    if (s.class_name.empty()) return std::nullopt;
  }
  if (s.column.empty()) return std::nullopt;
  return s;
}

// `--fix MODEL.PARAM=VALUE`; nullopt when the syntax or the number is bad.
std::optional<fitting::FixedParam> parse_fix(const std::string& raw) {
  const std::size_t dot = raw.find('.'), eq = raw.find('=');
  if (dot == std::string::npos || eq == std::string::npos || dot == 0 || eq < dot + 2 || eq + 1 == raw.size())
    return std::nullopt;
  fitting::FixedParam f{raw.substr(0, dot), raw.substr(dot + 1, eq - dot - 1), 0.0};
  const std::string v = raw.substr(eq + 1);
  const char* b = v.data() + (v[0] == '+' ? 1 : 0);
  const auto [p, ec] = std::from_chars(b, v.data() + v.size(), f.value);
  if (ec != std::errc() || p != v.data() + v.size() || !std::isfinite(f.value)) return std::nullopt;
  return f;
}

nlohmann::ordered_json params_object(const std::vector<std::string>& names, const std::vector<double>& v) {
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < names.size(); ++i) {
    o[names[i]] = i < v.size() && std::isfinite(v[i]) ? nlohmann::ordered_json(v[i]) : nlohmann::ordered_json(nullptr);
  }
  return o;
}

// Units of the reported goodness-of-fit numbers (the fits are on R = amount / initial amount).
constexpr const char* kRmseUnit = "R [-] (remaining amount / initial amount, 0..1)";

// The measured curves (each column normalised to its first sample, the undersize as the mass sum:
// what the fits saw; sigma_by_class likewise, as error bars) with every fit evaluated on a fine grid.
jobs::ResidualChartInput measured_chart_input(const BatchCsv& csv, const std::vector<fitting::FitResult>& fits,
                                              const std::vector<jobs::ReportRank>& ranks,
                                              const std::vector<double>& diameters_m,
                                              const std::optional<fitting::DeckGeometry>& deck,
                                              const std::vector<std::vector<double>>& sigma_by_class) {
  jobs::ResidualChartInput in;
  const std::size_t nc = csv.class_names.size();
  std::vector<std::vector<double>> curves, sigmas(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    std::vector<double> r;
    const double w0 = csv.remaining[c].front();
    for (double v : csv.remaining[c]) r.push_back(w0 > 0 ? v / w0 : jobs::kChartNaN);
    curves.push_back(std::move(r));
    if (c < sigma_by_class.size())
      for (double v : sigma_by_class[c]) sigmas[c].push_back(w0 > 0 ? v / w0 : jobs::kChartNaN);
  }
  int max_curve = -1;
  for (const auto& f : fits) max_curve = std::max(max_curve, f.curve_index);
  if (max_curve == static_cast<int>(nc)) {  // the undersize, appended by fit_remaining_curves
    double w0 = 0.0;
    for (std::size_t c = 0; c < nc; ++c) w0 += csv.remaining[c].front();
    std::vector<double> r(csv.t_s.size(), 0.0);
    for (std::size_t i = 0; i < r.size(); ++i) {
      for (std::size_t c = 0; c < nc; ++c) r[i] += csv.remaining[c][i];
      r[i] = w0 > 0 ? r[i] / w0 : jobs::kChartNaN;
    }
    curves.push_back(std::move(r));
    // As fitting::combine_by_mass: sqrt(sum sigma^2) when every class has a sigma.
    std::vector<double> su;
    if (std::all_of(sigma_by_class.begin(), sigma_by_class.end(), [](const auto& v) { return !v.empty(); }) &&
        sigma_by_class.size() == nc) {
      su.assign(csv.t_s.size(), 0.0);
      for (std::size_t i = 0; i < su.size(); ++i) {
        for (std::size_t c = 0; c < nc; ++c) su[i] += sigma_by_class[c][i] * sigma_by_class[c][i];
        su[i] = w0 > 0 ? std::sqrt(su[i]) / w0 : jobs::kChartNaN;
      }
    }
    sigmas.push_back(std::move(su));
  }
  const double t_end = csv.t_s.empty() ? 0.0 : *std::max_element(csv.t_s.begin(), csv.t_s.end());
  std::vector<double> grid(jobs::kResidualGridPoints);
  for (std::size_t k = 0; k < grid.size(); ++k) grid[k] = t_end * static_cast<double>(k) / static_cast<double>(grid.size() - 1);
  for (std::size_t c = 0; c < curves.size(); ++c) {
    jobs::ResidualPanel p;
    p.scope = c < nc ? static_cast<int>(c) : -1;
    p.label = c < nc ? "column " + csv.class_names[c] : std::string("undersize (sum of the columns by mass)");
    p.t_s = csv.t_s;
    p.remaining_fraction = curves[c];
    p.sigma_fraction = sigmas[c];
    in.panels.push_back(std::move(p));
  }
  const auto info = [&](std::size_t c) {
    fitting::CurveInfo ci;
    if (c < diameters_m.size()) ci.diameter_m = diameters_m[c];
    if (deck) ci.aperture_m = deck->aperture_m, ci.wire_width_m = deck->wire_width_m;
    return ci;
  };
  for (std::size_t i = 0; i < fits.size(); ++i) {
    const fitting::FitResult& f = fits[i];
    const fitting::ModelInfo& model = fitting::find_model(f.model);
    if (std::any_of(f.params.begin(), f.params.end(), [](double v) { return !std::isfinite(v); })) {
      in.notes.push_back(f.model + " on " + (f.curve_index < 0 ? std::string("all classes") : f.curve_label) + " (" +
                         std::string(fitting::to_string(f.status)) + "): no parameters, not drawn");
      continue;
    }
    const bool usable = fitting::usable(f.status);
    const std::string status(fitting::to_string(f.status));
    for (std::size_t c = 0; c < in.panels.size(); ++c) {
      const bool joint_here = f.curve_index < 0 && c < nc;
      if (!joint_here && f.curve_index != static_cast<int>(c)) continue;
      jobs::ModelCurve m{f.model, status, usable, grid, jobs::evaluate_model(model, f.params, grid, info(c))};
      if (joint_here) {
        m.note = "joint fit of all columns (not ranked per curve)";
      } else if (model.windowed) {
        std::size_t end = 0;
        while (end < m.remaining_fraction.size() && 1.0 - m.remaining_fraction[end] <= jobs::kPowerLawWindowMaxPassed) ++end;
        m.t_s.resize(end);
        m.remaining_fraction.resize(end);
        m.note = "window fit 1 - R <= 0.3 (not AICc-comparable)";
      } else if (usable && std::isfinite(ranks[i].ranked.delta_aicc)) {
        m.delta_aicc = f.aicc;
      }
      in.panels[c].models.push_back(std::move(m));
    }
  }
  for (jobs::ResidualPanel& p : in.panels) jobs::mark_best_by_aicc(p);
  return in;
}

}  // namespace

Action setup_fit_csv(CLI::App& app) {
  struct Options {
    std::string path;
    std::vector<std::string> models;
    std::optional<double> aperture_m, bar_width_m;
    std::vector<double> diameters_m;
    Format format = Format::table;
    std::string chart_dir, chart_size;
    std::vector<std::string> sigma_columns, fix;
    bool absolute_sigma = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("DATA", o->path, "CSV file: header t_s,<class>,..., then one row per sample")->required();
  app.add_option("--models", o->models, "comma-separated model keywords (default: all)")
      ->delimiter(',')
      ->check(CLI::Validator(validate_model_name, "MODEL"));
  app.add_option("--aperture-m", o->aperture_m, "clear aperture of the deck, m (joint models)")
      ->check(CLI::PositiveNumber);
  app.add_option("--bar-width-m", o->bar_width_m, "bar or wire width of the deck, m (joint models)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--diameters-m", o->diameters_m, "representative diameter of each class column, m")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  app.add_option("--sigma-column", o->sigma_columns,
                 "CLASS=COLUMN: COLUMN holds the 1-sigma uncertainty of class column CLASS (same unit); weighted "
                 "least squares on that curve. Plain COLUMN when the file has one class column. Repeatable")
      ->type_name("[CLASS=]COLUMN")
      ->allow_extra_args(false);
  app.add_flag("--absolute-sigma", o->absolute_sigma,
               "take the sigmas as absolute standard deviations: covariance (J^T W J)^-1 unscaled, normal-quantile "
               "intervals, AIC from chi^2 (default: scaled by the reduced chi^2, like lmfit)");
  app.add_option("--fix", o->fix, "hold a parameter at VALUE (user units), e.g. weibull.n=0.8. Repeatable")
      ->type_name("MODEL.PARAM=VALUE")
      ->allow_extra_args(false);
  add_format_option(app, o->format);
  app.add_option("--chart", o->chart_dir,
                 "also draw the measured curves with every fitted model into DIR (fit_<file>.csv/.gp/.png/.svg/.pdf)");
  app.add_option("--size", o->chart_size, "chart size WIDTHxHEIGHT in px (with --chart)");
  const auto write_fit_chart = [](const Options& opt, const BatchCsv& csv, const std::vector<fitting::FitResult>& fits,
                                  const std::vector<jobs::ReportRank>& ranked,
                                  const std::optional<fitting::DeckGeometry>& deck,
                                  const std::vector<std::vector<double>>& sigma_by_class) {
    jobs::ResidualChartInput in = measured_chart_input(csv, fits, ranked, opt.diameters_m, deck, sigma_by_class);
    const std::string file = std::filesystem::path(opt.path).filename().string();
    in.title = "measured curves: " + file + " (" + std::to_string(csv.t_s.size()) + " samples) with every fitted model";
    in.stem = "fit_" + jobs::file_stem_token(std::filesystem::path(opt.path).stem().string());
    in.data_title = "measured";
    jobs::Chart chart = jobs::residual_chart(in);
    if (!opt.chart_size.empty()) std::tie(chart.width_px, chart.height_px) = parse_chart_size(opt.chart_size);
    const jobs::ChartFiles f = jobs::write_chart(chart, opt.chart_dir, jobs::find_gnuplot());
    for (const std::string& n : chart.notes) std::cerr << "sievebench fit-csv: chart note: " << n << "\n";
    std::cerr << "sievebench fit-csv: wrote " << f.csv.string() << ", " << f.script.string();
    if (f.rendered) std::cerr << ", " << f.png.string() << ", " << f.svg.string() << (f.has_pdf ? ", " + f.pdf.string() : "");
    std::cerr << "\n";
    if (!f.rendered) std::cerr << "sievebench fit-csv: " << f.message << "\n";
  };
  return [o, write_fit_chart]() {
    if (!o->chart_size.empty()) parse_chart_size(o->chart_size);  // refused before any fit
    std::vector<SigmaSpec> sigma_specs;
    std::vector<std::string> sigma_names;
    for (const std::string& raw : o->sigma_columns) {
      const std::optional<SigmaSpec> sp = parse_sigma_spec(raw);
      if (!sp) {
        std::cerr << "sievebench fit-csv: --sigma-column '" << raw << "': expected CLASS=COLUMN or COLUMN\n";
        return kExitUsage;
      }
      sigma_specs.push_back(*sp);
      sigma_names.push_back(sp->column);
    }
    if (o->absolute_sigma && sigma_specs.empty()) {
      std::cerr << "sievebench fit-csv: --absolute-sigma needs --sigma-column\n";
      return kExitUsage;
    }
    fitting::FitOptions fit_options;
    fit_options.absolute_sigma = o->absolute_sigma;
    for (const std::string& raw : o->fix) {
      const std::optional<fitting::FixedParam> f = parse_fix(raw);
      if (!f) {
        std::cerr << "sievebench fit-csv: --fix '" << raw << "': expected MODEL.PARAM=VALUE with a finite number VALUE\n";
        return kExitUsage;
      }
      fit_options.fixed.push_back(*f);
    }
    std::istringstream in(jobs::read_input_file(o->path, "batch CSV", jobs::kMaxCsvInputBytes));
    const BatchCsv csv = read_batch_csv(in, o->path, sigma_names);
    // Sigma column per class ("" = unweighted).
    std::vector<std::string> sigma_of_class(csv.class_names.size());
    std::vector<std::vector<double>> sigma_by_class(csv.class_names.size());
    for (const SigmaSpec& sp : sigma_specs) {
      std::string cls = sp.class_name;
      if (cls.empty()) {
        if (csv.class_names.size() != 1) {
          std::cerr << "sievebench fit-csv: --sigma-column '" << sp.raw << "': " << o->path << " has "
                    << csv.class_names.size() << " class columns: name the class, CLASS=COLUMN\n";
          return kExitUsage;
        }
        cls = csv.class_names.front();
      }
      const auto it = std::find(csv.class_names.begin(), csv.class_names.end(), cls);
      if (it == csv.class_names.end()) {
        std::cerr << "sievebench fit-csv: --sigma-column '" << sp.raw << "': " << o->path << " has no class column '"
                  << cls << "'\n";
        return kExitUsage;
      }
      const std::size_t c = static_cast<std::size_t>(it - csv.class_names.begin());
      if (!sigma_of_class[c].empty()) {
        std::cerr << "sievebench fit-csv: --sigma-column '" << sp.raw << "': class '" << cls << "' already has a sigma column\n";
        return kExitUsage;
      }
      const std::size_t k = static_cast<std::size_t>(
          std::find(csv.sigma_names.begin(), csv.sigma_names.end(), sp.column) - csv.sigma_names.begin());
      sigma_of_class[c] = sp.column;
      sigma_by_class[c] = csv.sigma[k];
    }
    if (!o->diameters_m.empty() && o->diameters_m.size() != csv.class_names.size()) {
      std::cerr << "sievebench fit-csv: --diameters-m has " << o->diameters_m.size() << " values but " << o->path
                << " has " << csv.class_names.size() << " class columns\n";
      return kExitUsage;
    }
    const bool geometry = o->aperture_m && !o->diameters_m.empty();
    std::vector<std::string> models;
    std::vector<std::string> skipped;
    for (const std::string& m : jobs::resolve_models(o->models)) {
      if (fitting::find_model(m).joint && !geometry) {
        if (!o->models.empty()) {
          std::cerr << "sievebench fit-csv: model " << m
                    << " fits all classes jointly and needs --aperture-m and --diameters-m\n";
          return kExitUsage;
        }
        skipped.push_back(m);
        continue;
      }
      models.push_back(m);
    }
    std::optional<fitting::DeckGeometry> deck;
    if (o->aperture_m) {
      deck = fitting::DeckGeometry{*o->aperture_m, o->bar_width_m.value_or(0.0)};
    }
    {
      std::size_t bad = 0;
      std::string why = fitting::check_fixed_params(fit_options.fixed, models, &bad);
      if (!why.empty() && std::find(skipped.begin(), skipped.end(), fit_options.fixed[bad].model) != skipped.end())
        why = "model " + fit_options.fixed[bad].model + " is skipped (needs --aperture-m and --diameters-m)";
      if (!why.empty()) {
        std::cerr << "sievebench fit-csv: --fix '" << o->fix[bad] << "': " << why << "\n";
        return kExitUsage;
      }
    }
    const std::vector<fitting::FitResult> fits = fitting::fit_remaining_curves(
        csv.t_s, csv.remaining, csv.class_names, models, fit_options, o->diameters_m, deck, sigma_by_class);
    const bool any_sigma = !sigma_specs.empty();
    const bool any_fixed = !fit_options.fixed.empty();
    // What weighted a fit: its class's sigma column, the combination for the undersize and joint fits.
    const auto weights_of = [&](const fitting::FitResult& f) -> std::string {
      if (!f.weighted) return "none";
      if (f.curve_index >= 0 && static_cast<std::size_t>(f.curve_index) < sigma_of_class.size())
        return "sigma column " + sigma_of_class[static_cast<std::size_t>(f.curve_index)];
      return f.curve_index < 0 ? "sigma columns of the classes" : "sqrt(sum of squares) of the class sigma columns";
    };

    // Rank within each curve (joint fits: other data, not ranked); poor fits ordered after the usable.
    std::map<int, std::vector<std::size_t>> by_curve;
    for (std::size_t i = 0; i < fits.size(); ++i) by_curve[fits[i].curve_index].push_back(i);
    std::vector<jobs::ReportRank> ranked(fits.size());
    for (const auto& [curve, idx] : by_curve) {
      std::vector<fitting::FitResult> group;
      for (std::size_t i : idx) {
        group.push_back(fits[i]);
        if (curve < 0) group.back().window_limited = true;
      }
      const auto r = jobs::rank_for_report(group);
      for (std::size_t k = 0; k < idx.size(); ++k) ranked[idx[k]] = r[k];
      if (curve < 0) {
        for (std::size_t k : idx) ranked[k].note = "joint fit of all classes: other data, not ranked";
      }
    }
    const jobs::Ranking ranking = jobs::rank_results(fits);

    Table ft{{"curve", "model", "status", "rank", "delta_aicc", "akaike_weight", "params", "rmse", "r2", "aicc", "bic",
              "reduced_chi2", "pred_rmse", "t90_rel_err", "message"},
             {}};
    Table pt{{"curve", "model", "parameter", "value", "std_error", "ci95_lo", "ci95_hi"}, {}};
    // The extra columns appear only with the options that fill them (output unchanged otherwise).
    if (any_sigma) ft.columns.insert(ft.columns.begin() + 3, "weights");
    if (any_fixed) pt.columns.push_back("fixed");
    Table ct{{"curve", "model", "parameter_a", "parameter_b", "correlation"}, {}};
    nlohmann::ordered_json fits_json = nlohmann::ordered_json::array();
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
    for (std::size_t i = 0; i < fits.size(); ++i) {
      const fitting::FitResult& f = fits[i];
      const fitting::RankedFit& rk = ranked[i].ranked;
      const std::string curve = f.curve_index < 0 ? "(joint)" : f.curve_label;
      const std::string status(fitting::to_string(f.status));
      const jobs::ChiSquare chi = jobs::chi_square(f);
      const std::vector<jobs::Interval> ci = jobs::wald_intervals(f, 0.95);
      std::string message = f.message;
      if (!ranked[i].note.empty()) message += (message.empty() ? "" : "; ") + ranked[i].note;
      ft.rows.push_back({curve, f.model, status, rk.rank ? Cell(static_cast<std::int64_t>(rk.rank)) : Cell(),
                         number_cell(rk.delta_aicc), number_cell(rk.akaike_weight), params_text(f),
                         number_cell(f.rmse), number_cell(f.r2), number_cell(f.aicc), number_cell(f.bic),
                         number_cell(chi.reduced_chi2), number_cell(f.pred_rmse), number_cell(f.t90_rel_err), message});
      if (any_sigma) ft.rows.back().insert(ft.rows.back().begin() + 3, Cell(weights_of(f)));
      nlohmann::ordered_json ci_json = nlohmann::ordered_json::object(), corr_json = nlohmann::ordered_json::object();
      const std::size_t np = f.param_names.size();
      for (std::size_t a = 0; a < np; ++a) {
        const double se = a < f.std_errors.size() ? f.std_errors[a] : NAN;
        pt.rows.push_back({curve, f.model, f.param_names[a], number_cell(a < f.params.size() ? f.params[a] : NAN),
                           number_cell(se), number_cell(ci[a].lo), number_cell(ci[a].hi)});
        if (any_fixed) pt.rows.back().push_back(Cell(std::string(is_fixed(f, a) ? "fixed" : "")));
        ci_json[f.param_names[a]] = {num(ci[a].lo), num(ci[a].hi)};
        nlohmann::ordered_json row = nlohmann::ordered_json::object();
        for (std::size_t b = 0; b < np; ++b) {
          const double r = f.correlation.size() == np * np ? f.correlation[a * np + b] : NAN;
          row[f.param_names[b]] = num(r);
          if (b > a && std::isfinite(r)) ct.rows.push_back({curve, f.model, f.param_names[a], f.param_names[b], number_cell(r)});
        }
        corr_json[f.param_names[a]] = std::move(row);
      }
      nlohmann::ordered_json fixed_json = nlohmann::ordered_json::array();
      for (std::size_t a = 0; a < np; ++a)
        if (is_fixed(f, a)) fixed_json.push_back(f.param_names[a]);
      fits_json.push_back({{"curve", curve},
                           {"model", f.model},
                           {"status", status},
                           {"weights", weights_of(f)},
                           {"se_method", f.se_method},
                           {"fixed", fixed_json},
                           {"rank", rk.rank ? nlohmann::ordered_json(rk.rank) : nlohmann::ordered_json(nullptr)},
                           {"rank_note", ranked[i].note},
                           {"delta_aicc", num(rk.delta_aicc)},
                           {"akaike_weight", num(rk.akaike_weight)},
                           {"params", params_object(f.param_names, f.params)},
                           {"std_errors", params_object(f.param_names, f.std_errors)},
                           {"ci95", ci_json},
                           {"correlation", corr_json},
                           {"n_points", f.n_points},
                           {"n_params", f.n_params},
                           {"dof", chi.dof},
                           {"rmse", num(f.rmse)},
                           {"r2", num(f.r2)},
                           {"chi2", num(chi.chi2)},
                           {"reduced_chi2", num(chi.reduced_chi2)},
                           {"aicc", num(f.aicc)},
                           {"bic", num(f.bic)},
                           {"pred_rmse", num(f.pred_rmse)},
                           {"t90_rel_err", num(f.t90_rel_err)},
                           {"message", f.message}});
    }
    bool all_mass = true;
    for (const auto& col : csv.remaining) all_mass = all_mass && !fitting::looks_like_fraction(col);
    const char* amounts = all_mass ? "mass" : "fraction";
    const Table mt = model_summary_table(ranking.models);
    if (o->format == Format::json) {
      std::ostringstream s;
      print_table(mt, Format::json, s);
      nlohmann::ordered_json out{{"source", o->path},
                                 {"amounts", amounts},
                                 {"units", {{"t_s", "s"}, {"rmse", kRmseUnit}, {"pred_rmse", kRmseUnit},
                                            {"chi2", any_sigma ? "[-] (sum of (residual/sigma_R)^2 on weighted fits, of "
                                                                 "squared residuals in R^2 on the others)"
                                                               : "R^2 [-] (sum of squared residuals, unit weights)"}}},
                                 {"covariance", !any_sigma           ? "scaled by the reduced chi2 (unit weights)"
                                                : o->absolute_sigma ? "absolute sigma: (J^T W J)^-1, normal quantile"
                                                                    : "scaled by the reduced chi2 (lmfit default)"},
                                 {"fixed", o->fix},
                                 {"skipped_models", skipped},
                                 {"fits", fits_json},
                                 {"models", nlohmann::ordered_json::parse(s.str())}};
      std::cout << out.dump(2) << "\n";
      return kExitOk;
    }
    if (o->format == Format::table) {
      std::cout << o->path << ": " << csv.t_s.size() << " samples, " << csv.class_names.size() << " classes ("
                << amounts << " columns); "
                << ranking.n_comparisons << " curves fitted with " << models.size() << " models\n";
      if (!skipped.empty()) {
        std::cout << "skipped (need --aperture-m and --diameters-m):";
        for (const auto& m : skipped) std::cout << " " << m;
        std::cout << "\n";
      }
      if (!any_sigma) {
        std::cout << "rmse, pred_rmse in units of " << kRmseUnit << "; chi2 = sum of squared residuals (unit weights), "
                  << "reduced_chi2 = chi2 / (n_points - n_params); ci95: Wald, t quantile\n";
      } else {
        std::cout << "rmse, pred_rmse in units of " << kRmseUnit << "; weighted fits: chi2 = sum of ((R_model - R)/"
                  << "sigma_R)^2, sigma_R = sigma / W0; others: sum of squared residuals; reduced_chi2 = chi2 / "
                  << "(n_points - n_params); "
                  << (o->absolute_sigma ? "covariance from the sigmas as absolute standard deviations, ci95: Wald, "
                                          "normal quantile\n"
                                        : "covariance scaled by reduced_chi2 (lmfit default), ci95: Wald, t quantile\n");
      }
      if (any_fixed) {
        std::cout << "fixed (not fitted, not counted in n_params):";
        for (const std::string& f : o->fix) std::cout << " " << f;
        std::cout << "\n";
      }
      std::cout << "\n";
    }
    print_sections({{"fits", ft}, {"parameters", pt}, {"correlations", ct}, {"models", mt}}, o->format, std::cout);
    if (!o->chart_dir.empty()) write_fit_chart(*o, csv, fits, ranked, deck, sigma_by_class);
    return kExitOk;
  };
}

}  // namespace sievebench::cli
