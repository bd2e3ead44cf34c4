// "No more model than the scene needs": resolving `"run": {"resolution": "auto"}` (solver/scene.h,
// AutoResolution) into a concrete scene before the run.
//
// Knobs, each made cheaper step by step from the scene as given (the conservative reference):
//   time step        /run/time_step/fraction_of_contact_time (or dt_s) x 2, x 4, never above t_c,min / 4;
//   stiffness        /material/*/normal_stiffness_n_per_m / 4 (or collision_time_s x 2): the contact
//                    time doubles, k = m_eff (pi^2 + ln^2 e) / t_c^2 (solver/material.h), and with a
//                    fractional time step dt doubles with it; restitution and friction are unchanged;
//   clump resolution every class whose shape has a resolution (rod sphere_count, disc spheres_across,
//                    cuboid spheres_x/y/z) coarsened to about 2/3 of its spheres (never below 2).
// Accuracy of a setting: max over classes and sample times of |mean_seeds R(t) - mean_seeds R_ref(t)|
// (jobs/analysis/study.h, max_abs_delta_r), R = remaining mass fraction, the reference being the scene as given.
//
// Sources:
//   stored study (AutoResolution::study = a sweep name in the same database, e.g. one run by
//     `sievebench submit` over dt/t_c and collision time): the cheapest setting (median CPU s) whose
//     verdict is ok at the requested tolerance (jobs/analysis/study.h), its axis values applied to the scene;
//     the study's reference if none is ok.
//   pilot study (no study named): a greedy search over the knobs above, each candidate run on
//     `pilot_seeds` seeds (scene seed, seed + 1, ...) over the first pilot_time_s of vibration, the same
//     seeds for every candidate; a candidate is kept if its verdict is ok (no unstable run and
//     max |dR| <= tolerance), and the search moves on to the next knob at the first rejection.
//     Every candidate is cheaper than the one it refines by construction (larger dt, softer contact,
//     fewer spheres), so the last kept candidate is the cheapest accepted one.
// The pilot is a statistical estimate: with few seeds and small classes the seed-to-seed noise
// (ResolutionChoice::reference_noise) can exceed the tolerance; the search then keeps the reference
// (conservative, never cheaper than asked for). The pilot's own cost is reported (pilot_cpu_s); a
// worker reuses a pilot for every job of the same scene family (jobs/execution/worker.h), so it is paid once per
// family and worker process, not per replicate.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/analysis/study.h"
#include "solver/result.h"
#include "solver/scene.h"
#include "solver/simulation.h"

namespace sievebench::jobs {

// solver::run, or a test double with the same contract (the workers and the pilot study take one).
using RunFunction = std::function<solver::RunResult(const solver::Scene&, const solver::RunHooks&)>;

struct ResolutionChoice {
  solver::Scene scene;               // the scene to run: knobs applied, resolution request cleared
  std::vector<AxisValue> setting;    // knob values applied (JSON Pointer into the scene document, value)
  std::string source;                // "pilot" or "study <name>"
  double tolerance_max_abs_delta_r = 0.0;
  double expected_max_abs_delta_r = kStudyNaN;  // of the chosen setting against the reference
  double reference_noise = kStudyNaN;           // seed-to-seed noise of the reference (jobs/analysis/study.h)
  double reference_cpu_s = kStudyNaN, chosen_cpu_s = kStudyNaN;  // medians over the pilot/study seeds
  double reference_particle_steps = kStudyNaN, chosen_particle_steps = kStudyNaN;
  double pilot_cpu_s = 0.0;          // CPU time spent in pilot runs (0 for a stored study)
  int pilot_runs = 0;
  std::vector<SettingSummary> tried;  // every candidate with its verdict (reference first)
  std::string reason;                 // one sentence: what was chosen and why

  nlohmann::json to_json() const;     // for runs.diagnostics_json["resolution"]
  std::string text() const;           // human-readable summary (several lines)
};

// `scene` with the AxisValues applied to its JSON document (scene_to_json -> pointer assignments ->
// parse_scene). ProblemsError naming the pointer if a pointer does not exist in the document or the
// result is not a valid scene.
solver::Scene apply_setting(const solver::Scene& scene, const std::vector<AxisValue>& setting);

// The pilot's candidate refinements of `current` for the given knob stage, cheapest last; empty if
// the knob does not apply. Stage 0: time step (needs t_c,min = the reference run's min contact time),
// 1: stiffness, 2: clump resolution. Exposed for tests.
std::vector<std::vector<AxisValue>> pilot_candidates(const solver::Scene& scene, const std::vector<AxisValue>& current,
                                                     int stage, double min_contact_time_s);

// Pilot study (see above). `run` is solver::run in production; hooks are passed to every pilot run
// (progress / heartbeats / stop requests: a run stopped by its hook aborts the pilot with
// std::runtime_error). std::invalid_argument if the scene carries no resolution request.
ResolutionChoice choose_by_pilot(const solver::Scene& scene, const RunFunction& run, const solver::RunHooks& hooks);

// From an analysed stored study (load_study with the scene's tolerance).
ResolutionChoice choose_from_study(const solver::Scene& scene, const Study& study);

// Dispatch: the stored study named in the request (read from db_path; std::runtime_error if the
// request names a study and db_path is empty or the sweep does not exist), else the pilot.
ResolutionChoice resolve_auto(const solver::Scene& scene, const std::string& db_path, const RunFunction& run,
                              const solver::RunHooks& hooks);

// Key that identifies scenes which share a pilot: the canonical scene document without the seed
// (a sweep's replicates share one pilot).
std::string resolution_family_key(const solver::Scene& scene);

}  // namespace sievebench::jobs
