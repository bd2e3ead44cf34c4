// solver::RunResult -> db::RunRecord: the plain-data mapping between the solver and the results DB.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "db/records.h"
#include "solver/result.h"

namespace sievebench::jobs {

// Provenance of one run that the solver does not know. case_key and seed are also taken from the
// job row by the db when the run row is written; they are repeated in diagnostics_json so that a
// run record is self-describing when exported on its own.
struct RunProvenance {
  std::string case_key;
  std::uint64_t seed = 0;
  std::string worker_id;
  // "dem" for solver::run; anything else names a test double (jobs/execution/fake_run.h) so that its rows can
  // never be mistaken for physics results.
  std::string solver = "dem";
};

// Keyword the runs table stores for a stop reason ("completed", "unstable", "stopped_by_hook").
std::string stop_reason_keyword(solver::StopReason reason);

// sievebench::kVersion, + "+<solver>" for a test double (RunProvenance::solver other than "dem").
std::string solver_version_text(std::string_view solver);

// Maps every field; solver_version = solver_version_text(provenance.solver),
// git_hash = sievebench::kGitHash, diagnostics_json =
// {"case_key", "seed", "solver", "worker_id", "n_passages", "n_samples"}. Throws
// std::invalid_argument if the result is inconsistent (no classes, a sample without one mass and
// count per class, a passage of an unknown class), exactly as db::validate_run_record would.
db::RunRecord to_run_record(const solver::RunResult& result, const RunProvenance& provenance);

// Failure texts shared by every backend, so the same case stores the same reason wherever it ran:
// "<cause> at t_s=<t>, particle <id>" for an unstable run, and "<s> s" (4 significant digits).
std::string instability_message(const solver::RunResult& result);
std::string seconds_text(double seconds);

}  // namespace sievebench::jobs
