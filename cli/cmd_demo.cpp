// `sievebench demo`: the embedded default job. The built-in demo sweep (jobs::demo_sweep_json())
// end to end into ./sievebench.db: init, submit, work with one worker per core, status summary,
// fits of every run and the model benchmark (jobs::benchmark).
// Idempotent: a second run reuses the database; the resubmit adds nothing and work ends at once.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/status_output.h"
#include "cli/submit_output.h"
#include "cli/table.h"
#include "cli/work_runner.h"
#include "jobs/io/clock.h"
#include "jobs/documents/example_scene.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/analysis/ranking.h"
#include "jobs/execution/service.h"
#include "jobs/execution/submit.h"

namespace sievebench::cli {

Action setup_demo(CLI::App& app) {
  auto o = std::make_shared<WorkRequest>();
  o->db_path = "./sievebench.db";
  o->workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  add_db_option(app, o->db_path);
  app.add_option("-j,--jobs", o->workers, "worker processes (default: number of cores)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  return [o]() {
    std::cout << "demo: database " << o->db_path << "\n";
    { jobs::Service init = jobs::Service::open(o->db_path, jobs::DbAccess::create); }
    const jobs::SubmitReport r = jobs::submit_sweep(jobs::demo_sweep_json(), std::filesystem::current_path(),
                                                    o->db_path, false, jobs::SystemClock{});
    print_submit_report(r, o->db_path, std::cout, std::cerr);
    const int rc = run_work(*o);
    jobs::Service s = jobs::Service::open(o->db_path, jobs::DbAccess::read_only);
    std::cout << "\n";
    print_status(s, r.sweep_id, Format::table, std::cout);
    // Fitting stage: the workers fit each run after storing it; this catches runs stored without
    // fits (idempotent: nothing to do on a rerun), then prints the model ranking of the sweep.
    const std::string sweep = r.sweep_name;
    const auto fitted = jobs::fit_database(o->db_path, sweep, {});
    std::cout << "\nfit: " << fitted.size() << " runs fitted now (the others by their worker)\n";
    jobs::BenchmarkOptions bo;
    bo.breakdown = false;  // `sievebench rank` shows the breakdown by frequency and amplitude
    const jobs::BenchmarkReport report = jobs::benchmark_database(o->db_path, sweep, bo);
    if (!report.overall.models.empty()) {
      std::cout << "\nmodel benchmark (the full report with the breakdown: sievebench rank --sweep " << sweep << "):\n";
      print_benchmark(report, Format::table, std::cout);
    }
    return rc;
  };
}

}  // namespace sievebench::cli
