// Scene <-> JSON: the user-facing scene document (layout below) and its validation.
//
// Layout (every key carries its unit; angles are degrees here and radians in solver::Scene):
//   { "name": "scene",                                                    optional
//     "particles": {                                                      REQUIRED
//       "density_kg_m3": 2500,                                            optional, > 0
//       "total_mass_kg": 0.1,                                             required iff classes use mass_fraction
//       "classes": [ {"name": "fines", "diameter_m": 0.003,               REQUIRED, non-empty, names unique
//                     "count": 953 | "mass_fraction": 0.33,               exactly one; all classes the same one
//                     "shape": {"type": "sphere"} }, ...],                shape optional; clumps (scaled so that
//                   | {"type": "rod", "aspect_ratio": 3, "sphere_count": 3}     diameter_m = sieve diameter,
//                   | {"type": "disc", "aspect_ratio": 4, "spheres_across": 4}  solver/scene.h):
//                   | {"type": "cuboid", "spheres_x": 2, "spheres_y": 2, "spheres_z": 2, "spacing_ratio": 1}
//                   | {"type": "tetrahedron", "spacing_ratio": 1} | {"type": "dumbbell", "spacing_ratio": 1}
//                   | {"type": "clump", "members": [{"offset_rel": [x, y, z], "radius_rel": r}, ...]}
//                   instead of diameter_m, a size distribution (solver/scene.h SizeDistribution):
//                   "diameter": {"distribution": "uniform"|"normal"|"lognormal", "basis": "number"|"mass",
//                                "min_m", "max_m",  + normal: "mean_m", "sd_m"; lognormal: "median_m", "sigma_ln"}
//                             | {"sieve_fractions": [{"lower_m", "upper_m", "mass_fraction"}, ...]}  (by mass)
//       "packing": {"type": "random", "z_min_m": 5e-4, "z_max_m": 0.04,  optional (default random);
//                   "min_gap_m": 5e-5, "max_attempts_per_particle": 100000}   z_max_m optional (= wall height)
//                | {"type": "csv", "path": "G1_packing.csv"}             relative to ParseOptions::base_dir
//                | {"type": "inline", "source": "G1_packing.csv",        what csv becomes in scene_to_json
//                   "columns": ["id","type","d_m","x_m","y_m","z_m"],    columns optional (must match)
//                   "particles": [[1, 3, 0.007, x, y, z], ...]}          type = 1-based class index
//                   (columns may add qw,qx,qy,qz,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s: all 16)
//                | {"type": "state", "path": "bed.state"}               a saved bed (solver/saved_state.h)
//                | {"type": "state", "source": "bed.state", "text": "..."}  what it becomes in scene_to_json
//     },
//     "material": {                                                       REQUIRED
//       "particle_particle": {"restitution": 0.5, "friction": 0.5,        REQUIRED; all keys optional except
//          "rolling_friction": 0, "tangential_stiffness_ratio": 0.2857,   exactly one of
//          "normal_stiffness_n_per_m": 1e4 | "collision_time_s": 1e-4},   normal_stiffness_n_per_m / collision_time_s
//       "particle_wall": {...same...},                                    REQUIRED
//       "clip_attractive_normal_force": false },                          optional
//     "deck": {"length_m", "width_m", "thickness_m", "inclination_deg",   optional, each key optional
//              "side_wall_height_m",
//              "surface": {"type": "punched_plate", "aperture_m", "bar_width_m",   (aperture, bar width
//                          "hole": "square"|"round"|"slotted", "slot_length_m"}     required; hole optional;
//                       | {"type": "woven_wire", "aperture_m", "wire_diameter_m"}}, slot only if slotted)
//     "motion": {"type": "linear", "frequency_hz", "amplitude_m", "stroke_angle_deg"}   optional; type
//             | {"type": "circular", "frequency_hz", "radius_m"}                        required, others
//             | {"type": "elliptical", "frequency_hz", "major_amplitude_m",             default to
//                "minor_amplitude_m", "angle_deg"},                                     scene.h values
//     "run": {"settle_time_s", "simulated_time_s", "output_interval_s",   optional, each key optional
//             "time_step": {"dt_s": 6.76e-6} | {"fraction_of_contact_time": 0.05},
//             "allow_unsafe_time_step": false, "seed": 1, "neighbor_skin_m", "deletion_depth_m",
//             "integrator": "velocity_verlet" | "forward_euler" | ... (solver/integrate/integrator.h),
//             "threads": 1  (1..1024; threads of the run, docs/threading.md; omitted when 1),
//             "resolution": "fixed" | "auto" | {"mode": "auto", "tolerance_max_abs_delta_r": 0.02,
//                           "study": "sweep name", "pilot_seeds": 3, "pilot_time_s": 0.5}},
//                           (jobs/analysis/auto_resolution.h; integrator and resolution omitted when default)
//     "output": {"sieve_intervals_m": [0.002, 0.003, ...]},              optional: residuals per interval too
//     "gravity_m_s2": 9.81 }                                              optional, >= 0
// Defaults are the member initialisers of solver/scene.h. Unknown keys are errors.
//
// Contract: parse_scene reports every structural problem at once (ProblemsError, each with the JSON
// Pointer of the offending field); only when there are none it runs solver::validate and reports its
// problems the same way. scene_to_json writes the fully defaulted document (optional values only when
// set) such that parse_scene(scene_to_json(s)) == s field by field, and an imported packing is written
// inline so the document never depends on a file.
#pragma once

#include <filesystem>
#include <string_view>

#include <nlohmann/json.hpp>

#include "jobs/io/problem.h"
#include "solver/scene.h"

namespace sievebench::jobs {

// Upper bound on the particles of one scene: beyond it a scene is taken to be a typo (a run of that
// size would take days on the target machine).
inline constexpr long long kMaxParticles = 2'000'000;

struct ParseOptions {
  // Directory that relative CSV packing paths are resolved against (the scene file's directory);
  // empty = the current directory.
  std::filesystem::path base_dir;
  // Run solver::validate after the structural checks pass.
  bool validate_physics = true;
};

solver::Scene parse_scene(const nlohmann::json& document, const ParseOptions& options = {});

// As parse_scene, from JSON text; syntax errors and duplicate keys are problems too (jobs/io/json_text.h).
solver::Scene parse_scene_text(std::string_view text, const ParseOptions& options = {});

nlohmann::json scene_to_json(const solver::Scene& scene);

// scene_to_json(parse_scene(document, options)): the form whose canonical_dump is hashed into the
// case key, identical for every spelling of the same scene.
nlohmann::json canonical_scene(const nlohmann::json& document, const ParseOptions& options = {});

// True for the problem parse_scene reports for a key that the layout does not have at that place.
bool is_unknown_key_problem(const Problem& problem);

// JSON Pointers of the scene fields that code outside this parser reads from stored scene documents
// (the fit stage's deck geometry, jobs/analysis/fit_stage.h). The database view v_runs reads the same
// layout in SQL (db/migrations.cpp); tests/jobs/analysis/scene_layout_test.cpp feeds scene_to_json
// output of every surface, motion, shape and packing kind through both, so a renamed key fails there.
inline constexpr const char* kApertureMPointer = "/deck/surface/aperture_m";          // both surfaces
inline constexpr const char* kBarWidthMPointer = "/deck/surface/bar_width_m";         // punched_plate
inline constexpr const char* kWireDiameterMPointer = "/deck/surface/wire_diameter_m";  // woven_wire

}  // namespace sievebench::jobs
