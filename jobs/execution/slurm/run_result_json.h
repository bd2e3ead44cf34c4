// solver::RunResult <-> JSON, lossless (every double reads back bit-identical, NaN/inf included).
// Shared by the Slurm result files and any backend that ships results as files.
//
// Layout (all keys carry their SI unit):
//   {"classes": [{"name", "diameter_m", "sieve_diameter_m", "volume_equivalent_diameter_m",
//                 "member_spheres", "particle_mass_kg", "initial_count", "initial_mass_kg"}],
//    "samples": [{"t_s", "mass_kg": [per class], "count": [per class], "kinetic_energy_j"}],
//    "passages": {"particle_id": [...], "size_class": [...], "t_s": [...]},   (columns, time order)
//    "diagnostics": {"steps", "settle_steps", "dt_s", ... every Diagnostics field under its name},
//    "stop_reason": "completed" | "unstable" | "stopped_by_hook",
//    "instability": null | {"t_s", "particle_id", "cause"}}
#pragma once

#include <nlohmann/json.hpp>

#include "solver/result.h"

namespace sievebench::jobs {

nlohmann::json run_result_to_json(const solver::RunResult& result);

// Strict inverse of run_result_to_json: a missing, mistyped or unknown field, or sample/passage
// columns of unequal length, throw slurm::FormatError (jobs/execution/slurm/format_error.h) with the field's
// JSON Pointer relative to `value`.
solver::RunResult run_result_from_json(const nlohmann::json& value);

}  // namespace sievebench::jobs
