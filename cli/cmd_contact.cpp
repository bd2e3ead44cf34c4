// `sievebench contact SCENE --pair CLASS:CLASS|CLASS:wall --speed-m-s V [--angle-deg A]
// [--format table|csv|json]`: one binary collision (or sphere-wall impact) with the scene's own
// material, contact law, integrator and time step (solver/contact/impact.h); prints the realised
// restitution, contact time, maximum overlap and tangential restitution. V is the relative normal
// approach speed (against a wall: the sphere's normal speed), A the impact angle from the normal.
// JSON: {"restitution": ..., "contact_time_s": ..., "max_overlap_m": ..., "tangential_restitution": ...}
// (round-trip numbers; tangential_restitution null at A = 0, where there is no tangential motion).
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/scene_file.h"
#include "cli/table.h"
#include "solver/contact/impact.h"

namespace sievebench::cli {

Action setup_contact(CLI::App& app) {
  struct Options {
    std::string scene, pair;
    double speed_m_s = 0.0;
    double angle_deg = 0.0;
    Format format = Format::table;
  };
  auto o = std::make_shared<Options>();
  app.add_option("SCENE", o->scene, "scene JSON file (its material, law and time step are used)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--pair", o->pair, "CLASS:CLASS or CLASS:wall (the scene's class names)")->required();
  app.add_option("--speed-m-s", o->speed_m_s, "relative normal approach speed [m/s] (against a wall: the sphere's)")
      ->required()
      ->check(CLI::PositiveNumber);
  app.add_option("--angle-deg", o->angle_deg, "impact angle from the normal [deg], 0 <= A < 90")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 89.999999));
  add_format_option(app, o->format);
  return [o]() {
    const solver::Scene scene = load_scene_file(o->scene);
    solver::ImpactPair pair;
    try {
      pair = solver::parse_impact_pair(scene, o->pair);
    } catch (const std::invalid_argument& e) {
      std::cerr << "contact: --pair: " << e.what() << "\n";
      return kExitFailure;
    }
    const solver::ImpactOutcome r =
        solver::simulate_impact(scene, pair, o->speed_m_s, o->angle_deg * std::numbers::pi / 180.0);
    if (o->format == Format::json) {
      nlohmann::json j{{"restitution", r.restitution},
                       {"contact_time_s", r.contact_time_s},
                       {"max_overlap_m", r.max_overlap_m},
                       {"tangential_restitution", nullptr}};
      if (r.tangential_restitution) j["tangential_restitution"] = *r.tangential_restitution;
      std::cout << j.dump() << "\n";
      return kExitOk;
    }
    Table t;
    t.columns = {"restitution", "contact_time_s", "max_overlap_m", "tangential_restitution", "dt_s"};
    // No tangential restitution at A = 0: NaN -> an empty cell.
    const double et = r.tangential_restitution.value_or(std::numeric_limits<double>::quiet_NaN());
    if (o->format == Format::csv) {
      t.rows.push_back({number_cell(r.restitution), number_cell(r.contact_time_s), number_cell(r.max_overlap_m),
                        number_cell(et), number_cell(r.dt_s)});
    } else {
      // For people: 4 significant digits.
      t.rows.push_back({rounded_cell(r.restitution), rounded_cell(r.contact_time_s), rounded_cell(r.max_overlap_m),
                        rounded_cell(et), rounded_cell(r.dt_s)});
    }
    print_table(t, o->format, std::cout);
    return kExitOk;
  };
}

}  // namespace sievebench::cli
