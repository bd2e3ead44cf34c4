// Test double of solver::run for the service's integration tests and benchmarks: same signature,
// no physics. Selected in a worker process only by the environment variable kFakeSolverEnv (never
// by default); its run rows carry solver "fake" (solver_version "<version>+fake",
// diagnostics_json.solver = "fake") so they cannot be mistaken for DEM results.
//
// Behaviour (deterministic, from the scene alone): classes as in the scene (particle mass
// rho pi d^3 / 6, counts from `count`, `mass_fraction` or the imported packing); one sample every
// output interval over [0, simulated_time_s]; a class with d < aperture keeps the fraction
// exp(-k t), k = 5 (1 - d / aperture) 1/s, of its particles, a coarser class stays complete.
// on_progress is called at every sample (and every 5 ms while sleeping); returning false stops the
// run with StopReason::stopped_by_hook.
//
// Directives in the scene name (several may be combined, e.g. "case-7 fake:sleep=2 fake:unstable"):
//   fake:sleep=<s>   spend <s> seconds of wall time, spread over the samples
//   fake:work=<n>    spend n x 10^6 dependent floating-point iterations of CPU work (a CPU-bound
//                    job of fixed size, for throughput benchmarks), spread over the samples
//   fake:unstable    stop at half the simulated time with an Instability record
//   fake:throw       throw std::runtime_error("fake solver error")
//   fake:bad_alloc   throw std::bad_alloc
//   fake:abort       std::abort() (the worker process dies from SIGABRT)
#pragma once

#include <string_view>

#include "solver/simulation.h"

namespace sievebench::jobs {

inline constexpr std::string_view kFakeSolverEnv = "SIEVEBENCH_TEST_FAKE_SOLVER";

solver::RunResult fake_run(const solver::Scene& scene, const solver::RunHooks& hooks);

}  // namespace sievebench::jobs
