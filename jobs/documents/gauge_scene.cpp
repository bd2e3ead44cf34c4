#include "jobs/documents/gauge_scene.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "jobs/documents/gauge_scene_data.h"
#include "jobs/documents/scene_json.h"
#include "jobs/documents/packing_csv.h"

namespace sievebench::jobs {

namespace {

std::string_view embedded(std::string_view file) {
  for (int k = 0; k < gauge_data::kFileCount; ++k)
    if (gauge_data::kFiles[k].name == file) return gauge_data::kFiles[k].text;
  throw std::invalid_argument("no embedded gauge-scene file \"" + std::string(file) + "\"");
}

}  // namespace

const std::vector<std::string>& gauge_scene_names() {
  static const std::vector<std::string> names = {"g1", "g2", "g3"};
  return names;
}

nlohmann::json gauge_scene_json(std::string_view name) {
  bool known = false;
  for (const auto& n : gauge_scene_names()) known = known || n == name;
  if (!known) throw std::invalid_argument("unknown gauge scene \"" + std::string(name) + "\"");
  nlohmann::json doc = nlohmann::json::parse(embedded(std::string(name) + ".json"));
  // A CSV packing names a sibling file: write it inline, as scene_to_json does for an imported one
  // (rows [id, type, d_m, x_m, y_m, z_m], type 1-based).
  nlohmann::json& packing = doc["particles"]["packing"];
  if (packing.value("type", "") == "csv") {
    const std::string file = packing.at("path").get<std::string>();
    std::istringstream csv{std::string(embedded(file))};
    const solver::ImportedPacking imported = read_packing_csv(csv, file);
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& p : imported.particles)
      rows.push_back({p.id, p.size_class + 1, p.diameter_m, p.x_m, p.y_m, p.z_m});
    packing = {{"type", "inline"}, {"source", file}, {"particles", std::move(rows)}};
  }
  return doc;
}

solver::Scene gauge_scene(std::string_view name) { return parse_scene(gauge_scene_json(name)); }

const std::vector<BandPoint>& g1_reference_band() {
  static const std::vector<BandPoint> band = {
      {0.25, {0.755, 0.887, 1.0}, {0.731, 0.879, 1.0}, {0.787, 0.901, 1.0}},
      {0.5, {0.537, 0.762, 1.0}, {0.530, 0.752, 1.0}, {0.554, 0.770, 1.0}},
      {1.0, {0.253, 0.500, 1.0}, {0.237, 0.479, 1.0}, {0.280, 0.528, 1.0}},
      {1.5, {0.097, 0.287, 1.0}, {0.076, 0.262, 1.0}, {0.106, 0.330, 1.0}},
      {2.0, {0.029, 0.147, 1.0}, {0.021, 0.124, 1.0}, {0.038, 0.177, 1.0}},
      {3.0, {0.004, 0.051, 1.0}, {0.002, 0.032, 1.0}, {0.005, 0.075, 1.0}},
  };
  return band;
}

GaugeReport run_gauge(const solver::Scene& scene, const solver::RunHooks& hooks) {
  GaugeReport rep;
  rep.result = solver::run(scene, hooks);
  const auto& r = rep.result;
  const auto& d = r.diagnostics;
  rep.settle_wall_s = d.settle_wall_s;
  rep.settle_cpu_s = d.settle_cpu_s;
  rep.vibrate_wall_s = d.vibrate_wall_s;
  rep.vibrate_cpu_s = d.vibrate_cpu_s;
  rep.particle_steps_per_s = d.particle_steps_per_s;
  rep.particle_steps = d.particle_steps;
  rep.sphere_steps = d.sphere_steps;
  rep.sphere_steps_per_s = d.sphere_steps_per_s;
  rep.pair_steps = d.pair_steps;
  rep.mean_coordination = d.mean_coordination;
  rep.steps = d.steps;
  rep.neighbor_rebuilds = d.neighbor_rebuilds;
  rep.max_overlap_ratio = d.max_overlap_ratio;
  rep.stop_reason = r.stop_reason;
  for (const double t : {0.25, 0.5, 1.0, 1.5, 2.0, 3.0}) {
    if (r.samples.empty() || t > r.samples.back().t_s + 1e-9) break;
    const solver::ResidualSample* best = &r.samples.front();
    for (const auto& s : r.samples)
      if (std::abs(s.t_s - t) < std::abs(best->t_s - t)) best = &s;
    ResidualAt at;
    at.t_s = t;
    for (size_t k = 0; k < r.classes.size(); ++k)
      at.remaining.push_back(r.classes[k].initial_mass_kg > 0.0 ? best->mass_kg[k] / r.classes[k].initial_mass_kg
                                                                : 0.0);
    rep.residuals.push_back(at);
  }
  return rep;
}

}  // namespace sievebench::jobs
