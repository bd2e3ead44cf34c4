// `sievebench simulate SCENE.json [--out CSV] [--vtk DIR] [--db PATH] [--threads N]`: one DEM run without storing
// it. A scene with "run": {"resolution": "auto"} is resolved first (jobs/analysis/auto_resolution.h): from the
// stored study it names (in --db) or by a pilot study; the choice and why are printed.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/progress.h"
#include "cli/run_output.h"
#include "cli/scene_file.h"
#include "jobs/io/atomic_file.h"
#include "jobs/analysis/auto_resolution.h"
#include "solver/simulation.h"

namespace sievebench::cli {

Action setup_simulate(CLI::App& app) {
  struct Options {
    std::string scene;
    std::string out;
    std::string vtk;
    std::string db = "sievebench.db";
    bool quiet = false;
    int threads = 0;  // 0: the scene's /run/threads
  };
  auto o = std::make_shared<Options>();
  app.add_option("SCENE", o->scene, "scene JSON file (see `sievebench scene --example`)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", o->out, "write the residual curve (every output interval) as CSV (a file, FIFO or -)");
  app.add_option("--vtk", o->vtk, "write a VTK particle snapshot per output interval into DIR");
  app.add_flag("--quiet", o->quiet, "no progress line");
  app.add_option("--db", o->db, "database holding the study named by /run/resolution/study (read-only)")
      ->default_str("./sievebench.db");
  app.add_option("--threads", o->threads, "threads of the run, overriding /run/threads (same result for every count)")
      ->check(CLI::Range(1, solver::kMaxThreads));
  return [o]() {
    solver::Scene scene = load_scene_file(o->scene);
    if (o->threads > 0) scene.run.threads = o->threads;
    ProgressLine progress("simulate", !o->quiet && ProgressLine::is_terminal());
    solver::RunHooks hooks;
    hooks.on_progress = [&progress](const solver::Progress& p) {
      std::ostringstream detail;
      detail << (p.phase == solver::Phase::settle ? "settle" : "vibrate") << " t=" << p.t_s
             << " s, " << p.particles_in_simulation << " particles";
      progress.update(p.fraction, detail.str());
      return true;
    };
    std::vector<std::pair<double, std::string>> frames;
    if (!o->vtk.empty()) {
      std::filesystem::create_directories(o->vtk);
      hooks.on_frame = [&o, &frames](const solver::Frame& frame) {
        std::ostringstream name;
        name << "frame_" << std::setw(6) << std::setfill('0') << frames.size() << ".vtk";
        write_vtk_frame(frame, std::filesystem::path(o->vtk) / name.str());
        frames.emplace_back(frame.t_s, name.str());
      };
    }
    if (scene.run.resolution) {
      const jobs::ResolutionChoice choice = jobs::resolve_auto(scene, o->db, solver::run, hooks);
      progress.finish();
      std::cout << choice.text();
      scene = choice.scene;
    }
    const solver::RunResult result = solver::run(scene, hooks);
    progress.finish();
    if (!frames.empty()) write_series_index(o->vtk, frames);
    if (!o->out.empty()) {
      jobs::write_file_atomic(o->out, [&result](std::ostream& csv) { write_residual_csv(result, csv); },
                              jobs::SpecialTargets::stream);
    }
    std::cout << "scene " << scene.name << " (seed " << scene.run.seed << ")\n";
    print_run_summary(result, std::cout);
    if (!o->out.empty()) std::cout << "residual curve written to " << o->out << "\n";
    if (!frames.empty()) std::cout << frames.size() << " VTK frames written to " << o->vtk << "\n";
    return result.stop_reason == solver::StopReason::completed ? kExitOk : kExitFailure;
  };
}

}  // namespace sievebench::cli
