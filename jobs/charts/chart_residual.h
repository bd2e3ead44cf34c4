// Inputs of the residual chart (jobs/charts/chart.h) from a stored run: its residual curves and every
// stored fit, each model evaluated from its stored parameters on a fine time grid.
//
// Panels = the curves the fitting stage fits (jobs::run_target): each passing size class (scope =
// class index) and the whole undersize (scope -1), data R = remaining mass / initial mass.
// Model curves, on n_grid equally spaced times from 0 to the last sample:
// * single-curve models: fitting::predict(model, stored params, t, {class diameter, deck}) on the
//   fit's own scope;
// * joint models (gaudin_trials, stored at scope -1, fitted to the class curves together): per class
//   panel R_i(t) with that class's diameter, and on the undersize panel the mass-weighted mixture
//   sum_i W0_i R_i(t) / sum_i W0_i (what the joint parameters predict for the combined curve);
// * windowed models (power_law) only while the model's passed fraction 1 - R <= 0.3, the window the
//   fit used (fitting/models/power_law.h);
// * fits whose parameters are missing or non-finite (bad_input, no_passage, ...) are not drawn: a
//   note names them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "fitting/curve.h"
#include "fitting/model_registry.h"
#include "jobs/charts/chart.h"

namespace sievebench::jobs {

inline constexpr int kResidualGridPoints = 201;
inline constexpr double kPowerLawWindowMaxPassed = 0.3;  // fitting/models/power_law.h kWindowMaxPassed

// Pure: the panels of one run. Fits of unknown models are noted and skipped.
ResidualChartInput residual_input(const std::vector<db::ResidualCurve>& classes, const std::vector<db::FitRecord>& fits,
                                  std::optional<fitting::DeckGeometry> deck, int n_grid = kResidualGridPoints);

// From the database at db_path (read-only): the job, its run, curves, fits, sweep name and swept
// values. std::runtime_error when the database, the job or its run does not exist.
ResidualChartInput load_residual_input(const std::string& db_path, std::int64_t job_id,
                                       int n_grid = kResidualGridPoints);

}  // namespace sievebench::jobs
