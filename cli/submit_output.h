// Printing of a submit's outcome (used by `submit` and `demo`).
#pragma once

#include <ostream>
#include <string>

#include "jobs/io/problem.h"
#include "jobs/execution/submit.h"

namespace sievebench::cli {

// "sweep 'demo' (id 1): 16 jobs, 16 new, 0 already present" (+ dry-run wording); a dry run then
// lists every case (one row per job: case, each axis, seed, new/present, case_key). The scenes'
// sanity warnings go to `err` ("warning: <axes>: <pointer>: <message>").
void print_submit_report(const jobs::SubmitReport& report, const std::string& db_path, std::ostream& out,
                         std::ostream& err);

// "<file>: N problem(s)" then one line per problem: "  <context>: <pointer>: <message>".
void print_problems(const std::string& file, const jobs::ProblemsError& error, std::ostream& out);

}  // namespace sievebench::cli
