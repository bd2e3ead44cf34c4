// `sievebench fit-csv DATA.csv [--models a,b] [--format] [--aperture-m A --bar-width-m W
// --diameters-m d1,d2,..]`: every model fitted to a measured batch-sieving curve (no DEM, no
// database; layout in cli/batch_csv.h). Each class column is one curve; when every column is a mass
// and there are >= 2 classes, the whole undersize (sum by mass) is fitted too. Joint models
// (gaudin_trials) need the deck geometry and one diameter per class; without them they are skipped
// when no model list is given, and a usage error when requested.
//
// Output: "fits" (one row per model and curve: status, parameters with standard errors, RMSE, AICc,
// rank within the curve, Akaike weight, out-of-sample error) and "models" (the ranking report of
// `sievebench rank`, one comparison per curve).
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/batch_csv.h"
#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/table.h"
#include "fitting/model_registry.h"
#include "fitting/select.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/io/input_file.h"
#include "jobs/analysis/ranking.h"

namespace sievebench::cli {

std::string validate_model_name(const std::string& name);  // cli/cmd_fit.cpp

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

}  // namespace

Action setup_fit_csv(CLI::App& app) {
  struct Options {
    std::string path;
    std::vector<std::string> models;
    std::optional<double> aperture_m, bar_width_m;
    std::vector<double> diameters_m;
    Format format = Format::table;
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
  return [o]() {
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

    // Rank within each curve (joint fits: other data, not ranked).
    std::map<int, std::vector<std::size_t>> by_curve;
    for (std::size_t i = 0; i < fits.size(); ++i) by_curve[fits[i].curve_index].push_back(i);
    std::vector<fitting::RankedFit> ranked(fits.size());
    for (const auto& [curve, idx] : by_curve) {
      std::vector<fitting::FitResult> group;
      for (std::size_t i : idx) {
        group.push_back(fits[i]);
        if (curve < 0) group.back().window_limited = true;
      }
      const auto r = fitting::rank_within_run(group);
      for (std::size_t k = 0; k < idx.size(); ++k) ranked[idx[k]] = r[k];
    }
    const jobs::Ranking ranking = jobs::rank_results(fits);

    Table ft{{"curve", "model", "status", "rank", "delta_aicc", "akaike_weight", "params", "rmse", "aicc",
              "pred_rmse", "t90_rel_err", "message"},
             {}};
    nlohmann::ordered_json fits_json = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < fits.size(); ++i) {
      const fitting::FitResult& f = fits[i];
      const std::string curve = f.curve_index < 0 ? "(joint)" : f.curve_label;
      const std::string status(fitting::to_string(f.status));
      ft.rows.push_back({curve, f.model, status, ranked[i].rank ? Cell(static_cast<std::int64_t>(ranked[i].rank)) : Cell(),
                         number_cell(ranked[i].delta_aicc), number_cell(ranked[i].akaike_weight), params_text(f),
                         number_cell(f.rmse), number_cell(f.aicc), number_cell(f.pred_rmse), number_cell(f.t90_rel_err),
                         f.message});
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
      fits_json.push_back({{"curve", curve},
                           {"model", f.model},
                           {"status", status},
                           {"rank", ranked[i].rank ? nlohmann::ordered_json(ranked[i].rank) : nlohmann::ordered_json(nullptr)},
                           {"delta_aicc", num(ranked[i].delta_aicc)},
                           {"akaike_weight", num(ranked[i].akaike_weight)},
                           {"params", params_object(f.param_names, f.params)},
                           {"std_errors", params_object(f.param_names, f.std_errors)},
                           {"n_points", f.n_points},
                           {"rmse", num(f.rmse)},
                           {"aicc", num(f.aicc)},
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
      std::cout << "\n";
    }
    print_sections({{"fits", ft}, {"models", mt}}, o->format, std::cout);
    return kExitOk;
  };
}

}  // namespace sievebench::cli
