// `sievebench simulate SCENE.json [--out CSV] [--vtk DIR] [--db PATH] [--threads N] [--save-state FILE
// [--save-state-at-s T]]`: one DEM run without storing it. --save-state writes the bed
// (solver/saved_state.h) when settling ends, or after the vibrated step nearest T > 0; a scene
// continues from it with "packing": {"type": "state", "path": FILE}. A scene with "run": {"resolution": "auto"} is resolved first (jobs/analysis/auto_resolution.h): from the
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
#include "cli/vtk_output.h"
#include "cli/scene_file.h"
#include "jobs/io/atomic_file.h"
#include "jobs/analysis/auto_resolution.h"
#include "solver/saved_state.h"
#include "solver/simulation.h"

namespace sievebench::cli {

Action setup_simulate(CLI::App& app) {
  struct Options {
    std::string scene;
    std::string out;
    std::string vtk;
    std::string vtk_format = "vtp";
    std::string db = "sievebench.db";
    bool quiet = false;
    std::string save_state;
    double save_state_at_s = 0.0;
    int threads = 0;  // 0: the scene's /run/threads
  };
  auto o = std::make_shared<Options>();
  app.add_option("SCENE", o->scene, "scene JSON file (see `sievebench scene --example`)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", o->out, "write the residual curve (every output interval) as CSV (a file, FIFO or -)");
  app.add_option("--vtk", o->vtk,
                 "write ParaView files into DIR: per output interval the particles and the deck, a series file and "
                 "the passage events (cli/vtk_output.h)");
  app.add_option("--vtk-format", o->vtk_format,
                 "vtp: binary XML PolyData frame_*.vtp + deck_*.vtp + frames.pvd + passages.vtp; legacy: ASCII "
                 "frame_*.vtk (particles only) + frames.vtk.series")
      ->check(CLI::IsMember({"vtp", "legacy"}))
      ->default_str("vtp");
  app.add_flag("--quiet", o->quiet, "no progress line");
  app.add_option("--save-state", o->save_state,
                 "write the bed (every particle's state, format sievebench-state 2) to FILE when settling ends");
  app.add_option("--save-state-at-s", o->save_state_at_s,
                 "with --save-state: save after the vibrated step nearest T seconds instead (0 = when settling ends)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--db", o->db, "database holding the study named by /run/resolution/study (read-only)")
      ->default_str("./sievebench.db");
  app.add_option("--threads", o->threads, "threads of the run, overriding /run/threads (same result for every count)")
      ->check(CLI::Range(1, solver::kMaxThreads));
  return [o]() {
    solver::Scene scene = load_scene_file(o->scene);
    print_scene_warnings(scene, o->scene, std::cerr);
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
    std::vector<VtpFrameFiles> vtp_frames;
    PassageTracker passages;
    const bool legacy = o->vtk_format == "legacy";
    if (!o->vtk.empty()) {
      std::filesystem::create_directories(o->vtk);
      hooks.on_frame = [&o, &frames, &vtp_frames, &passages, &scene, legacy](const solver::Frame& frame) {
        if (!legacy) {
          vtp_frames.push_back(write_vtp_frame(o->vtk, static_cast<int>(frames.size()), scene.deck, scene.motion, frame));
          passages.observe(frame);
          frames.emplace_back(frame.t_s, vtp_frames.back().particles);
          return;
        }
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
    // After the resolution: its pilot runs must not write the state.
    bool state_written = false;
    if (!o->save_state.empty()) {
      hooks.save_state_at_s = o->save_state_at_s;
      hooks.on_state = [&o, &state_written](const solver::SavedState& state) {
        jobs::write_file_atomic(o->save_state, [&state](std::ostream& out) { solver::write_saved_state(state, out); });
        state_written = true;
      };
    }
    const solver::RunResult result = solver::run(scene, hooks);
    progress.finish();
    if (!frames.empty() && legacy) write_series_index(o->vtk, frames);
    if (!o->vtk.empty() && !legacy) {
      write_pvd(o->vtk, vtp_frames);
      jobs::write_file_atomic(std::filesystem::path(o->vtk) / "passages.vtp", passages.vtp(result.passages));
    }
    if (!o->out.empty()) {
      jobs::write_file_atomic(o->out, [&result](std::ostream& csv) { write_residual_csv(result, csv); },
                              jobs::SpecialTargets::stream);
    }
    std::cout << "scene " << scene.name << " (seed " << scene.run.seed << ")\n";
    print_run_summary(result, std::cout);
    if (!o->out.empty()) std::cout << "residual curve written to " << o->out << "\n";
    if (!frames.empty()) {
      std::cout << frames.size() << " VTK frames written to " << o->vtk
                << (legacy ? " (legacy ASCII, frames.vtk.series)\n" : " (frames.pvd; passage events in passages.vtp)\n");
    }
    if (state_written) std::cout << "state written to " << o->save_state << "\n";
    if (!o->save_state.empty() && !state_written) {
      std::cerr << "no state written: the run ended before t = " << o->save_state_at_s << " s\n";
      return kExitFailure;
    }
    return result.stop_reason == solver::StopReason::completed ? kExitOk : kExitFailure;
  };
}

}  // namespace sievebench::cli
