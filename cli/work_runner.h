// `work` as a function (used by `work` and `demo`): N worker processes over the database until the
// queue is drained or a stop signal arrives, with a progress line on a terminal.
#pragma once

#include <cstdint>
#include <string>

namespace sievebench::cli {

struct WorkRequest {
  std::string db_path;
  int workers = 1;
  double lease_s = 60.0;
  std::int64_t max_jobs = 0;
  bool progress = true;  // draw the progress line (only on a terminal)
};

// Returns the exit code: 0 when the pool ended normally, 1 when interrupted or when workers died
// and work was left in the queue. Prints a summary line to stdout, crash reports to stderr.
int run_work(const WorkRequest& request);

}  // namespace sievebench::cli
