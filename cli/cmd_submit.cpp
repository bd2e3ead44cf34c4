// `sievebench submit SWEEP.json [--dry-run]`: validate the whole sweep, then insert it with its jobs.
// Bad input: every problem with its JSON Pointer on stderr, exit 1, the database untouched.
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/submit_output.h"
#include "cli/table.h"
#include "jobs/clock.h"
#include "jobs/problem.h"
#include "jobs/submit.h"

namespace sievebench::cli {

Action setup_submit(CLI::App& app) {
  struct Options {
    std::string sweep, db = "./sievebench.db";
    bool dry_run = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("SWEEP", o->sweep, "sweep JSON file (base scene, axes, seeds; see README)")
      ->required()
      ->check(CLI::ExistingFile);
  add_db_option(app, o->db);
  app.add_flag("--dry-run", o->dry_run, "validate and count the jobs; write nothing");
  return [o]() {
    try {
      const jobs::SubmitReport r = jobs::submit_sweep_file(o->sweep, o->db, o->dry_run, jobs::SystemClock{});
      print_submit_report(r, o->db, std::cout);
      return kExitOk;
    } catch (const jobs::ProblemsError& e) {
      print_problems(o->sweep, e, std::cerr);
      return kExitFailure;
    }
  };
}

}  // namespace sievebench::cli
