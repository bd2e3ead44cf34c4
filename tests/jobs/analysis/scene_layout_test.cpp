// The scene layout has one owner (jobs/documents/scene_json): everything else that reads stored scene
// documents, the database view v_runs (SQL json_extract paths, db/migrations.cpp) and the fit stage's
// deck geometry (jobs/analysis/fit_stage.h), is checked here against real scene_to_json output of
// every surface, hole, motion, shape and packing kind. A key renamed in scene_json makes a v_runs
// column NULL or the joint fit lose its deck geometry, and fails this test.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/report_queries.h"
#include "fitting/model_registry.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"
#include "tests/jobs/analysis/fit_test_data.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;
namespace sv = solver;

struct NamedScene {
  std::string label;
  sv::Scene scene;
};

sv::Scene example() { return parse_scene(example_scene_json()); }

// One scene per alternative of every variant the layout has (surface, hole, motion, shape, packing,
// class amount, time step), spread over a few scenes.
std::vector<NamedScene> scenes(const std::filesystem::path& dir) {
  std::vector<NamedScene> out;
  out.push_back({"example (square punched plate, linear motion, count classes)", example()});

  sv::Scene clumps = example();
  clumps.name = "clumps";
  clumps.particles.total_mass_kg = 0.01;
  const std::vector<sv::ShapeSpec> shapes{sv::RodShape{}, sv::DiscShape{}, sv::CuboidShape{},
                                          sv::TetrahedronShape{}, sv::DumbbellShape{},
                                          sv::UserClumpShape{{{0, 0, 0, 0.5}, {0.4, 0, 0, 0.4}}}};
  clumps.particles.classes.clear();
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    sv::SizeClass c;
    c.name = "c" + std::to_string(k);
    c.diameter_m = 0.003 + 0.0005 * static_cast<double>(k);
    c.mass_fraction = 1.0 / static_cast<double>(shapes.size());
    c.shape = shapes[k];
    clumps.particles.classes.push_back(c);
  }
  clumps.deck.surface = sv::PunchedPlate{0.006, 0.0015, sv::HoleShape::round, 0.0};
  clumps.motion = sv::CircularMotion{30.0, 0.0015};
  out.push_back({"clumps by mass fraction, round holes, circular motion", clumps});

  // A CSV packing as a user writes it: the scene names the file, scene_to_json writes it inline.
  {
    std::ofstream(dir / "bed.csv") << "id,type,d_m,x_m,y_m,z_m\n1,1,0.003,0,0,0.01\n2,2,0.0045,0.006,0,0.01\n"
                                      "3,3,0.007,-0.008,0,0.012\n";
    json doc = example_scene_json();
    doc["name"] = "csv";
    doc["particles"]["packing"] = {{"type", "csv"}, {"path", "bed.csv"}};
    for (auto& c : doc["particles"]["classes"]) c["count"] = 1;
    doc["deck"]["surface"] = {{"type", "punched_plate"}, {"aperture_m", 0.005}, {"bar_width_m", 0.001},
                              {"hole", "slotted"}, {"slot_length_m", 0.012}};
    doc["motion"] = {{"type", "elliptical"}, {"frequency_hz", 20}, {"major_amplitude_m", 0.003},
                     {"minor_amplitude_m", 0.001}, {"angle_deg", 30}};
    doc["run"]["time_step"] = {{"dt_s", 1e-5}};
    out.push_back({"CSV packing, slotted holes, elliptical motion", parse_scene(doc, {dir, true})});
  }

  sv::Scene woven = example();
  woven.name = "woven";
  woven.deck.surface = sv::WovenWire{0.005, 0.0008};
  woven.deck.inclination_rad = 10.0 * std::numbers::pi / 180.0;
  out.push_back({"woven wire, inclined deck", woven});
  return out;
}

enum class When { always, linear, circular, elliptical, punched_plate, woven_wire, mass_fraction };

// Every column of v_runs: where its value comes from (a JSON Pointer into the scene, per README
// "Database"), or that it comes from the run record. A column added to the view must be added here.
struct Column {
  When when;
  const char* pointer;  // nullptr: not a plain scene value
};
const std::map<std::string, Column>& columns() {
  static const std::map<std::string, Column> kColumns{
      {"scene_name", {When::always, "/name"}},
      {"gravity_m_s2", {When::always, "/gravity_m_s2"}},
      {"density_kg_m3", {When::always, "/particles/density_kg_m3"}},
      {"total_mass_kg", {When::mass_fraction, "/particles/total_mass_kg"}},
      {"pp_restitution", {When::always, "/material/particle_particle/restitution"}},
      {"pp_friction", {When::always, "/material/particle_particle/friction"}},
      {"pp_rolling_friction", {When::always, "/material/particle_particle/rolling_friction"}},
      {"pw_restitution", {When::always, "/material/particle_wall/restitution"}},
      {"pw_friction", {When::always, "/material/particle_wall/friction"}},
      {"pw_rolling_friction", {When::always, "/material/particle_wall/rolling_friction"}},
      {"deck_length_m", {When::always, "/deck/length_m"}},
      {"deck_width_m", {When::always, "/deck/width_m"}},
      {"deck_thickness_m", {When::always, "/deck/thickness_m"}},
      {"inclination_deg", {When::always, "/deck/inclination_deg"}},
      {"deck_surface", {When::always, "/deck/surface/type"}},
      {"aperture_m", {When::always, kApertureMPointer}},
      {"bar_width_m", {When::punched_plate, kBarWidthMPointer}},
      {"hole", {When::punched_plate, "/deck/surface/hole"}},
      {"wire_diameter_m", {When::woven_wire, kWireDiameterMPointer}},
      {"motion_type", {When::always, "/motion/type"}},
      {"frequency_hz", {When::always, "/motion/frequency_hz"}},
      {"amplitude_m", {When::linear, "/motion/amplitude_m"}},
      {"stroke_angle_deg", {When::linear, "/motion/stroke_angle_deg"}},
      {"radius_m", {When::circular, "/motion/radius_m"}},
      {"major_amplitude_m", {When::elliptical, "/motion/major_amplitude_m"}},
      {"minor_amplitude_m", {When::elliptical, "/motion/minor_amplitude_m"}},
      {"motion_angle_deg", {When::elliptical, "/motion/angle_deg"}},
      {"throw_number", {When::linear, nullptr}},
      {"settle_time_s", {When::always, "/run/settle_time_s"}},
      {"simulated_time_s", {When::always, "/run/simulated_time_s"}},
      {"output_interval_s", {When::always, "/run/output_interval_s"}},
      {"params_json", {When::always, nullptr}},
      {"axes_json", {When::always, nullptr}},
  };
  return kColumns;
}
// Columns from the runs, jobs and sweeps tables (not from the scene document).
const std::set<std::string> kRunColumns{
    "run_id", "job_id", "sweep_id", "sweep_name", "case_key", "seed", "attempt", "solver_version", "git_hash",
    "stop_reason", "n_classes", "n_particles", "wall_time_s", "cpu_time_s", "settle_wall_s", "vibrate_wall_s",
    "n_steps", "dt_s", "particle_steps_per_s", "min_contact_time_s", "max_overlap_ratio", "pass_plane_z_m",
    "instability_cause", "created_at"};

bool applies(When when, const sv::Scene& s) {
  const bool mass = s.particles.total_mass_kg.has_value();
  switch (when) {
    case When::always: return true;
    case When::linear: return std::holds_alternative<sv::LinearMotion>(s.motion);
    case When::circular: return std::holds_alternative<sv::CircularMotion>(s.motion);
    case When::elliptical: return std::holds_alternative<sv::EllipticalMotion>(s.motion);
    case When::punched_plate: return std::holds_alternative<sv::PunchedPlate>(s.deck.surface);
    case When::woven_wire: return std::holds_alternative<sv::WovenWire>(s.deck.surface);
    case When::mass_fraction: return mass;
  }
  return true;
}

bool is_null(const db::Value& v) { return std::holds_alternative<std::monostate>(v); }

// The SQL value equals the scene document's value (numbers exactly: json_extract returns the stored
// double; integral numbers come back as INTEGER).
void expect_same(const db::Value& got, const json& want, const std::string& what) {
  if (want.is_string()) {
    ASSERT_TRUE(std::holds_alternative<std::string>(got)) << what;
    EXPECT_EQ(std::get<std::string>(got), want.get<std::string>()) << what;
  } else if (want.is_number()) {
    const double g = std::holds_alternative<std::int64_t>(got) ? static_cast<double>(std::get<std::int64_t>(got))
                                                                : std::get<double>(got);
    EXPECT_EQ(g, want.get<double>()) << what;
  } else {
    ADD_FAILURE() << what << ": unexpected JSON type " << want.type_name();
  }
}

class SceneLayoutTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fitting::silence_logging();
    c_.emplace(db_.open_migrated());
  }
  db::Connection& c() { return *c_; }
  db::testing::TempDb db_;
  std::optional<db::Connection> c_;
};

TEST_F(SceneLayoutTest, EveryRunsViewColumnReadsRealSceneDocuments) {
  const auto list = scenes(db_.dir());
  std::vector<testing::StoredJob> jobs;
  for (const auto& [label, scene] : list) {
    jobs.push_back({scene_to_json(scene).dump(), "{}",
                    testing::synthetic_run({{"fines", 0.003, 0.02, [](double t) { return std::exp(-t); }}}, 2.0, 21,
                                           0.0, 1)});
  }
  const auto runs = testing::store_sweep(c(), "layout", R"(["first_order"])", jobs);
  db::Connection ro = db_.open(db::OpenMode::read_only);
  for (std::size_t i = 0; i < list.size(); ++i) {
    SCOPED_TRACE(list[i].label);
    const sv::Scene& scene = list[i].scene;
    const json doc = json::parse(jobs[i].params_json);
    const db::QueryResult r =
        db::query_read_only(ro, "SELECT * FROM v_runs WHERE run_id = " + std::to_string(runs[i].value));
    ASSERT_EQ(r.rows.size(), 1u);
    int checked = 0;
    for (std::size_t k = 0; k < r.columns.size(); ++k) {
      const std::string& name = r.columns[k];
      const db::Value& v = r.rows[0][k];
      if (kRunColumns.count(name)) continue;
      const auto it = columns().find(name);
      ASSERT_NE(it, columns().end()) << "v_runs column '" << name << "' is not described in this test";
      const Column& col = it->second;
      if (!applies(col.when, scene)) {
        EXPECT_TRUE(is_null(v)) << name << " should be NULL for this scene";
        continue;
      }
      ASSERT_FALSE(is_null(v)) << name << " is NULL: v_runs reads a path scene_to_json does not write";
      ++checked;
      if (col.pointer != nullptr) expect_same(v, doc.at(json::json_pointer(col.pointer)), name);
    }
    EXPECT_GE(checked, 25);  // the always-present scene columns and the variant ones of this scene
    // throw_number = A (2 pi f)^2 sin(beta) / (g cos(alpha)) for linear motion (docs/screening-models.md §5.1).
    if (const auto* m = std::get_if<sv::LinearMotion>(&scene.motion)) {
      std::size_t k = 0;
      while (r.columns[k] != "throw_number") ++k;
      const double want = m->amplitude_m * std::pow(2 * std::numbers::pi * m->frequency_hz, 2) *
                          std::sin(m->stroke_angle_rad) / (scene.gravity_m_s2 * std::cos(scene.deck.inclination_rad));
      // Relative 1e-12: SQL evaluates the same formula in doubles from degrees (radians() and pi()).
      EXPECT_NEAR(std::get<double>(r.rows[0][k]), want, 1e-12 * want);
    }
  }
  // Every column the test describes exists in the view (a column dropped or renamed in SQL fails).
  const db::QueryResult all = db::query_read_only(ro, "SELECT * FROM v_runs LIMIT 1");
  const std::set<std::string> present(all.columns.begin(), all.columns.end());
  for (const auto& [name, col] : columns()) EXPECT_TRUE(present.count(name)) << name;
  for (const auto& name : kRunColumns) EXPECT_TRUE(present.count(name)) << name;
}

TEST_F(SceneLayoutTest, FitStageReadsTheDeckOfRealSceneDocuments) {
  const auto list = scenes(db_.dir());
  std::vector<testing::StoredJob> jobs;
  for (const auto& [label, scene] : list) {
    // Two classes below every aperture of the list, so that the joint model has two curves.
    jobs.push_back({scene_to_json(scene).dump(), "{}",
                    testing::synthetic_run({{"fines", 0.002, 0.02, [](double t) { return std::exp(-1.0 * t); }},
                                            {"near", 0.004, 0.03, [](double t) { return std::exp(-0.3 * t); }}},
                                           10.0, 101, 0.002, 3)});
  }
  const auto runs = testing::store_sweep(c(), "layout", R"(["gaudin_trials"])", jobs);
  for (std::size_t i = 0; i < list.size(); ++i) {
    SCOPED_TRACE(list[i].label);
    const auto geometry = deck_geometry_from_scene(jobs[i].params_json);
    ASSERT_TRUE(geometry.has_value());
    std::visit(
        [&](const auto& surface) {
          using T = std::decay_t<decltype(surface)>;
          EXPECT_EQ(geometry->aperture_m, surface.aperture_m);
          if constexpr (std::is_same_v<T, sv::PunchedPlate>) {
            EXPECT_EQ(geometry->wire_width_m, surface.bar_width_m);
          } else {
            EXPECT_EQ(geometry->wire_width_m, surface.wire_diameter_m);
          }
        },
        list[i].scene.deck.surface);
    fit_run(c(), runs[i]);
    db::FitFilter f;
    f.run_id = runs[i];
    f.model = "gaudin_trials";
    const auto fits = db::list_fits(c(), f);
    ASSERT_EQ(fits.size(), 1u);
    EXPECT_EQ(fits[0].scope, db::kScopeAllUndersize);
    // bad_input is what the joint fit reports without deck geometry ("needs FitTarget::deck").
    EXPECT_NE(fits[0].status, "bad_input") << fits[0].message;
    EXPECT_TRUE(json::parse(fits[0].extra_json).at("joint").get<bool>());
  }
}

}  // namespace
}  // namespace sievebench::jobs
