// g2_bench [simulated_time_s] [seed]: runs the G2 gauge scene (clumps) once and prints the report:
// timings, particle-steps/s and member-sphere-steps/s, class sizes, residual fractions.
#include <cstdio>
#include <cstdlib>

#include "jobs/documents/gauge_scene.h"

int main(int argc, char** argv) {
  using namespace sievebench;
  solver::Scene scene = jobs::gauge_scene("g2");
  if (argc > 1) scene.run.simulated_time_s = std::atof(argv[1]);
  if (argc > 2) scene.run.seed = std::strtoull(argv[2], nullptr, 10);
  const jobs::GaugeReport rep = jobs::run_gauge(scene);
  const auto& r = rep.result;
  for (const auto& c : r.classes)
    std::printf("class %-6s sieve %.4g mm  d_v %.4g mm  spheres/particle %d  m %.4g kg  n0 %d  M0 %.4g g\n",
                c.name.c_str(), c.sieve_diameter_m * 1e3, c.volume_equivalent_diameter_m * 1e3, c.member_spheres,
                c.particle_mass_kg, c.initial_count, c.initial_mass_kg * 1e3);
  std::printf("dt %.6g s  t_c,min %.6g s\n", r.diagnostics.dt_s, r.diagnostics.min_contact_time_s);
  std::printf("settle:  wall %.2f s  cpu %.2f s\n", rep.settle_wall_s, rep.settle_cpu_s);
  std::printf("vibrate: wall %.2f s  cpu %.2f s  (%.3g particle-steps, %.3g particle-steps/s; %.3g sphere-steps, "
              "%.3g sphere-steps/s)\n",
              rep.vibrate_wall_s, rep.vibrate_cpu_s, static_cast<double>(rep.particle_steps), rep.particle_steps_per_s,
              static_cast<double>(rep.sphere_steps), rep.sphere_steps_per_s);
  std::printf("steps %lld  rebuilds %lld  max overlap/d %.4f  stop %d\n", static_cast<long long>(rep.steps),
              static_cast<long long>(rep.neighbor_rebuilds), rep.max_overlap_ratio, static_cast<int>(rep.stop_reason));
  if (r.instability)
    std::printf("instability at t=%g id %d: %s\n", r.instability->t_s, r.instability->particle_id,
                r.instability->cause.c_str());
  std::printf("%6s %8s %8s %8s\n", "t_s", "fines", "near", "over");
  for (const auto& at : rep.residuals)
    std::printf("%6.2f %8.3f %8.3f %8.3f\n", at.t_s, at.remaining[0], at.remaining[1], at.remaining[2]);
  return rep.stop_reason == solver::StopReason::completed ? 0 : 1;
}
