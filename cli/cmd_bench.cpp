// `sievebench bench g1|g2|g3 [--threads N] [--json]`: the gauge-scene benchmark (BENCHMARKS.md). Runs
// the settle and the vibrated phase of a gauge scene (embedded data, jobs/documents/gauge_scene.h)
// with N threads and prints wall and CPU seconds for each, particle-steps/s, the work per
// particle-step (neighbour-list pairs tested, `pair_steps`, and the bed's mean coordination number,
// `mean_coordination`: what makes one scene's particle-step dearer than another's), and the remaining
// fraction per class at 0.25, 0.5, 1, 1.5, 2, 3 s (those within the run) next to G1's reference band.
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/run_output.h"
#include "jobs/documents/gauge_scene.h"
#include "sievebench/version.h"

namespace sievebench::cli {
namespace {

std::string time_key(double t_s) {
  std::ostringstream key;
  key << t_s;  // 0.25, 0.5, 1, 1.5, 2, 3
  return key.str();
}

nlohmann::json report_json(const std::string& scene_name, int threads, const jobs::GaugeReport& r) {
  nlohmann::json fractions = nlohmann::json::object();
  for (std::size_t k = 0; k < r.result.classes.size(); ++k) {
    nlohmann::json per_time = nlohmann::json::object();
    for (const auto& at : r.residuals) per_time[time_key(at.t_s)] = at.remaining[k];
    fractions[r.result.classes[k].name] = per_time;
  }
  return {{"scene", scene_name},
          {"git_hash", kGitHash},
          {"stop_reason", stop_reason_name(r.stop_reason)},
          {"settle_wall_s", r.settle_wall_s},
          {"settle_cpu_s", r.settle_cpu_s},
          {"vibrate_wall_s", r.vibrate_wall_s},
          {"vibrate_cpu_s", r.vibrate_cpu_s},
          {"particle_steps", r.particle_steps},
          {"particle_steps_per_s", r.particle_steps_per_s},
          {"sphere_steps", r.sphere_steps},
          {"sphere_steps_per_s", r.sphere_steps_per_s},
          {"pair_steps", r.pair_steps},
          {"mean_coordination", r.mean_coordination},
          {"steps", r.steps},
          {"threads", threads},
          {"dt_s", r.result.diagnostics.dt_s},
          {"neighbor_rebuilds", r.neighbor_rebuilds},
          {"max_overlap_ratio", r.max_overlap_ratio},
          {"remaining_fraction", fractions}};
}

void print_report(const std::string& scene_name, const jobs::GaugeReport& r, std::ostream& out) {
  out << "gauge scene " << scene_name << " (" << kGitHash << "), stop: "
      << stop_reason_name(r.stop_reason) << "\n"
      << std::fixed << std::setprecision(2) << "settle   wall " << r.settle_wall_s << " s, CPU "
      << r.settle_cpu_s << " s\nvibrate  wall " << r.vibrate_wall_s << " s, CPU "
      << r.vibrate_cpu_s << " s\n"
      << std::scientific << std::setprecision(3) << "particle-steps " << double(r.particle_steps)
      << ", " << r.particle_steps_per_s << " particle-steps/s (vibrated, per CPU second)\n"
      << std::fixed << std::setprecision(2) << "pairs tested per particle-step "
      << (r.particle_steps > 0 ? double(r.pair_steps) / double(r.particle_steps) : 0.0)
      << ", mean coordination number " << r.mean_coordination << "\n\n"
      << std::setprecision(3);
  const auto& band = jobs::g1_reference_band();
  out << std::setw(6) << "t_s";
  for (const auto& c : r.result.classes) out << std::setw(10) << c.name;
  if (scene_name == "g1") out << "   reference band (LIGGGHTS, docs/G1.md): fines | near";
  out << "\n";
  for (const auto& at : r.residuals) {
    out << std::setw(6) << at.t_s;
    for (double f : at.remaining) out << std::setw(10) << f;
    if (scene_name == "g1") {
      for (const auto& b : band) {
        if (b.t_s == at.t_s) {
          out << "   " << b.lo[0] << "-" << b.hi[0] << " | " << b.lo[1] << "-" << b.hi[1];
        }
      }
    }
    out << "\n";
  }
}

}  // namespace

Action setup_bench(CLI::App& app) {
  struct Options {
    std::string scene;
    bool json = false;
    int threads = 1;
  };
  auto o = std::make_shared<Options>();
  app.add_option("SCENE", o->scene,
                 "gauge scene: g1 (spheres), g2 (G1 with dumbbell fines, tetrahedral near-size) or g3 "
                 "(G1 on 16x the deck area with 16x the inventory, 20960 spheres, 0.5 s vibrated)")
      ->required()
      ->check(CLI::IsMember(jobs::gauge_scene_names()));
  app.add_option("--threads", o->threads, "threads of the run (results do not depend on it; docs/threading.md)")
      ->check(CLI::Range(1, solver::kMaxThreads));
  app.add_flag("--json", o->json, "print one JSON object (for scripts comparing runs)");
  return [o]() {
    solver::Scene scene = jobs::gauge_scene(o->scene);
    scene.run.threads = o->threads;
    const jobs::GaugeReport report = jobs::run_gauge(scene);
    if (o->json) {
      std::cout << report_json(o->scene, o->threads, report).dump(2) << "\n";
    } else {
      print_report(o->scene, report, std::cout);
    }
    return report.stop_reason == solver::StopReason::completed ? kExitOk : kExitFailure;
  };
}

}  // namespace sievebench::cli
