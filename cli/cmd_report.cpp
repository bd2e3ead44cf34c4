// `sievebench report [--sweep S] [--db F] --out DIR`: one self-contained HTML page DIR/report.html
// (inline SVG charts, no network, no scripts; jobs/charts/report.h) with the sweep(s), their scene,
// job status and failures, the model benchmark and rankings, parameter trends, the study charts,
// every run's residual chart with its fits, and provenance. Chart data and scripts in DIR/charts/.
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/charts/report.h"
#include "sievebench/version.h"

namespace sievebench::cli {

Action setup_report(CLI::App& app) {
  auto o = std::make_shared<jobs::ReportOptions>();
  auto out = std::make_shared<std::string>();
  o->db_path = "./sievebench.db";
  add_db_option(app, o->db_path);
  app.add_option("--sweep", o->sweep, "sweep name or id (default: every sweep of the database)");
  app.add_option("--out", *out, "output directory (created if missing): report.html and charts/")->required();
  app.add_option("--max-runs", o->max_runs, "residual charts per sweep (the job table lists every job)")
      ->check(CLI::Range(0, 100000))
      ->default_str("60");
  return [o, out]() {
    o->out_dir = *out;
    o->gnuplot = jobs::find_gnuplot();
    o->version = kVersion;
    o->git_hash = kGitHash;
    const jobs::ReportResult r = jobs::write_report(*o);
    for (const auto& n : r.notes) std::cerr << "sievebench report: note: " << n << "\n";
    std::cout << "wrote " << r.page.string() << " (" << r.n_charts << " charts)\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
