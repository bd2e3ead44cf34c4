// Slurm's side of `sievebench status` and `sievebench cancel`, through the queue Service (the
// attempts rows carry backend "slurm" and external_id "<array job id>_<task>").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "jobs/execution/service.h"
#include "jobs/execution/slurm/slurm_client.h"

namespace sievebench::jobs::slurm {

struct SlurmRunningTask {
  db::JobId job;
  std::string sweep;
  int attempt = 0;
  std::string slurm_job;   // "<array job id>_<task>"; empty while not yet submitted
  std::string state;       // squeue's state, e.g. "PENDING", "RUNNING"; "" when squeue no longer lists it
  std::string reason;      // squeue %r (e.g. "Resources"), empty if none
};

// Running jobs whose current attempt is a Slurm one, with the task states from one squeue call.
// `problem` gets why the states are missing (squeue not installed, cluster unreachable).
std::vector<SlurmRunningTask> slurm_running_tasks(Service& service, std::optional<db::SweepId> sweep,
                                                  SlurmClient& client, std::string& problem);

struct SlurmCancelReport {
  std::int64_t cancelled = 0;              // jobs cancelled in the queue
  std::vector<std::string> scancelled;     // Slurm tasks cancelled
  std::string problem;                     // scancel failure, if any (the queue change stands)
};

// Service::cancel, then scancel of every Slurm task all of whose open attempts were cancelled (a
// task that still runs other jobs is left running; their results are ingested, the cancelled
// job's result is discarded by the fence).
SlurmCancelReport cancel_with_scancel(Service& service, const db::CancelFilter& filter, SlurmClient& client);

}  // namespace sievebench::jobs::slurm
