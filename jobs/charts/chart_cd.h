// `sievebench chart cd`: the critical-difference diagram of a model benchmark (Demsar 2006, section
// 3.2.4, adapted): every model on a mean-rank axis (1 = best) with its 95 % cluster-bootstrap
// interval, one row per model in rank order, and a thick bar under the rows for each group of
// models that are not distinguishable (jobs::Benchmark::groups: Holm-corrected Wilcoxon, alpha 0.05),
// plus the Nemenyi critical difference as a reference length at the top.
#pragma once

#include <string>

#include "jobs/charts/chart.h"
#include "jobs/analysis/ranking.h"

namespace sievebench::jobs {

// CSV columns: series (model | group | cd), model, group, mean_rank, mean_rank_lo, mean_rank_hi,
// y, x, dx, y_bar, y_cd, label. Model rows fill mean_rank.. y; group rows (groups of >= 2 models)
// x = the group's lowest mean rank, dx = its span, y_bar; the cd row x = 1, dx = CD, y_cd.
// std::invalid_argument when the benchmark ranked no model.
Chart cd_chart(const std::string& sweep_name, const Benchmark& benchmark);

}  // namespace sievebench::jobs
