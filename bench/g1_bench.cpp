// g1_bench [simulated_time_s] [skin_m] [seed]: runs the G1 gauge scene once and prints the report
// (timings, particle-steps/s, residual fractions against the LIGGGHTS band). With a seed, the
// imported packing is replaced by G1's random sequential addition with that seed (another
// realisation of the same protocol).
#include <cstdio>
#include <cstdlib>

#include "jobs/documents/gauge_scene.h"

int main(int argc, char** argv) {
  using namespace sievebench;
  solver::Scene scene = jobs::gauge_scene("g1");
  if (argc > 1) scene.run.simulated_time_s = std::atof(argv[1]);
  if (argc > 2 && std::atof(argv[2]) > 0.0) scene.run.neighbor_skin_m = std::atof(argv[2]);
  if (argc > 3) {
    scene.run.seed = std::strtoull(argv[3], nullptr, 10);
    scene.particles.packing = solver::RandomPacking{0.5e-3, 0.04, 0.05e-3, 100000};
  }
  const jobs::GaugeReport rep = jobs::run_gauge(scene);
  std::printf("settle:  wall %.2f s  cpu %.2f s\n", rep.settle_wall_s, rep.settle_cpu_s);
  std::printf("vibrate: wall %.2f s  cpu %.2f s  (%.3g particle-steps, %.3g particle-steps/s)\n", rep.vibrate_wall_s,
              rep.vibrate_cpu_s, static_cast<double>(rep.particle_steps), rep.particle_steps_per_s);
  std::printf("steps %lld  rebuilds %lld  max overlap/d %.4f  stop %d\n", static_cast<long long>(rep.steps),
              static_cast<long long>(rep.neighbor_rebuilds), rep.max_overlap_ratio, static_cast<int>(rep.stop_reason));
  if (rep.result.instability)
    std::printf("instability at t=%g id %d: %s\n", rep.result.instability->t_s, rep.result.instability->particle_id,
                rep.result.instability->cause.c_str());
  std::printf("%6s %22s %22s %8s\n", "t_s", "fines [band]", "near [band]", "over");
  const auto& band = jobs::g1_reference_band();
  for (const auto& at : rep.residuals) {
    const jobs::BandPoint* b = nullptr;
    for (const auto& p : band)
      if (p.t_s == at.t_s) b = &p;
    std::printf("%6.2f %7.3f [%.3f-%.3f] %7.3f [%.3f-%.3f] %8.3f\n", at.t_s, at.remaining[0], b ? b->lo[0] : 0.0,
                b ? b->hi[0] : 0.0, at.remaining[1], b ? b->lo[1] : 0.0, b ? b->hi[1] : 0.0, at.remaining[2]);
  }
  return rep.stop_reason == solver::StopReason::completed ? 0 : 1;
}
