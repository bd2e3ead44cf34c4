// gauge_bench g1|g2|g3|SCENE.json [threads] [simulated_time_s]: one run of a gauge scene (embedded
// data, jobs/documents/gauge_scene.h) or of a scene file on `threads` threads; prints one line of the
// figures BENCHMARKS.md records (the numbers of `sievebench bench SCENE --json`), for scripts that
// alternate builds or scale scenes (bench/scaling/scaling.sh).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "jobs/documents/gauge_scene.h"
#include "jobs/documents/scene_json.h"

int main(int argc, char** argv) {
  using namespace sievebench;
  if (argc < 2) {
    std::fprintf(stderr, "usage: gauge_bench g1|g2|g3|SCENE.json [threads] [simulated_time_s]\n");
    return 2;
  }
  const std::string name = argv[1];
  solver::Scene scene;
  if (name.size() > 5 && name.ends_with(".json")) {
    std::ifstream in(name);
    std::stringstream text;
    text << in.rdbuf();
    jobs::ParseOptions o;
    o.base_dir = std::filesystem::path(name).parent_path();
    scene = jobs::parse_scene_text(text.str(), o);
  } else {
    scene = jobs::gauge_scene(name);
  }
  if (argc > 2) scene.run.threads = std::atoi(argv[2]);
  if (argc > 3) scene.run.simulated_time_s = std::atof(argv[3]);
  const jobs::GaugeReport r = jobs::run_gauge(scene);
  int particles = 0;
  for (const auto& c : r.result.classes) particles += c.initial_count;
  std::printf("scene %s threads %d particles %d settle_wall_s %.3f settle_cpu_s %.3f vibrate_wall_s %.3f "
              "vibrate_cpu_s %.3f particle_steps %lld particle_steps_per_cpu_s %.4g particle_steps_per_wall_s %.4g "
              "rebuilds %lld pair_steps %lld mean_coordination %.4g",
              argv[1], scene.run.threads, particles,
              r.settle_wall_s, r.settle_cpu_s, r.vibrate_wall_s, r.vibrate_cpu_s,
              static_cast<long long>(r.particle_steps), r.particle_steps_per_s,
              r.vibrate_wall_s > 0 ? static_cast<double>(r.particle_steps) / r.vibrate_wall_s : 0.0,
              static_cast<long long>(r.neighbor_rebuilds), static_cast<long long>(r.pair_steps),
              r.mean_coordination);
  for (const auto& at : r.residuals) {
    std::printf(" R(%g)", at.t_s);
    for (const double f : at.remaining) std::printf(" %.17g", f);
  }
  std::printf("\n");
  return r.stop_reason == solver::StopReason::completed ? 0 : 1;
}
