// Sweep definitions: a base scene, axes of values at JSON Pointers, seeds; expansion into jobs.
//
// Sweep document (unknown keys are errors):
//   { "name": "demo",                                   REQUIRED, non-empty
//     "base": {<scene>}  |  "base_file": "scene.json",  exactly one; base_file relative to base_dir
//     "axes": [ {"path": "/motion/frequency_hz",        optional (default []: the base scene only)
//                "values": [20, 25, 30]                 exactly one of values / linspace / logspace / range
//              | "linspace": {"start", "stop", "num"}   num points, both ends included
//              | "logspace": {"start_exp", "stop_exp", "num", "base": 10}   base^linspace(exponents)
//              | "range": {"start", "stop", "step"}},   start + i step, stop EXCLUDED (as Python);
//              ...],                                    integers if start and step are integers
//     "mode": "grid" | "zip",                           optional, default grid
//       | "lhs" | "sobol"                               designs: axes are ranges, "samples": N (jobs/documents/design.h)
//     "seeds": [1, 2, 3]  |  "replicates": 3,           optional, at most one; replicates n = seeds 1..n;
//                                                       default: the base scene's /run/seed
//     "priority": 0, "max_attempts": 3,                 optional (max_attempts >= 1)
//     "time_limit_s": 600,                              optional (absent: no wall-time limit)
//     "fit_models": ["first_order", ...] | "all",       optional, default "all"
//     "settle": "own" | "shared" }                      optional, default own (each job settles itself);
//                                                       shared: one settle per packing group, every job
//                                                       of the group starts from its bed
//                                                       (jobs/documents/settle_group.h, docs/shared-settle.md)
//
// Axis paths (RFC 6901) point into the FULLY DEFAULTED base scene (scene_to_json of the parsed base),
// so a key the user left at its default (e.g. /deck/inclination_deg) can be swept. A path may also
// name an optional key that is absent from that scene (e.g. /run/neighbor_skin_m,
// /particles/packing/z_max_m) if the scene layout accepts that key at that place. A CSV packing is
// read once when the sweep is parsed (it becomes inline), so /particles/packing/path cannot be swept.
// /run/seed is set by seeds/replicates, not by an axis. Axis values must have the JSON type of the
// base value they replace (numbers for numbers, ...). To sweep between variant alternatives (e.g.
// motion types), sweep the whole object (path "/motion", values are motion objects).
//
// Expansion order: grid = nested loops over the axes in document order, the last axis fastest
// (zip = the i-th value of every axis); for each point the seeds in order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/records.h"
#include "jobs/documents/settle_group.h"
#include "jobs/io/problem.h"

namespace sievebench::jobs {

enum class SweepMode { grid, zip };

struct SweepAxis {
  std::string path;                   // JSON Pointer into the scene
  std::vector<nlohmann::json> values;  // in sweep order, as given or generated
};

// Upper bound on the jobs of one sweep (points x seeds): beyond it a sweep is taken to be a typo.
// parse_sweep counts with overflow-checked arithmetic before anything is expanded and refuses a
// larger sweep with a problem at /axes (or /seeds, /replicates without axes).
inline constexpr std::size_t kMaxSweepJobs = 100'000;

struct SweepSpec {
  std::string name;
  nlohmann::json document;     // the sweep document as given (stored with the sweep)
  nlohmann::json base_scene;   // the fully defaulted base scene (scene_to_json form)
  std::vector<SweepAxis> axes;
  SweepMode mode = SweepMode::grid;
  std::vector<std::uint64_t> seeds;
  int priority = 0;
  int max_attempts = 3;
  std::optional<double> time_limit_s;
  std::vector<std::string> fit_models;  // explicit model keywords ("all" resolved)
  SettleMode settle = SettleMode::own;
};

struct JobSpec {
  std::string scene_json;   // canonical_dump of the canonical scene, /run/seed = seed
  nlohmann::json axes;      // {"<axis path>": value, ...} of this job (object; {} without axes)
  std::uint64_t seed = 0;
  std::string case_key;     // case_key(canonical scene, seed)
  std::vector<std::string> warnings;  // solver::sanity_warnings of the scene, "<pointer>: <message>"
  // "settle": "shared": settle_group_key of the scene (jobs/documents/settle_group.h) and the peak
  // deck speed of its motion (which member settles for the group); empty / 0 otherwise.
  std::string settle_group;
  double peak_deck_speed_m_s = 0.0;
};

// Reads and checks a sweep document; `base_dir` resolves base_file and CSV packings. Throws
// ProblemsError with every problem, pointers into the sweep document (a problem inside base_file
// has the file in its context and a pointer into that file).
SweepSpec parse_sweep(const nlohmann::json& document, const std::filesystem::path& base_dir);

// Every job of the sweep, in the documented order. Each expanded scene is parsed and validated
// (solver::validate included); problems are collected over all cases and thrown together as
// ProblemsError, each with context "case <i> <axes>" and the pointer into that case's scene.
// Two cases with the same scene and seed are a problem too. With "settle": "shared", a scene that
// cannot share its settle (shared_settle_problems) is a problem of its case.
std::vector<JobSpec> expand(const SweepSpec& sweep);

// Number of grid/zip points (without seeds); std::overflow_error if it does not fit in size_t
// (never for a sweep returned by parse_sweep).
std::size_t point_count(const SweepSpec& sweep);

// points x seeds, or nullopt when that does not fit in size_t (checked multiplication).
std::optional<std::size_t> job_count(const SweepSpec& sweep);

// "grid", "zip": the document keyword of a mode.
std::string_view keyword_of(SweepMode mode);

// The resolved sweep document: a valid sweep document that pins everything the sweep's jobs depend
// on, independent of files and defaults: {"name", "base": <canonical base scene, CSV packing
// inline>, "axes": [{"path", "values": [...]}] (generated values written out), "mode", "seeds":
// [...], "priority", "max_attempts", "time_limit_s" (when set), "fit_models": [...], "settle" (when
// shared)}.
// parse_sweep(resolved_document(s)) gives s again (same jobs, same resolved document).
nlohmann::json resolved_document(const SweepSpec& sweep);

// The queue's records for a parsed sweep and its jobs. The sweep row stores
// canonical_dump(resolved_document(sweep)) as spec_json and its SHA-256 as spec_sha: the identity
// of the sweep behind its name (jobs/execution/submit.h).
db::SweepSpec to_sweep_record(const SweepSpec& sweep);
db::NewJob to_new_job(const JobSpec& job);
// One settle per packing group of `jobs` ("settle": "shared"), in order of first appearance; each
// runs the scene of the group's member with the lowest peak deck speed (the first of equals).
std::vector<db::NewSettle> settle_records(const std::vector<JobSpec>& jobs);

}  // namespace sievebench::jobs
