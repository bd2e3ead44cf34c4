// The model-ranking report shared by `sievebench rank`, `fit-csv` and `demo`: per-model summary
// (mean rank, win rate, failures, median RMSE and predictive error) and the breakdown by swept
// parameter value, as tables in the --format choices.
#pragma once

#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cli/table.h"
#include "jobs/ranking.h"

namespace sievebench::cli {

// One row per model, best mean rank first (unranked models last). Columns: model, comparisons,
// ranked, mean_rank, win_rate, mean_akaike_weight, failures, median_rmse, median_pred_rmse,
// median_abs_t90_rel_err, note ("joint/windowed: not ranked" when never ranked).
Table model_summary_table(const std::vector<fitting::ModelSummary>& models);

// One row per (parameter, value, model); `best` = 1 on the row of the group's winner
// (jobs::best_model), else 0.
Table breakdown_table(const jobs::Ranking& ranking);

// Named tables: table format = "<name>:" heading + aligned table + blank line; csv = the tables in
// order separated by one empty line; json = one object {"<name>": [rows...], ...}.
void print_sections(const std::vector<std::pair<std::string, Table>>& sections, Format format, std::ostream& out);

// Cell of a double; NaN/inf -> empty (NULL).
Cell number_cell(double v);

}  // namespace sievebench::cli
