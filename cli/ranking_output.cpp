#include "cli/ranking_output.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

namespace sievebench::cli {

Cell number_cell(double v) { return std::isfinite(v) ? Cell(v) : Cell(); }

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
    cells.push_back(m.n_ranked == 0 ? Cell(std::string("joint/windowed fit: not ranked")) : Cell());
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

}  // namespace sievebench::cli
