#include "solver/time_step.h"

#include <algorithm>
#include <cmath>

namespace sievebench::solver {

double resolve_time_step(const RunControl& run, double min_contact_time_s) {
  if (const auto* fixed = std::get_if<FixedTimeStep>(&run.time_step)) return fixed->dt_s;
  const double target = std::get<ContactTimeFraction>(run.time_step).fraction * min_contact_time_s;
  if (!(run.output_interval_s > 0.0) || !(target > 0.0)) return target;
  const double n = std::ceil(run.output_interval_s / target * (1.0 - 1e-12));
  return run.output_interval_s / std::max(1.0, n);
}

std::int64_t steps_for(double duration_s, double dt_s, std::int64_t minimum) {
  return std::max<std::int64_t>(minimum, static_cast<std::int64_t>(std::llround(duration_s / dt_s)));
}

}  // namespace sievebench::solver
