#include "cli/ranking_output.h"

#include <algorithm>
#include <stdexcept>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

namespace sievebench::cli {

Cell number_cell(double v) { return std::isfinite(v) ? Cell(v) : Cell(); }

Cell rounded_cell(double v) { return std::isfinite(v) ? Cell(people_number(v)) : Cell(); }

namespace {

std::vector<Cell> summary_cells(const fitting::ModelSummary& m) {
  return {m.model,
          static_cast<std::int64_t>(m.n_runs),
          static_cast<std::int64_t>(m.n_ranked),
          number_cell(m.mean_rank),
          number_cell(m.win_rate),
          number_cell(m.mean_akaike_weight),
          static_cast<std::int64_t>(m.n_failures),
          number_cell(m.median_rmse),
          number_cell(m.median_pred_rmse),
          number_cell(m.median_abs_t90_rel_err)};
}

const std::vector<std::string> kSummaryColumns{"model",      "comparisons",    "ranked",
                                               "mean_rank",  "win_rate",       "mean_akaike_weight",
                                               "failures",   "median_rmse",    "median_pred_rmse",
                                               "median_abs_t90_rel_err"};

std::vector<fitting::ModelSummary> by_mean_rank(std::vector<fitting::ModelSummary> v) {
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    const bool ra = a.n_ranked > 0 && std::isfinite(a.mean_rank), rb = b.n_ranked > 0 && std::isfinite(b.mean_rank);
    if (ra != rb) return ra;
    return ra && a.mean_rank < b.mean_rank;
  });
  return v;
}

}  // namespace

Table model_summary_table(const std::vector<fitting::ModelSummary>& models) {
  Table t{kSummaryColumns, {}};
  t.columns.push_back("note");
  for (const auto& m : by_mean_rank(models)) {
    auto cells = summary_cells(m);
    if (m.n_ranked == 0) {
      cells.emplace_back(std::string("joint/windowed fit: not ranked"));
    } else {
      cells.emplace_back();
    }
    t.rows.push_back(std::move(cells));
  }
  return t;
}

Table breakdown_table(const jobs::Ranking& ranking) {
  Table t{{"parameter", "value"}, {}};
  for (const auto& c : kSummaryColumns) t.columns.push_back(c);
  t.columns.push_back("best");
  for (const auto& p : ranking.by_parameter) {
    for (const auto& g : p.groups) {
      const std::string best = jobs::best_model(g.models);
      for (const auto& m : by_mean_rank(g.models)) {
        std::vector<Cell> cells{p.parameter, g.group};
        for (auto& c : summary_cells(m)) cells.push_back(std::move(c));
        cells.push_back(static_cast<std::int64_t>(m.model == best));
        t.rows.push_back(std::move(cells));
      }
    }
  }
  return t;
}

void print_sections(const std::vector<std::pair<std::string, Table>>& sections, Format format, std::ostream& out) {
  if (format == Format::json) {
    nlohmann::json obj = nlohmann::json::object();
    for (const auto& [name, table] : sections) {
      std::ostringstream s;
      print_table(table, Format::json, s);
      obj[name] = nlohmann::json::parse(s.str());
    }
    out << obj.dump(2) << "\n";
    return;
  }
  for (std::size_t i = 0; i < sections.size(); ++i) {
    if (i) out << "\n";
    if (format == Format::table) out << sections[i].first << ":\n";
    print_table(sections[i].second, format, out);
  }
}

namespace {

using nlohmann::json;

// Table cells: 4 significant digits as text in the table format, the double itself otherwise.
Cell num(double v, Format f) { return f == Format::table ? rounded_cell(v) : number_cell(v); }

std::string num_text(double v) { return std::isfinite(v) ? std::get<std::string>(rounded_cell(v)) : "n/a"; }

std::string ci_text(double lo, double hi) { return "[" + num_text(lo) + ", " + num_text(hi) + "]"; }

json jnum(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string join_names(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i == 0 ? "" : i + 1 == v.size() ? " and " : ", ") + v[i];
  return s;
}

const std::vector<std::string> kModelColumns{"model",          "group",          "mean_rank",        "mean_rank_ci",
                                             "win_rate",       "win_rate_ci",    "cross_seed_error", "error_over_noise_floor",
                                             "in_sample_rmse", "mean_delta_aicc", "failures",        "blocks"};

Table model_table(const jobs::Benchmark& b, Format f) {
  Table t{kModelColumns, {}};
  for (const auto& m : b.models) {
    t.rows.push_back({m.model, static_cast<std::int64_t>(m.group), num(m.mean_rank, f),
                      ci_text(m.mean_rank_lo, m.mean_rank_hi), num(m.win_rate, f), ci_text(m.win_rate_lo, m.win_rate_hi),
                      num(m.cross_seed_error, f), num(m.error_over_noise_floor, f), num(m.in_sample_rmse, f),
                      num(m.mean_delta_aicc, f), static_cast<std::int64_t>(m.n_failures),
                      static_cast<std::int64_t>(m.n_blocks)});
  }
  return t;
}

Table spread_table(const jobs::Benchmark& b, Format f) {
  Table t{{"model", "parameter", "blocks", "mean", "seed_sd", "median_wald_se", "sd_over_se"}, {}};
  for (const auto& p : b.spread)
    t.rows.push_back({p.model, p.parameter, static_cast<std::int64_t>(p.n_blocks), num(p.mean, f), num(p.seed_sd, f),
                      num(p.median_wald_se, f), num(p.sd_over_se, f)});
  return t;
}

Table noise_table(const jobs::Benchmark& b, Format f) {
  Table t{{"point", "curve", "seeds", "loo_rms", "loo_max", "sigma"}, {}};
  for (const auto& n : b.noise)
    t.rows.push_back({n.point_label.empty() ? std::to_string(n.point) : n.point_label, n.curve,
                      static_cast<std::int64_t>(n.n_seeds), num(n.loo_rms, f), num(n.loo_max, f), num(n.sigma, f)});
  return t;
}

json benchmark_json(const jobs::Benchmark& b) {
  json j = {{"score", b.score},
            {"n_runs", b.n_runs},
            {"n_points", b.n_points},
            {"n_seeds", b.n_seeds},
            {"n_blocks", b.n_blocks},
            {"n_skipped_blocks", b.n_skipped_blocks},
            {"noise_floor", jnum(b.noise_floor)},
            {"friedman_chi2", jnum(b.friedman_chi2)},
            {"friedman_p", jnum(b.friedman_p)},
            {"iman_davenport_f", jnum(b.iman_davenport_f)},
            {"iman_davenport_p", jnum(b.iman_davenport_p)},
            {"nemenyi_cd", jnum(b.nemenyi_cd)},
            {"too_few_points", b.too_few_points},
            {"verdict", b.verdict}};
  json groups = json::array();
  for (std::size_t g = 0; g < b.groups.size(); ++g)
    groups.push_back({{"group", g}, {"models", b.groups[g].models}, {"p", jnum(b.groups[g].p)}});
  j["groups"] = groups;
  json models = json::array();
  for (const auto& m : b.models) {
    models.push_back({{"model", m.model},
                      {"group", m.group},
                      {"mean_rank", jnum(m.mean_rank)},
                      {"mean_rank_ci", {jnum(m.mean_rank_lo), jnum(m.mean_rank_hi)}},
                      {"win_rate", jnum(m.win_rate)},
                      {"win_rate_ci", {jnum(m.win_rate_lo), jnum(m.win_rate_hi)}},
                      {"cross_seed_error", jnum(m.cross_seed_error)},
                      {"error_over_noise_floor", jnum(m.error_over_noise_floor)},
                      {"in_sample_rmse", jnum(m.in_sample_rmse)},
                      {"mean_delta_aicc", jnum(m.mean_delta_aicc)},
                      {"failures", m.n_failures},
                      {"blocks", m.n_blocks}});
  }
  j["models"] = models;
  json spread = json::array();
  for (const auto& p : b.spread)
    spread.push_back({{"model", p.model},
                      {"parameter", p.parameter},
                      {"blocks", p.n_blocks},
                      {"mean", jnum(p.mean)},
                      {"seed_sd", jnum(p.seed_sd)},
                      {"median_wald_se", jnum(p.median_wald_se)},
                      {"sd_over_se", jnum(p.sd_over_se)}});
  j["parameter_spread"] = spread;
  json noise = json::array();
  for (const auto& n : b.noise)
    noise.push_back({{"point", n.point_label},
                     {"scope", n.scope},
                     {"curve", n.curve},
                     {"seeds", n.n_seeds},
                     {"loo_rms", jnum(n.loo_rms)},
                     {"loo_max", jnum(n.loo_max)},
                     {"sigma", jnum(n.sigma)}});
  j["noise_floor_blocks"] = noise;
  return j;
}

// The columns of each csv section (csv_rows fills exactly these, besides section/parameter/value).
const std::vector<std::pair<std::string, std::vector<const char*>>> kCsvSections = {
    {"summary", {"n_points", "n_seeds", "blocks", "noise_floor", "friedman_p", "iman_davenport_p", "nemenyi_cd", "verdict"}},
    {"models",
     {"model", "group", "mean_rank", "mean_rank_lo", "mean_rank_hi", "win_rate", "win_rate_lo", "win_rate_hi",
      "cross_seed_error", "error_over_noise_floor", "in_sample_rmse", "mean_delta_aicc", "failures", "blocks"}},
    {"parameter_spread", {"model", "param", "blocks", "mean", "seed_sd", "median_wald_se", "sd_over_se"}},
    {"noise_floor", {"point", "curve", "n_seeds", "loo_rms", "loo_max", "sigma"}},
};

std::vector<const char*> csv_section_columns(const std::string& name) {
  for (const auto& [n, c] : kCsvSections)
    if (n == name) return c;
  throw std::invalid_argument("unknown rank table '" + name + "'");
}

void csv_rows(const jobs::Benchmark& b, const std::string& parameter, const std::string& value, Table& t) {
  const std::size_t w = t.columns.size();
  auto row = [&](const std::string& section) {
    std::vector<Cell> r(w);
    r[0] = section;
    r[1] = parameter;
    r[2] = value;
    return r;
  };
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(t.columns.begin(), t.columns.end(), name) - t.columns.begin());
  };
  {
    auto r = row("summary");
    r[col("n_points")] = static_cast<std::int64_t>(b.n_points);
    r[col("n_seeds")] = static_cast<std::int64_t>(b.n_seeds);
    r[col("blocks")] = static_cast<std::int64_t>(b.n_blocks);
    r[col("noise_floor")] = number_cell(b.noise_floor);
    r[col("friedman_p")] = number_cell(b.friedman_p);
    r[col("iman_davenport_p")] = number_cell(b.iman_davenport_p);
    r[col("nemenyi_cd")] = number_cell(b.nemenyi_cd);
    r[col("verdict")] = b.verdict;
    t.rows.push_back(std::move(r));
  }
  for (const auto& m : b.models) {
    auto r = row("model");
    r[col("model")] = m.model;
    r[col("group")] = static_cast<std::int64_t>(m.group);
    r[col("mean_rank")] = number_cell(m.mean_rank);
    r[col("mean_rank_lo")] = number_cell(m.mean_rank_lo);
    r[col("mean_rank_hi")] = number_cell(m.mean_rank_hi);
    r[col("win_rate")] = number_cell(m.win_rate);
    r[col("win_rate_lo")] = number_cell(m.win_rate_lo);
    r[col("win_rate_hi")] = number_cell(m.win_rate_hi);
    r[col("cross_seed_error")] = number_cell(m.cross_seed_error);
    r[col("error_over_noise_floor")] = number_cell(m.error_over_noise_floor);
    r[col("in_sample_rmse")] = number_cell(m.in_sample_rmse);
    r[col("mean_delta_aicc")] = number_cell(m.mean_delta_aicc);
    r[col("failures")] = static_cast<std::int64_t>(m.n_failures);
    r[col("blocks")] = static_cast<std::int64_t>(m.n_blocks);
    t.rows.push_back(std::move(r));
  }
  for (const auto& p : b.spread) {
    auto r = row("parameter_spread");
    r[col("model")] = p.model;
    r[col("param")] = p.parameter;
    r[col("blocks")] = static_cast<std::int64_t>(p.n_blocks);
    r[col("mean")] = number_cell(p.mean);
    r[col("seed_sd")] = number_cell(p.seed_sd);
    r[col("median_wald_se")] = number_cell(p.median_wald_se);
    r[col("sd_over_se")] = number_cell(p.sd_over_se);
    t.rows.push_back(std::move(r));
  }
  for (const auto& n : b.noise) {
    auto r = row("noise_floor");
    r[col("point")] = n.point_label;
    r[col("curve")] = n.curve;
    r[col("n_seeds")] = static_cast<std::int64_t>(n.n_seeds);
    r[col("loo_rms")] = number_cell(n.loo_rms);
    r[col("loo_max")] = number_cell(n.loo_max);
    r[col("sigma")] = number_cell(n.sigma);
    t.rows.push_back(std::move(r));
  }
}

void print_text(const jobs::Benchmark& b, std::ostream& out, const std::string& indent) {
  out << indent << b.n_points << " points (>= " << b.n_seeds << " seeds each), " << b.n_blocks
      << " blocks (point x curve)";
  if (b.n_skipped_blocks) out << ", " << b.n_skipped_blocks << " single-seed blocks skipped";
  out << "\n" << indent << "noise floor (seed-to-seed SD of R, RMS over t and blocks): " << num_text(b.noise_floor)
      << "\n";
  out << indent << "Friedman chi2 = " << num_text(b.friedman_chi2) << " (p = " << num_text(b.friedman_p)
      << "), Iman-Davenport F = " << num_text(b.iman_davenport_f) << " (p = " << num_text(b.iman_davenport_p)
      << "), Nemenyi CD = " << num_text(b.nemenyi_cd) << "\n";
  out << indent << b.verdict << "\n";
  for (const std::string& s : group_sentences(b)) out << indent << "  " << s << "\n";
}

}  // namespace

std::vector<std::string> rank_csv_tables() {
  std::vector<std::string> out;
  for (const auto& [n, c] : kCsvSections) out.push_back(n);
  return out;
}

std::vector<std::string> group_sentences(const jobs::Benchmark& b) {
  std::vector<std::string> out;
  for (std::size_t g = 0; g < b.groups.size(); ++g) {
    const auto& gr = b.groups[g];
    std::string s = "group " + std::to_string(g) + ": ";
    if (gr.models.size() == 1) {
      s += gr.models.front() + " (alone" + (std::isfinite(gr.p) ? ", p = " + num_text(gr.p) : std::string()) + ")";
    } else {
      s += join_names(gr.models) + " are not distinguishable here (p = " +
           num_text(gr.p) + ")";
    }
    out.push_back(std::move(s));
  }
  return out;
}

void print_benchmark(const jobs::BenchmarkReport& r, Format format, std::ostream& out, const std::string& csv_table) {
  const jobs::Benchmark& b = r.overall;
  if (format == Format::json) {
    json j = benchmark_json(b);
    json by = json::array();
    for (const auto& br : r.by_parameter) {
      json e = benchmark_json(br.benchmark);
      e["parameter"] = br.parameter;
      e["value"] = br.value;
      by.push_back(std::move(e));
    }
    j["by_parameter"] = by;
    out << j.dump(2) << "\n";
    return;
  }
  if (format == Format::csv) {
    // One table per CSV: every section in one table with a `section` column (the default), or with
    // --table the rows of one section with its own columns.
    Table all{{"section", "parameter", "value"}, {}};
    for (const auto& [name, c] : kCsvSections)
      for (const char* col : c)
        if (std::find(all.columns.begin(), all.columns.end(), col) == all.columns.end()) all.columns.emplace_back(col);
    csv_rows(b, "", "", all);
    for (const auto& br : r.by_parameter) csv_rows(br.benchmark, br.parameter, br.value, all);
    if (csv_table.empty()) {
      print_table(all, Format::csv, out);
      return;
    }
    const auto cols = csv_section_columns(csv_table);
    Table t{{"parameter", "value"}, {}};
    std::vector<std::size_t> index{1, 2};
    for (const char* c : cols) {
      t.columns.emplace_back(c);
      index.push_back(static_cast<std::size_t>(std::find(all.columns.begin(), all.columns.end(), c) - all.columns.begin()));
    }
    const std::string section = csv_table == "models" ? "model" : csv_table;
    for (const auto& row : all.rows) {
      if (std::get<std::string>(row[0]) != section) continue;
      std::vector<Cell> cells;
      for (std::size_t i : index) cells.push_back(row[i]);
      t.rows.push_back(std::move(cells));
    }
    print_table(t, Format::csv, out);
    return;
  }
  out << "benchmark of " << b.n_runs << " runs; score: "
      << (b.score == "cross_seed" ? "cross-seed predictive error (fit seed i, evaluate on every other seed j)"
                                  : "delta AICc within each run (in-sample, optimistic)")
      << "\n";
  print_text(b, out, "");
  out << "\nmodels (mean rank and win rate with 95 % cluster-bootstrap intervals over points):\n";
  print_table(model_table(b, format), format, out);
  if (!b.spread.empty()) {
    out << "\nparameter_spread (medians over points of the seed mean, seed-to-seed SD and Wald SE):\n";
    print_table(spread_table(b, format), format, out);
  }
  if (!b.noise.empty()) {
    out << "\nnoise_floor (per point and curve; sigma = loo_rms sqrt((n-1)/n) is what errors are divided by):\n";
    print_table(noise_table(b, format), format, out);
  }
  for (const auto& br : r.by_parameter) {
    out << "\nby " << br.parameter << " = " << br.value << ":\n";
    print_text(br.benchmark, out, "  ");
    print_table(model_table(br.benchmark, format), format, out);
  }
}

}  // namespace sievebench::cli
