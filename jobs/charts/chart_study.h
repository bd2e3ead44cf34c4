// Inputs of the pareto and stability charts (jobs/charts/chart.h) from a speed-versus-accuracy study
// (jobs/analysis/study.h), and of the pareto chart from a user CSV (benchmark outputs). Pure: the database
// is read by jobs::load_study.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "jobs/charts/chart.h"
#include "jobs/analysis/study.h"

namespace sievebench::jobs {

// The axis of `axes` named by `name` (its JSON Pointer, or its last token if that is unique);
// std::runtime_error naming `option` and listing the axes otherwise.
std::string resolve_axis(const std::vector<std::string>& axes, const std::string& name, const std::string& option);

// Every setting: cost = median_cpu_s, error = max_abs_delta_r, verdict and Pareto flag as the study
// decided, label = its setting, group = its value of the first axis when there are >= 2 axes (e.g.
// one colour per integrator), else "settings". Tolerance = the study's.
ParetoChartInput pareto_input(const Study& study);

// Cells over x_axis x y_axis (names resolved by resolve_axis; empty = the first / second axis of the
// study; a study with one axis gives one row). Axis values in order of first appearance among the
// settings. Several settings on one cell (a third axis) merge into the worst verdict, in the order
// unstable > failed > wrong > no_data > ok > reference, with the largest max |dR|.
// std::runtime_error for a study without axes or x_axis == y_axis.
StabilityChartInput stability_input(const Study& study, const std::string& x_axis = {},
                                    const std::string& y_axis = {});

// A CSV with header columns label, cost_cpu_s, error and optionally group (any order, other columns
// ignored): one point each, the Pareto front computed with pareto_front(). std::invalid_argument
// naming the line and column for a missing column, a non-numeric cost/error, or no data row.
// `source` (e.g. the file name) goes into the title and the file stem pareto_<stem of source>.
ParetoChartInput pareto_input_from_csv(std::string_view csv_text, const std::string& source);

}  // namespace sievebench::jobs
