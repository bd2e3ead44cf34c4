// `sievebench rerun [--failed] [--sweep S] [--reason R] [JOB...]`: re-queue finished jobs with a
// fresh attempt budget; their attempt history is kept and new attempts are numbered on.
// --failed or --reason select failed jobs only; otherwise failed, cancelled and done jobs match.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {

Action setup_rerun(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep, reason;
    bool failed = false;
    std::vector<std::int64_t> jobs;
    int attempts = 0;
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_flag("--failed", o->failed, "failed jobs only");
  app.add_option("--sweep", o->sweep, "jobs of this sweep (name or id)");
  std::vector<std::string> reasons;
  for (auto n : db::kFailureClassNames) reasons.emplace_back(n);
  app.add_option("--reason", o->reason, "failed jobs with this failure class")->check(CLI::IsMember(reasons));
  app.add_option("--attempts", o->attempts, "new attempt budget per job (default: the sweep's max_attempts)")
      ->check(CLI::PositiveNumber);
  app.add_option("JOB", o->jobs, "job ids")->check(CLI::PositiveNumber);
  app.callback([o] {
    if (!o->failed && o->sweep.empty() && o->reason.empty() && o->jobs.empty()) {
      throw CLI::ValidationError("rerun", "give --failed, --reason, --sweep or job ids");
    }
  });
  return [o]() {
    jobs::Service s = jobs::Service::open(o->db, jobs::DbAccess::existing);
    db::RequeueFilter f;
    if (o->failed || !o->reason.empty()) {
      f.states = {db::JobState::failed};
    } else {
      f.states = {db::JobState::failed, db::JobState::cancelled, db::JobState::done};
    }
    if (!o->sweep.empty()) f.sweep = s.resolve_sweep(o->sweep).id;
    if (!o->reason.empty()) f.failure_class = db::parse_failure_class(o->reason);
    for (auto id : o->jobs) f.ids.push_back(db::JobId{id});
    if (o->attempts > 0) f.attempts_budget = o->attempts;
    const std::int64_t n = s.requeue(f);
    std::cout << "rerun: " << n << (n == 1 ? " job" : " jobs") << " re-queued (run `sievebench work`)\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
