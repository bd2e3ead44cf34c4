// The fitting stage: stored residual curves of a run -> fitting::fit_models -> one fits row per
// (run, scope, model) (docs/architecture.md §6 step 6).
//
// Contract:
// * Curves fitted: every passing size class (diameter_m < the deck's clear aperture_m from the job's
//   scene JSON, initial mass > 0; every class with mass when the scene gives no aperture) as scope =
//   its class index, and the whole undersize (those classes combined by mass, fitting::combine_by_mass)
//   as scope = db::kScopeAllUndersize. Joint models (gaudin_trials) fit all passing classes at once and
//   are stored under scope = db::kScopeAllUndersize with extra_json.joint = true.
// * Sieve intervals (db::load_interval_curves; scene /output/sieve_intervals_m): every interval
//   curve is fitted with every model the same way, normalised by the interval's initial mass, and
//   stored in interval_fits (db::upsert_interval_fit) under its interval index; a joint model fits
//   all interval curves at once (each at the midpoint of its part below the aperture, [lower_m,
//   min(upper_m, aperture_m))), stored under db::kIntervalJoint. There is no whole-undersize
//   interval curve (it is the class undersize). An interval with no initial mass, or whose lower
//   bound is at or above the clear aperture (nothing can pass), is not fitted and gets no row: the
//   report's note names it.
// * Models: FitStageOptions::models if given, else the sweep's fit_models_json, else (empty array)
//   every registry model. Unknown names are rejected (std::invalid_argument) before anything is written.
// * Idempotent: without `refit`, a (run, model) pair that already has a fit row is not fitted again
//   (class and interval fit tables each on their own);
//   with `refit` every requested fit row is recomputed and replaced (db::upsert_fit keeps its id).
// * A fit failure is a row with its fitting::FitStatus keyword (bad_input, no_passage, ...), never an
//   exception; a run whose curves cannot be fitted at all (no passing class) gets one bad_input row
//   per requested model so that it is not reported as missing again.
//
// Header usable from cli/: the database appears only as a forward-declared db::Connection or a path.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/records.h"
#include "fitting/curve.h"
#include "fitting/fit_result.h"

namespace sievebench::db {
class Connection;
}

namespace sievebench::jobs {

// A fitting::FitTarget plus the DB scope of each of its curves.
struct RunTarget {
  fitting::FitTarget target;
  std::vector<int> scopes;  // scopes[i]: size class index of target.curves[i], or db::kScopeAllUndersize
  std::string note;         // why the target is empty (no passing class, ...); else empty
};

// Deck geometry of a scene document (jobs/scene_json layout): aperture_m and bar_width_m of a
// punched_plate, aperture_m and wire_diameter_m of a woven_wire surface; nullopt when absent or
// not valid JSON.
std::optional<fitting::DeckGeometry> deck_geometry_from_scene(std::string_view scene_json);

// Builds the curves to fit from a run's stored classes (db::load_residual_curves) and its scene.
RunTarget run_target(const std::vector<db::ResidualCurve>& classes, std::optional<fitting::DeckGeometry> deck);

// "<class>[<lower>-<upper> mm]" (4 significant digits): how an interval curve is named in fits,
// reports and rankings, e.g. "fines[2-2.5 mm]".
std::string interval_label(const std::string& class_name, double lower_m, double upper_m);

// Interval curves to fit (see the contract above); scopes[i] = interval index, note = the intervals
// left out and why.
RunTarget interval_target(const std::vector<db::IntervalCurve>& intervals, std::optional<fitting::DeckGeometry> deck);

// Keywords of `models`, or every registry model when empty; throws std::invalid_argument for an
// unknown keyword (message lists the valid ones).
std::vector<std::string> resolve_models(const std::vector<std::string>& models);

// fitting::FitResult -> fits row (params/std_errors as {"<param name>": value} with NaN -> null;
// extra_json: aic, lag1_autocorr, cond_j, bound_mask, correlation, starts, termination,
// pred_t90_rel_err, window_limited, joint, curve_label).
db::FitRecord to_fit_record(const fitting::FitResult& fit, db::RunId run, int scope, double fitted_at);

// Inverse of to_fit_record for the fields ranking uses (status, metrics, window_limited, ...).
// Unknown status text maps to bad_input.
fitting::FitResult fit_result_from_record(const db::FitRecord& record);

struct FitStageOptions {
  std::vector<std::string> models;  // empty: the sweep's fit_models_json, or all models
  bool refit = false;
  fitting::FitOptions fit;
};

struct RunFitReport {
  db::RunId run;
  int n_written = 0;     // fit rows inserted or replaced (class and interval fits)
  int n_interval_written = 0;  // of those, sieve-interval fits (interval_fits rows)
  int n_usable = 0;      // of those, usable statuses (ok, at_bound, ambiguous)
  int n_skipped = 0;     // models skipped because their class fits were there already (no refit)
  double wall_time_s = 0.0;
  std::string note;      // RunTarget::note of the classes and of the intervals, "; "-separated
  std::size_t position = 0, total = 0;  // fit_runs: this is run `position` (1-based) of `total`
};

// Fits one stored run and writes the rows; `scene_json` is its job's params_json and
// `sweep_models_json` its sweep's fit_models_json (used when options.models is empty). The worker
// calls this right after db::complete. Throws only for database errors or unknown model names.
RunFitReport fit_run(db::Connection& c, db::RunId run, std::string_view scene_json,
                     std::string_view sweep_models_json, const FitStageOptions& options = {});

// As above, looking the job and sweep of `run` up (std::runtime_error if the run does not exist).
RunFitReport fit_run(db::Connection& c, db::RunId run, const FitStageOptions& options = {});

struct FitSelection {
  std::optional<db::SweepId> sweep;  // default: every sweep
};

// Every run of the selection that lacks a row for one of its models (all runs with `refit`), in run
// id order. `on_run` (optional) is called after each run.
std::vector<RunFitReport> fit_runs(db::Connection& c, const FitSelection& selection, const FitStageOptions& options,
                                   const std::function<void(const RunFitReport&)>& on_run = {});

// As above on the database at `db_path` (must exist; migrated if older). `sweep_name_or_id` empty =
// every sweep; unknown sweep: std::runtime_error.
std::vector<RunFitReport> fit_database(const std::string& db_path, const std::string& sweep_name_or_id,
                                       const FitStageOptions& options,
                                       const std::function<void(const RunFitReport&)>& on_run = {});

}  // namespace sievebench::jobs
