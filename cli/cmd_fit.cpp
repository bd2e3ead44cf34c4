// `sievebench fit [--db] [--sweep S] [--models a,b] [--refit]`: fits the stored runs (every run, or
// those of one sweep) that lack a fit row for one of their models (--models, else the sweep's
// fit_models, else all). A progress line with ETA on a terminal (--verbose: one line per run), then
// a summary; --refit recomputes and replaces every row.
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/progress.h"
#include "cli/table.h"
#include "jobs/analysis/fit_stage.h"

namespace sievebench::cli {

// CLI11 validator of a comma-separated model list element (unknown names are usage errors).
std::string validate_model_name(const std::string& name) {
  try {
    jobs::resolve_models({name});
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

Action setup_fit(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep;
    std::vector<std::string> models;
    bool refit = false, verbose = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_option("--sweep", o->sweep, "sweep name or id (default: every sweep)");
  app.add_option("--models", o->models, "comma-separated model keywords (default: the sweep's fit_models, else all)")
      ->delimiter(',')
      ->check(CLI::Validator(validate_model_name, "MODEL"));
  app.add_flag("--refit", o->refit, "recompute and replace existing fit rows");
  app.add_flag("--verbose", o->verbose, "one line per fitted run");
  app.add_flag("--quiet", o->quiet, "no progress line");
  return [o]() {
    jobs::FitStageOptions opt;
    opt.models = o->models;
    opt.refit = o->refit;
    int n_runs = 0, n_written = 0, n_usable = 0;
    ProgressLine progress("fit", !o->quiet && ProgressLine::is_terminal());
    jobs::fit_database(o->db, o->sweep, opt, [&](const jobs::RunFitReport& r) {
      ++n_runs;
      n_written += r.n_written;
      n_usable += r.n_usable;
      if (r.total > 0) {
        progress.update(static_cast<double>(r.position) / static_cast<double>(r.total),
                        std::to_string(r.position) + "/" + std::to_string(r.total) + " runs, " +
                            std::to_string(n_written) + " fits");
      }
      if (!o->verbose) return;
      progress.finish();
      std::ostringstream line;
      line.precision(3);
      line << "run " << r.run.value << ": " << r.n_written << " fits written (" << r.n_usable << " usable, "
           << r.n_written - r.n_usable << " failed), " << r.n_skipped << " already fitted, " << r.wall_time_s << " s";
      if (!r.note.empty()) line << "; " << r.note;
      std::cout << line.str() << std::endl;
    });
    progress.finish();
    std::cout << "fit: " << n_runs << " runs, " << n_written << " fit rows written, " << n_usable << " usable"
              << (n_runs == 0 ? " (every stored run already has its fits; --refit to recompute)" : "") << "\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
