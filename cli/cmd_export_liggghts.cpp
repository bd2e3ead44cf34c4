// `sievebench export-liggghts SCENE.json DIR [--skin-m S] [--round-segments N] [--wire-segments N]`:
// writes the scene as a LIGGGHTS-PUBLIC 3.8 case (jobs/documents/liggghts_export.h) into DIR; run it with
// `cd DIR && liggghts -in in.sievebench`.
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli/command.h"
#include "cli/scene_file.h"
#include "jobs/documents/liggghts_export.h"

namespace sievebench::cli {

Action setup_export_liggghts(CLI::App& app) {
  struct Options {
    std::string scene, dir;
    double skin_m = 0.0;
    jobs::LiggghtsExportOptions exp;
  };
  auto o = std::make_shared<Options>();
  app.add_option("SCENE", o->scene, "scene JSON file")->required()->check(CLI::ExistingFile);
  app.add_option("DIR", o->dir, "output directory (created; files of the same name are overwritten)")->required();
  app.add_option("--skin-m", o->skin_m, "LIGGGHTS neighbour skin [m] (default: the scene's, else 0.25 d_min)")
      ->check(CLI::PositiveNumber);
  app.add_option("--round-segments", o->exp.round_hole_segments, "polygon sides per round hole (multiple of 4)")
      ->capture_default_str();
  app.add_option("--wire-segments", o->exp.wire_segments, "polygon sides per wire (multiple of 4)")
      ->capture_default_str();
  return [o]() {
    const solver::Scene scene = load_scene_file(o->scene);
    if (o->skin_m > 0.0) o->exp.neighbor_skin_m = o->skin_m;
    const jobs::LiggghtsExport e = jobs::export_liggghts(scene, o->exp);
    jobs::write_liggghts_export(e, o->dir);
    std::cout << "LIGGGHTS case of scene " << scene.name << " written to " << o->dir << ":";
    for (const auto& f : e.files) std::cout << ' ' << f.name;
    std::cout << "\nrun: cd " << o->dir << " && liggghts -in in.sievebench   (writes residual_liggghts.csv)\n";
    for (const auto& n : e.notes) std::cout << "note: " << n << "\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
