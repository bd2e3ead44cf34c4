// `sievebench submit`: sweep file -> parse_sweep -> expand -> db::insert_sweep.
//
// Contract: the whole sweep (document, every expanded scene) is validated before the database is
// opened for writing; with any problem, ProblemsError carries all of them (JSON Pointers) and the
// database file is not touched (not even created). A valid submit inserts the sweep and all its
// jobs in one transaction. dry_run opens an existing database read-only (never creates one) and
// reports what a submit would do, conflicts included.
//
// Identity: a sweep name pins one spec, the resolved document of jobs/documents/sweep_spec.h (base scene
// fully defaulted, axis values, seeds, mode, priority, max_attempts, time_limit_s, fit_models).
// Submitting a name that exists:
//   * same resolved spec: idempotent, only missing jobs are added (normally none);
//   * a different spec: ProblemsError, one problem at /name saying so, then one per difference at
//     its pointer into the resolved document (/base/motion/frequency_hz, /axes/0/values, /seeds,
//     /priority, ...), nothing written;
//   * `as_name` (--as NAME): the sweep is stored under NAME instead (the same rules apply to NAME);
//   * `append` (--append): allowed when the base scene, the axis paths and the mode are the same.
//     The stored sweep grows: each axis gets the given values it lacks (zip: the given points it
//     lacks), the seeds likewise; the new jobs are those of the grown sweep; the stored spec becomes
//     the grown one. Differences in priority, max_attempts, time_limit_s and fit_models are not
//     applied (the stored values stay) and are listed in SubmitReport::ignored.
// A sweep stored by an older version whose base came from base_file has no recorded base scene: it
// can only be resubmitted unchanged (same document, every job present) or under --as.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/records.h"
#include "jobs/io/clock.h"

namespace sievebench::jobs {

struct SubmitOptions {
  bool dry_run = false;
  std::optional<std::string> as_name;  // store under this name instead of the document's "name"
  bool append = false;                 // grow an existing sweep of that name (see above)
};

// One job of the submitted (grown) sweep, in expansion order.
struct SubmitCase {
  nlohmann::json axes;  // {"<axis path>": value, ...}
  std::uint64_t seed = 0;
  std::string case_key;
  bool present = false;  // already in the sweep (not inserted)
};

struct SubmitReport {
  std::string sweep_name;
  std::optional<db::SweepId> sweep_id;  // absent on a dry run against a database without that sweep
  bool dry_run = false;
  bool sweep_created = false;           // the sweep row is new (dry run: would be new)
  bool appended = false;                // --append grew the stored spec (dry run: would grow it)
  std::int64_t n_jobs = 0;              // jobs of the (grown) sweep
  std::int64_t n_new = 0;               // inserted (dry run: would be inserted)
  std::int64_t n_existing = 0;          // already present in the sweep
  std::size_t n_points = 0;             // grid/zip points (without seeds)
  std::string spec_sha;                 // SHA-256 of the stored resolved spec
  // --append: "<pointer>: stored <v>, given <w>" for each difference that was not applied.
  std::vector<std::string> ignored;
  std::vector<SubmitCase> cases;       // every job of the sweep (dry run: of what a submit would hold)
  // Sanity warnings of the points' scenes (solver::sanity_warnings), one per point and warning:
  // "<axes JSON>: <pointer>: <message>".
  std::vector<std::string> warnings;
};

// `base_dir` resolves base_file and CSV packing paths of the sweep.
SubmitReport submit_sweep(const nlohmann::json& document, const std::filesystem::path& base_dir,
                          const std::string& db_path, const SubmitOptions& options, const Clock& clock);
SubmitReport submit_sweep(const nlohmann::json& document, const std::filesystem::path& base_dir,
                          const std::string& db_path, bool dry_run, const Clock& clock);

// Reads the file strictly (syntax errors and duplicate keys are problems), then submit_sweep with
// base_dir = the file's directory. jobs::InputFileError (a std::runtime_error) if the file cannot
// be read (jobs/io/input_file.h: regular files of at most kMaxJsonInputBytes only).
SubmitReport submit_sweep_file(const std::filesystem::path& sweep_file, const std::string& db_path,
                               const SubmitOptions& options, const Clock& clock);
SubmitReport submit_sweep_file(const std::filesystem::path& sweep_file, const std::string& db_path, bool dry_run,
                               const Clock& clock);

// Pointers (into the resolved documents) at which `stored` and `given` differ: recursive over
// objects and equal-length arrays, by canonical value (2500 == 2500.0). At most `limit` pointers.
std::vector<std::string> json_differences(const nlohmann::json& stored, const nlohmann::json& given,
                                          std::size_t limit = 1000);

}  // namespace sievebench::jobs
