// `sievebench chart KIND ... [--out DIR]`: a chart as DIR/<kind>[_<id>].{csv,gp,png,svg}: the plotted
// data as CSV, the gnuplot script that draws it (editable, re-run with `gnuplot FILE.gp` in DIR), and
// PNG + SVG (+ PDF where gnuplot has pdfcairo) rendered by gnuplot, at --size WxH px if given (jobs/charts/chart.h, jobs/charts/chart_output.h).
//   residual  --job N                 a run's remaining mass fraction per curve with every fitted model
//   cd        --sweep S [--scope]     critical-difference diagram of the benchmark (jobs/charts/chart_cd.h)
//   ranking   --sweep S [--by AXIS]   heatmap models x values of a swept parameter (mean AICc rank)
//   pareto    --sweep S | --csv FILE  accuracy versus cost with the Pareto front
//   stability --sweep S [--x A --y B] verdict map over two swept axes
//   response  --sweep S --param P --x A [--y B] [--model M] [--scope C]  a model parameter's surface
//   predict   --sweep S --at A=V ... [--model M]  predicted R(t) with its band (+ DEM runs there)
// Without gnuplot (not on PATH, or SIEVEBENCH_GNUPLOT not an executable) the CSV and the script are
// still written, a message on stderr says so, and the exit code is 0.
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/charts/chart.h"
#include "jobs/charts/chart_output.h"
#include "jobs/charts/chart_residual.h"
#include "jobs/charts/chart_response.h"
#include "jobs/analysis/prediction.h"
#include "jobs/charts/chart_study.h"
#include "jobs/charts/chart_cd.h"
#include "jobs/io/input_file.h"
#include "jobs/analysis/ranking.h"
#include "jobs/analysis/study.h"

namespace sievebench::cli {

// WIDTHxHEIGHT in px (200..10000 x 150..10000); std::runtime_error naming --size otherwise. Also
// used by `fit-csv --size`.
std::pair<int, int> parse_chart_size(const std::string& text);

namespace {

struct ChartOptions {
  std::string db = "./sievebench.db";
  std::string out = "charts";
  std::string size;  // WxH in px, empty = the chart's own
  std::int64_t job = 0;
  std::string sweep, csv, by, x_axis, y_axis;
  std::string model, param, curve_scope = "undersize";
  std::vector<std::string> at;
  std::string error_label = "error";
  bool log_error = false;
  std::optional<double> tolerance;
  std::vector<std::string> reference;
  jobs::RankScope scope = jobs::RankScope::all;
};

void add_out_option(CLI::App& app, std::string& out) {
  app.add_option("--out", out, "output directory (created if missing) for <kind>[_<id>].csv/.gp/.png/.svg/.pdf")
      ->default_str("charts");
}

void add_size_option(CLI::App& app, std::string& size) {
  app.add_option("--size", size,
                 "image size WIDTHxHEIGHT in px, e.g. 1600x1000 (PDF: the same at 96 px per inch; default: per chart)");
}

void add_study_options(CLI::App& app, ChartOptions& o) {
  app.add_option("--tolerance", o.tolerance,
                 "verdict threshold on max |dR(t)| against the reference [-] (default: 0.02)")
      ->check(CLI::PositiveNumber);
  app.add_option("--reference", o.reference,
                 "reference setting, one AXIS=VALUE per swept axis (AXIS: pointer or last token; default: the "
                 "setting with the most particle-steps)");
}

jobs::StudyOptions study_options(const ChartOptions& o) {
  jobs::StudyOptions s;
  if (o.tolerance) s.tolerance_max_abs_delta_r = *o.tolerance;
  for (const std::string& r : o.reference) {
    const auto eq = r.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::runtime_error("--reference '" + r + "': expected AXIS=VALUE, e.g. fraction_of_contact_time=0.02");
    }
    s.reference.emplace_back(r.substr(0, eq), r.substr(eq + 1));
  }
  return s;
}

jobs::Study load(const ChartOptions& o) {
  if (!std::filesystem::exists(o.db)) throw std::runtime_error("no database at " + o.db);
  return jobs::load_study(o.db, o.sweep, study_options(o));
}

jobs::Chart ranking(const ChartOptions& o) {
  jobs::RankingOptions ro;
  ro.scope = o.scope;
  ro.by = o.by;
  const jobs::Ranking r = jobs::rank_database(o.db, o.sweep, ro);
  if (r.n_comparisons == 0) {
    throw std::runtime_error("no fits to rank in sweep " + o.sweep + " (run `sievebench fit` first)");
  }
  if (r.by_parameter.empty()) throw std::runtime_error("sweep " + o.sweep + " has no swept parameter to break down by");
  if (!o.by.empty() && r.by_parameter.size() > 1) {
    std::string names;
    for (const auto& p : r.by_parameter) names += (names.empty() ? "" : ", ") + p.parameter;
    throw std::runtime_error("--by '" + o.by + "' names several axes (" + names + "): give the pointer");
  }
  return jobs::ranking_chart(o.sweep, r.by_parameter.front(), r.n_runs, r.n_comparisons);
}

jobs::Chart cd(const ChartOptions& o) {
  jobs::BenchmarkOptions bo;
  bo.scope = o.scope;
  bo.breakdown = false;
  const jobs::BenchmarkReport r = jobs::benchmark_database(o.db, o.sweep, bo);
  if (r.overall.models.empty()) {
    throw std::runtime_error("nothing to rank in sweep " + o.sweep + ": " + r.overall.verdict);
  }
  return jobs::cd_chart(o.sweep, r.overall);
}

jobs::Chart pareto(const ChartOptions& o) {
  if (!o.csv.empty()) {
    jobs::ParetoChartInput p =
        jobs::pareto_input_from_csv(jobs::read_input_file(o.csv, "pareto CSV", jobs::kMaxCsvInputBytes), o.csv);
    p.tolerance = o.tolerance;
    p.error_label = o.error_label;
    p.log_error = o.log_error;
    return jobs::pareto_chart(p);
  }
  jobs::ParetoChartInput p = jobs::pareto_input(load(o));
  p.log_error = o.log_error;
  return jobs::pareto_chart(p);
}

// Prints what was written; the gnuplot-missing message goes to stderr (exit code stays 0).
int finish(jobs::Chart chart, const ChartOptions& o) {
  if (!o.size.empty()) std::tie(chart.width_px, chart.height_px) = parse_chart_size(o.size);
  const jobs::ChartFiles f = jobs::write_chart(chart, o.out, jobs::find_gnuplot());
  for (const std::string& n : chart.notes) std::cerr << "sievebench chart: note: " << n << "\n";
  std::cout << "wrote " << f.csv.string() << "\n" << "wrote " << f.script.string() << "\n";
  if (f.rendered) {
    std::cout << "wrote " << f.png.string() << "\n" << "wrote " << f.svg.string() << "\n";
    if (f.has_pdf) std::cout << "wrote " << f.pdf.string() << "\n";
  } else {
    std::cerr << "sievebench chart: " << f.message << "\n";
  }
  return kExitOk;
}

}  // namespace

std::pair<int, int> parse_chart_size(const std::string& text) {
  const auto x = text.find('x');
  int w = 0, h = 0;
  const auto whole = [](const std::string& t, int& v) {
    if (t.empty() || t.size() > 5 || t.find_first_not_of("0123456789") != std::string::npos) return false;
    v = std::stoi(t);
    return true;
  };
  if (x == std::string::npos || !whole(text.substr(0, x), w) || !whole(text.substr(x + 1), h) || w < 200 || h < 150 ||
      w > 10000 || h > 10000) {
    throw std::runtime_error("--size '" + text + "': expected WIDTHxHEIGHT in px, each 200..10000 (height >= 150), e.g. 1600x1000");
  }
  return {w, h};
}

Action setup_chart(CLI::App& app) {
  auto o = std::make_shared<ChartOptions>();
  app.require_subcommand(1);
  app.footer(
      "Each chart writes DIR/<kind>[_<id>].csv (the plotted data), .gp (the gnuplot script: edit, then run "
      "`gnuplot <file>.gp` in DIR), .png and .svg. Without gnuplot on PATH (or with SIEVEBENCH_GNUPLOT set to "
      "something that is not an executable) only the CSV and the script are written, a message says so, and the "
      "exit code is 0. SIEVEBENCH_GNUPLOT=PATH selects the gnuplot executable.");

  CLI::App* residual = app.add_subcommand(
      "residual", "a run's remaining mass fraction per size class and undersize vs time, with every fitted model");
  add_db_option(*residual, o->db);
  residual->add_option("--job", o->job, "job id (see `sievebench query`)")->required();
  add_out_option(*residual, o->out);
  add_size_option(*residual, o->size);

  CLI::App* rank = app.add_subcommand("ranking", "heatmap: models x values of one swept parameter, cell = mean rank");
  add_db_option(*rank, o->db);
  rank->add_option("--sweep", o->sweep, "sweep name or id")->required();
  rank->add_option("--by", o->by,
                   "swept parameter: axis JSON Pointer or its last token (default: the first swept parameter by "
                   "pointer)");
  const std::vector<std::pair<std::string, jobs::RankScope>> scopes{
      {"all", jobs::RankScope::all}, {"undersize", jobs::RankScope::undersize}, {"classes", jobs::RankScope::classes}};
  const std::string scope_help = "curves compared: all (each class and the whole undersize), undersize, classes";
  add_choice_option(*rank, "--scope", o->scope, scopes, scope_help, "all");
  add_out_option(*rank, o->out);
  add_size_option(*rank, o->size);

  CLI::App* cdd = app.add_subcommand(
      "cd", "critical-difference diagram: models on the mean-rank axis of `sievebench rank`, groups not distinguishable joined");
  add_db_option(*cdd, o->db);
  cdd->add_option("--sweep", o->sweep, "sweep name or id")->required();
  add_choice_option(*cdd, "--scope", o->scope, scopes, scope_help, "all");
  add_out_option(*cdd, o->out);
  add_size_option(*cdd, o->size);

  CLI::App* par = app.add_subcommand(
      "pareto", "accuracy (max |dR| vs the reference) versus cost (median CPU s) per setting, Pareto front marked");
  add_db_option(*par, o->db);
  CLI::Option* sweep_opt = par->add_option("--sweep", o->sweep, "study sweep name or id (jobs/analysis/study.h)");
  CLI::Option* csv_opt =
      par->add_option("--csv", o->csv,
                      "instead of a study: a CSV with columns label,cost_cpu_s,error[,group] (e.g. benchmark output)");
  sweep_opt->excludes(csv_opt);
  par->add_option("--error-label", o->error_label, "y axis label for --csv (default: error)");
  par->add_flag("--log-error", o->log_error, "log scale on the error axis (errors <= 0 are listed, not plotted)");
  add_study_options(*par, *o);
  add_out_option(*par, o->out);
  add_size_option(*par, o->size);

  CLI::App* stab = app.add_subcommand("stability", "verdict map (ok / wrong / unstable / failed / no data) over two swept axes");
  add_db_option(*stab, o->db);
  stab->add_option("--sweep", o->sweep, "study sweep name or id")->required();
  stab->add_option("--x", o->x_axis, "x axis: pointer or last token (default: the sweep's first axis)");
  stab->add_option("--y", o->y_axis, "y axis: pointer or last token (default: the next axis; none for a 1-axis sweep)");
  add_study_options(*stab, *o);
  add_out_option(*stab, o->out);
  add_size_option(*stab, o->size);

  CLI::App* resp = app.add_subcommand(
      "response", "a model parameter against swept axes: design points with seed error bars, surrogate mean ± 2σ");
  add_db_option(*resp, o->db);
  resp->add_option("--sweep", o->sweep, "sweep name or id")->required();
  resp->add_option("--param", o->param, "model parameter, e.g. tau_s")->required();
  resp->add_option("--x", o->x_axis, "x axis: pointer or last token")->required();
  resp->add_option("--y", o->y_axis, "y axis: a colour map over x and y instead of a line");
  resp->add_option("--model", o->model, "process model (default: the best-ranked model of the best group of `rank`)");
  resp->add_option("--scope", o->curve_scope, "curve: a passing class name or undersize")->default_str("undersize");
  add_out_option(*resp, o->out);
  add_size_option(*resp, o->size);

  CLI::App* pred = app.add_subcommand("predict", "predicted residual curves with their 95 % band, DEM runs where simulated");
  add_db_option(*pred, o->db);
  pred->add_option("--sweep", o->sweep, "sweep name or id")->required();
  pred->add_option("--at", o->at, "AXIS=VALUE, once per swept axis")->required();
  pred->add_option("--model", o->model, "process model (default: the best-ranked model of the best group of `rank`)");
  add_out_option(*pred, o->out);
  add_size_option(*pred, o->size);

  return [o, residual, rank, cdd, par, stab, resp, pred]() {
    if (cdd->parsed()) return finish(cd(*o), *o);
    if (resp->parsed() || pred->parsed()) {
      const std::string model = o->model.empty() ? jobs::default_prediction_model(o->db, o->sweep) : o->model;
      const jobs::PredictionData data = jobs::load_prediction_data(o->db, o->sweep, model);
      const jobs::ResponseModel rm = jobs::ResponseModel::fit(data);
      if (resp->parsed()) return finish(jobs::response_chart(data, rm, o->param, o->curve_scope, o->x_axis, o->y_axis), *o);
      return finish(jobs::predict_chart(data, rm.predict(jobs::parse_at(data.axes, o->at))), *o);
    }
    if (residual->parsed()) return finish(jobs::residual_chart(jobs::load_residual_input(o->db, o->job)), *o);
    if (rank->parsed()) return finish(ranking(*o), *o);
    if (par->parsed()) {
      if (o->sweep.empty() && o->csv.empty()) {
        std::cerr << "sievebench chart pareto: one of --sweep or --csv is required\n";
        return kExitUsage;
      }
      return finish(pareto(*o), *o);
    }
    if (stab->parsed()) {
      const jobs::Study study = load(*o);
      if (study.settings.empty()) throw std::runtime_error("sweep " + o->sweep + " has no jobs");
      return finish(jobs::stability_chart(jobs::stability_input(study, o->x_axis, o->y_axis)), *o);
    }
    return kExitUsage;
  };
}

}  // namespace sievebench::cli
