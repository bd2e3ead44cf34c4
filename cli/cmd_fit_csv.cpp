// `sievebench fit-csv DATA.csv [--models a,b] [--format] [--aperture-m A --bar-width-m W
// --diameters-m d1,d2,..]`: every model fitted to a measured batch-sieving curve (no DEM, no
// database; layout in cli/batch_csv.h). Each class column is one curve; when every column is a mass
// and there are >= 2 classes, the whole undersize (sum by mass) is fitted too. Joint models
// (gaudin_trials) need the deck geometry and one diameter per class; without them they are skipped
// when no model list is given, and a usage error when requested.
//
// Output: "fits" (one row per model and curve: status, parameters with standard errors, RMSE, R²,
// AICc, BIC, reduced χ², rank within the curve, Akaike weight, out-of-sample error), "parameters"
// (value, standard error, 95 % Wald interval), "correlations" (pairwise parameter correlations) and
// "models" (the ranking report of `sievebench rank`, one comparison per curve). Fits that are not
// usable (poor_fit, ...) but have an AICc are ranked after the usable ones by AICc
// (jobs/analysis/fit_report.h). --chart DIR draws the measured curves with every fit
// (DIR/fit_<file>.{csv,gp,png,svg,pdf}).
#include <algorithm>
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

std::string params_text(const fitting::FitResult& f) {
  std::ostringstream o;
  o.precision(5);
  for (std::size_t i = 0; i < f.param_names.size(); ++i) {
    if (i) o << "; ";
    o << f.param_names[i] << "=" << f.params[i];
    if (i < f.std_errors.size() && std::isfinite(f.std_errors[i])) o << " (se " << f.std_errors[i] << ")";
  }
  return o.str();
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
// what the fits saw) with every fit evaluated on a fine grid.
jobs::ResidualChartInput measured_chart_input(const BatchCsv& csv, const std::vector<fitting::FitResult>& fits,
                                              const std::vector<jobs::ReportRank>& ranks,
                                              const std::vector<double>& diameters_m,
                                              const std::optional<fitting::DeckGeometry>& deck) {
  jobs::ResidualChartInput in;
  const std::size_t nc = csv.class_names.size();
  std::vector<std::vector<double>> curves;
  for (std::size_t c = 0; c < nc; ++c) {
    std::vector<double> r;
    for (double v : csv.remaining[c]) r.push_back(csv.remaining[c].front() > 0 ? v / csv.remaining[c].front() : jobs::kChartNaN);
    curves.push_back(std::move(r));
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
  add_format_option(app, o->format);
  app.add_option("--chart", o->chart_dir,
                 "also draw the measured curves with every fitted model into DIR (fit_<file>.csv/.gp/.png/.svg/.pdf)");
  app.add_option("--size", o->chart_size, "chart size WIDTHxHEIGHT in px (with --chart)");
  const auto write_fit_chart = [](const Options& opt, const BatchCsv& csv, const std::vector<fitting::FitResult>& fits,
                                  const std::vector<jobs::ReportRank>& ranked,
                                  const std::optional<fitting::DeckGeometry>& deck) {
    jobs::ResidualChartInput in = measured_chart_input(csv, fits, ranked, opt.diameters_m, deck);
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
    std::istringstream in(jobs::read_input_file(o->path, "batch CSV", jobs::kMaxCsvInputBytes));
    const BatchCsv csv = read_batch_csv(in, o->path);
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
    const std::vector<fitting::FitResult> fits =
        fitting::fit_remaining_curves(csv.t_s, csv.remaining, csv.class_names, models, {}, o->diameters_m, deck);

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
      nlohmann::ordered_json ci_json = nlohmann::ordered_json::object(), corr_json = nlohmann::ordered_json::object();
      const std::size_t np = f.param_names.size();
      for (std::size_t a = 0; a < np; ++a) {
        const double se = a < f.std_errors.size() ? f.std_errors[a] : NAN;
        pt.rows.push_back({curve, f.model, f.param_names[a], number_cell(a < f.params.size() ? f.params[a] : NAN),
                           number_cell(se), number_cell(ci[a].lo), number_cell(ci[a].hi)});
        ci_json[f.param_names[a]] = {num(ci[a].lo), num(ci[a].hi)};
        nlohmann::ordered_json row = nlohmann::ordered_json::object();
        for (std::size_t b = 0; b < np; ++b) {
          const double r = f.correlation.size() == np * np ? f.correlation[a * np + b] : NAN;
          row[f.param_names[b]] = num(r);
          if (b > a && std::isfinite(r)) ct.rows.push_back({curve, f.model, f.param_names[a], f.param_names[b], number_cell(r)});
        }
        corr_json[f.param_names[a]] = std::move(row);
      }
      fits_json.push_back({{"curve", curve},
                           {"model", f.model},
                           {"status", status},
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
                                            {"chi2", "R^2 [-] (sum of squared residuals, unit weights)"}}},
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
      std::cout << "rmse, pred_rmse in units of " << kRmseUnit << "; chi2 = sum of squared residuals (unit weights), "
                << "reduced_chi2 = chi2 / (n_points - n_params); ci95: Wald, t quantile\n\n";
    }
    print_sections({{"fits", ft}, {"parameters", pt}, {"correlations", ct}, {"models", mt}}, o->format, std::cout);
    if (!o->chart_dir.empty()) write_fit_chart(*o, csv, fits, ranked, deck);
    return kExitOk;
  };
}

}  // namespace sievebench::cli
