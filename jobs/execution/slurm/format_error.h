// Error for a malformed manifest / result / done-marker document: names the offending field. It is
// the error of a strict read (jobs/io/problem.h, jobs/io/json_reader.h).
#pragma once

#include "jobs/io/problem.h"

namespace sievebench::jobs::slurm {

using jobs::FormatError;

}  // namespace sievebench::jobs::slurm
