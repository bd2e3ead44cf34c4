// `sievebench cancel [--sweep S] [JOB...]`: queued and running jobs -> cancelled. A running job's
// worker notices at its next heartbeat and stops without storing anything. Slurm tasks whose jobs
// are all cancelled get `scancel`ed (jobs/execution/slurm/slurm_jobs_view.h).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/execution/service.h"
#include "jobs/execution/slurm/slurm_jobs_view.h"

namespace sievebench::cli {

Action setup_cancel(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep;
    std::vector<std::int64_t> jobs;
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_option("--sweep", o->sweep, "all queued and running jobs of this sweep (name or id)");
  app.add_option("JOB", o->jobs, "job ids")->check(CLI::PositiveNumber);
  app.callback([o] {
    if (o->sweep.empty() && o->jobs.empty()) throw CLI::ValidationError("cancel", "give --sweep or job ids");
  });
  return [o]() {
    jobs::Service s = jobs::Service::open(o->db, jobs::DbAccess::existing);
    db::CancelFilter f;
    if (!o->sweep.empty()) f.sweep = s.resolve_sweep(o->sweep).id;
    for (auto id : o->jobs) f.ids.push_back(db::JobId{id});
    jobs::slurm::CommandSlurmClient client;
    const jobs::slurm::SlurmCancelReport rep = jobs::slurm::cancel_with_scancel(s, f, client);
    const std::int64_t n = rep.cancelled;
    std::cout << "cancel: " << n << (n == 1 ? " job" : " jobs") << " cancelled\n";
    for (const std::string& label : rep.scancelled) std::cout << "cancel: scancel " << label << "\n";
    if (!rep.problem.empty()) std::cerr << "cancel: scancel failed: " << rep.problem << "\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
