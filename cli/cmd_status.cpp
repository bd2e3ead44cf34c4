// `sievebench status [SWEEP]`: job counts per state, running jobs with progress, failed jobs with
// their reasons; for one sweep or for all. In the table format, running Slurm jobs are listed with
// their Slurm task id and squeue state.
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli/command.h"
#include "cli/status_output.h"
#include "cli/table.h"
#include "jobs/execution/service.h"
#include "jobs/execution/slurm/slurm_jobs_view.h"

namespace sievebench::cli {

Action setup_status(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep;
    Format format = Format::table;
  };
  auto o = std::make_shared<Options>();
  app.add_option("SWEEP", o->sweep, "sweep name or id (default: all sweeps)");
  add_db_option(app, o->db);
  add_format_option(app, o->format);
  return [o]() {
    jobs::Service s = jobs::Service::open(o->db, jobs::DbAccess::read_only);
    std::optional<db::SweepId> sweep;
    if (!o->sweep.empty()) sweep = s.resolve_sweep(o->sweep).id;
    print_status(s, sweep, o->format, std::cout);
    jobs::slurm::CommandSlurmClient client({{}, 10.0});  // squeue; status must not hang on a dead cluster
    std::string problem;
    const auto tasks = o->format == Format::table ? jobs::slurm::slurm_running_tasks(s, sweep, client, problem)
                                                  : std::vector<jobs::slurm::SlurmRunningTask>{};
    if (!tasks.empty()) {
      Table t{{"job", "sweep", "attempt", "slurm_job", "slurm_state", "slurm_reason"}, {}};
      for (const auto& r : tasks) {
        t.rows.push_back({r.job.value, r.sweep, static_cast<std::int64_t>(r.attempt), r.slurm_job, r.state, r.reason});
      }
      std::cout << "\nslurm:\n";
      print_table(t, o->format, std::cout);
      if (!problem.empty()) std::cout << "(no Slurm states: " << problem << ")\n";
    }
    return kExitOk;
  };
}

}  // namespace sievebench::cli
