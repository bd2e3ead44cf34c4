#include <glog/logging.h>

#include "fitting/model_registry.h"

namespace sievebench::fitting {

void silence_logging(const char* program_name) {
  static bool done = false;
  if (done) return;
  done = true;
  // Flags before InitGoogleLogging: no log files in /tmp, only FATAL reaches stderr (docs/fitting.md §1.4).
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_FATAL;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging(program_name);
}

}  // namespace sievebench::fitting
