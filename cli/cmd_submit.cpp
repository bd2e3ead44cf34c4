// `sievebench submit SWEEP.json [--dry-run] [--as NAME] [--append]`: validate the whole sweep, then
// insert it with its jobs. Bad input, or a different spec under an existing sweep name: every
// problem with its JSON Pointer on stderr, exit 1, the database untouched (jobs/execution/submit.h).
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/submit_output.h"
#include "cli/table.h"
#include "jobs/io/clock.h"
#include "jobs/io/problem.h"
#include "jobs/execution/submit.h"

namespace sievebench::cli {

Action setup_submit(CLI::App& app) {
  struct Options {
    std::string sweep, db = "./sievebench.db";
    std::string as_name;
    jobs::SubmitOptions submit;
  };
  auto o = std::make_shared<Options>();
  app.add_option("SWEEP", o->sweep, "sweep JSON file (base scene, axes, seeds; see README)")
      ->required()
      ->check(CLI::ExistingFile);
  add_db_option(app, o->db);
  app.add_flag("--dry-run", o->submit.dry_run, "validate, count and list the jobs (axes, seed, case key); write nothing");
  CLI::Option* as = app.add_option("--as", o->as_name, "store the sweep under NAME (a new version of a changed sweep)");
  app.add_flag("--append", o->submit.append,
               "add the file's axis values and seeds to the existing sweep of that name (same base scene, axis "
               "paths and mode)");
  return [o, as]() {
    if (as->count() > 0) o->submit.as_name = o->as_name;
    try {
      const jobs::SubmitReport r = jobs::submit_sweep_file(o->sweep, o->db, o->submit, jobs::SystemClock{});
      print_submit_report(r, o->db, std::cout, std::cerr);
      return kExitOk;
    } catch (const jobs::ProblemsError& e) {
      print_problems(o->sweep, e, std::cerr);
      return kExitFailure;
    }
  };
}

}  // namespace sievebench::cli
