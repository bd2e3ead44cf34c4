#include "jobs/documents/scene_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "jobs/io/canonical.h"
#include "jobs/documents/example_scene.h"
#include "solver/integrate/integrator.h"

namespace sievebench::solver {
void PrintTo(const Scene& scene, std::ostream* os) { *os << jobs::scene_to_json(scene).dump(); }
}  // namespace sievebench::solver

namespace sievebench::jobs {
namespace {

using nlohmann::json;
using solver::Scene;

std::vector<Problem> problems_of(const json& doc, const ParseOptions& options = {}) {
  try {
    parse_scene(doc, options);
  } catch (const ProblemsError& e) {
    return e.problems();
  }
  return {};
}

std::string pointers_of(const std::vector<Problem>& problems) {
  std::string out;
  for (const Problem& p : problems) {
    out += '[';
    out += format_problem(p);
    out += "] ";
  }
  return out;
}

// A valid scene with non-default values in every field the variants below do not replace.
Scene rich_scene() {
  Scene s;
  s.name = "rich";
  s.particles.density_kg_m3 = 2650.0;
  s.particles.classes = {{"fines", 0.003, 200, std::nullopt, solver::SphereShape{}, std::nullopt},
                         {"over", 0.0071, 20, std::nullopt, solver::SphereShape{}, std::nullopt}};
  s.particles.packing = solver::RandomPacking{0.0007, 0.035, 0.0001, 5000};
  s.material.particle_particle = {0.45, 0.4, 0.1, solver::LinearSpringParams{12000.0, std::nullopt, 0.3}};
  s.material.particle_wall = {0.6, 0.35, 0.05, solver::LinearSpringParams{std::nullopt, 1.5e-4, 0.25}};
  s.material.clip_attractive_normal_force = true;
  s.deck.length_m = 0.07;
  s.deck.width_m = 0.05;
  s.deck.thickness_m = 0.0015;
  s.deck.inclination_rad = 10.0 * std::numbers::pi / 180.0;
  s.deck.side_wall_height_m = 0.045;
  s.deck.surface = solver::PunchedPlate{0.0055, 0.0012, solver::HoleShape::round, 0.0};
  s.motion = solver::LinearMotion{30.0, 0.0015, 40.0 * std::numbers::pi / 180.0};
  s.run.settle_time_s = 0.2;
  s.run.simulated_time_s = 1.5;
  s.run.output_interval_s = 0.02;
  s.run.time_step = solver::FixedTimeStep{5e-6};
  s.run.allow_unsafe_time_step = true;
  s.run.seed = 12345678901234ULL;
  s.run.neighbor_skin_m = 0.0004;
  s.run.deletion_depth_m = 0.03;
  s.gravity_m_s2 = 9.80665;
  return s;
}

// One mutation per variant alternative (and per optional/exclusive field choice), so that every row
// of every keyword table is dumped and parsed back.
struct Variant {
  const char* name;
  std::function<void(Scene&)> apply;
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> list{
      {"as_is", [](Scene&) {}},
      {"hole_square", [](Scene& s) { s.deck.surface = solver::PunchedPlate{0.005, 0.001, solver::HoleShape::square, 0.0}; }},
      {"hole_slotted", [](Scene& s) { s.deck.surface = solver::PunchedPlate{0.005, 0.001, solver::HoleShape::slotted, 0.012}; }},
      {"woven_wire", [](Scene& s) { s.deck.surface = solver::WovenWire{0.0045, 0.0008}; }},
      {"circular_motion", [](Scene& s) { s.motion = solver::CircularMotion{22.0, 0.0012}; }},
      {"elliptical_motion",
       [](Scene& s) { s.motion = solver::EllipticalMotion{18.0, 0.003, 0.001, 33.3 * std::numbers::pi / 180.0}; }},
      {"fraction_time_step", [](Scene& s) { s.run.time_step = solver::ContactTimeFraction{0.04}; }},
      {"default_z_max_no_skin",
       [](Scene& s) {
         std::get<solver::RandomPacking>(s.particles.packing).z_max_m.reset();
         s.run.neighbor_skin_m.reset();
       }},
      {"mass_fractions",
       [](Scene& s) {
         s.particles.total_mass_kg = 0.05;
         s.particles.classes[0].count.reset();
         s.particles.classes[0].mass_fraction = 0.6;
         s.particles.classes[1].count.reset();
         s.particles.classes[1].mass_fraction = 0.4;
       }},
      {"imported_packing",
       [](Scene& s) {
         solver::ImportedPacking p;
         p.source = "bed.csv";
         p.particles = {{1, 0, 0.003, 0.01, -0.005, 0.004}, {2, 0, 0.003, -0.012, 0.007, 0.009},
                        {7, 1, 0.0071, 0.0, 0.0, 0.02}};
         s.particles.packing = p;
         s.particles.classes[0].count = 2;
         s.particles.classes[1].count = 1;
       }},
      {"negative_inclination", [](Scene& s) { s.deck.inclination_rad = -5.0 * std::numbers::pi / 180.0; }},
      {"shape_rod_and_user_clump",
       [](Scene& s) {
         s.particles.classes[0].shape = solver::RodShape{3.5, 4};
         s.particles.classes[1].shape = solver::UserClumpShape{{{0.0, 0.0, 0.0, 1.0}, {0.7, -0.1, 0.25, 0.6}}};
       }},
      {"shape_cuboid_and_disc",
       [](Scene& s) {
         s.particles.classes[0].shape = solver::CuboidShape{2, 3, 1, 0.8};
         s.particles.classes[1].shape = solver::DiscShape{4.0, 4};
       }},
      {"shape_tetrahedron_and_dumbbell",
       [](Scene& s) {
         s.particles.classes[0].shape = solver::TetrahedronShape{0.9};
         s.particles.classes[1].shape = solver::DumbbellShape{0.5};
       }},
  };
  return list;
}

class SceneRoundTrip : public testing::TestWithParam<std::size_t> {};

TEST_P(SceneRoundTrip, ParseOfDumpReproducesEveryField) {
  Scene s = rich_scene();
  variants()[GetParam()].apply(s);
  const json dumped = scene_to_json(s);
  Scene back;
  ASSERT_NO_THROW(back = parse_scene(dumped)) << pointers_of(problems_of(dumped));
  EXPECT_EQ(back, s) << dumped.dump();
  EXPECT_EQ(canonical_dump(scene_to_json(back)), canonical_dump(dumped));
}

INSTANTIATE_TEST_SUITE_P(EveryAlternative, SceneRoundTrip, testing::Range<std::size_t>(0, variants().size()),
                         [](const testing::TestParamInfo<std::size_t>& param_info) {
                           return std::string(variants()[param_info.param].name);
                         });

TEST(SceneJson, ExampleSceneRoundTripsAndIsIdempotent) {
  const Scene s = parse_scene(example_scene_json());
  const json once = scene_to_json(s);
  const Scene back = parse_scene(once);
  EXPECT_EQ(back, s);
  EXPECT_EQ(canonical_dump(scene_to_json(back)), canonical_dump(once));
}

TEST(SceneJson, DegreesBecomeRadiansAndDumpAsShortDecimals) {
  json doc = example_scene_json();
  doc["motion"]["stroke_angle_deg"] = 30;
  doc["deck"]["inclination_deg"] = 12.5;
  const Scene s = parse_scene(doc);
  // deg * (pi / 180) and the reference each round twice: equal within the 4 ulp of EXPECT_DOUBLE_EQ.
  EXPECT_DOUBLE_EQ(std::get<solver::LinearMotion>(s.motion).stroke_angle_rad, std::numbers::pi / 6.0);
  EXPECT_DOUBLE_EQ(s.deck.inclination_rad, 12.5 * std::numbers::pi / 180.0);
  const json out = scene_to_json(s);
  EXPECT_EQ(out["motion"]["stroke_angle_deg"].get<double>(), 30.0);
  EXPECT_EQ(out["deck"]["inclination_deg"].get<double>(), 12.5);
}

TEST(SceneJson, AnglesRoundTripExactlyThroughDegrees) {
  json doc = example_scene_json();
  for (int tenth = -1800; tenth <= 1800; tenth += 7) {
    doc["motion"]["stroke_angle_deg"] = tenth / 10.0;
    const Scene s = parse_scene(doc);
    const json out = scene_to_json(s);
    EXPECT_EQ(parse_scene(out), s) << tenth;
    EXPECT_EQ(out["motion"]["stroke_angle_deg"].get<double>(), tenth / 10.0) << tenth;
  }
  doc["deck"]["inclination_deg"] = -0.0;
  EXPECT_FALSE(std::signbit(scene_to_json(parse_scene(doc))["deck"]["inclination_deg"].get<double>()));
}

TEST(SceneJson, DefaultsComeFromSceneHeader) {
  const json minimal = json::parse(R"({
    "particles": {"classes": [{"name": "a", "diameter_m": 0.003, "count": 10}]},
    "material": {"particle_particle": {"normal_stiffness_n_per_m": 10000},
                 "particle_wall": {"collision_time_s": 0.0002}}})");
  const Scene s = parse_scene(minimal);
  const Scene d;
  EXPECT_EQ(s.name, d.name);
  EXPECT_EQ(s.particles.density_kg_m3, d.particles.density_kg_m3);
  EXPECT_FALSE(s.particles.total_mass_kg.has_value());
  EXPECT_EQ(s.particles.packing, d.particles.packing);
  EXPECT_EQ(s.particles.classes.at(0).shape, solver::ShapeSpec{solver::SphereShape{}});
  EXPECT_EQ(s.material.particle_particle.restitution, d.material.particle_particle.restitution);
  EXPECT_EQ(s.material.particle_particle.friction, d.material.particle_particle.friction);
  EXPECT_EQ(std::get<solver::LinearSpringParams>(s.material.particle_particle.law).tangential_stiffness_ratio, 2.0 / 7.0);
  EXPECT_EQ(s.material.clip_attractive_normal_force, d.material.clip_attractive_normal_force);
  EXPECT_EQ(s.deck, d.deck);
  EXPECT_EQ(s.motion, d.motion);
  EXPECT_EQ(s.run, d.run);
  EXPECT_EQ(s.gravity_m_s2, d.gravity_m_s2);
  // A surface or motion object given with its type only takes the alternative's defaults.
  json typed = minimal;
  typed["motion"] = {{"type", "elliptical"}};
  typed["deck"] = {{"surface", {{"type", "punched_plate"}, {"aperture_m", 0.004}, {"bar_width_m", 0.002}}}};
  const Scene t = parse_scene(typed);
  EXPECT_EQ(t.motion, solver::DeckMotion{solver::EllipticalMotion{}});
  EXPECT_EQ(std::get<solver::PunchedPlate>(t.deck.surface).hole, solver::HoleShape::square);
}

// Malformed input: each case has exactly one problem, at the expected pointer.

struct Malformed {
  const char* name;
  std::function<void(json&)> mutate;
  const char* pointer;
};

const std::vector<Malformed>& malformed_cases() {
  static const std::vector<Malformed> list{
      {"unknown_root_key", [](json& d) { d["frobnicate"] = 1; }, "/frobnicate"},
      {"unknown_nested_key", [](json& d) { d["deck"]["surface"]["aperture_mm"] = 5; }, "/deck/surface/aperture_mm"},
      {"escaped_unknown_key", [](json& d) { d["a/b~c"] = 1; }, "/a~1b~0c"},
      {"number_as_string", [](json& d) { d["motion"]["frequency_hz"] = "25"; }, "/motion/frequency_hz"},
      {"bool_as_string", [](json& d) { d["run"]["allow_unsafe_time_step"] = "yes"; }, "/run/allow_unsafe_time_step"},
      {"root_not_object", [](json& d) { d = json::array(); }, ""},
      {"missing_particles", [](json& d) { d.erase("particles"); }, "/particles"},
      {"missing_material_pair", [](json& d) { d["material"].erase("particle_wall"); }, "/material/particle_wall"},
      {"class_not_object", [](json& d) { d["particles"]["classes"][0] = 3; }, "/particles/classes/0"},
      {"no_classes", [](json& d) { d["particles"]["classes"] = json::array(); }, "/particles/classes"},
      {"missing_diameter", [](json& d) { d["particles"]["classes"][1].erase("diameter_m"); },
       "/particles/classes/1/diameter_m"},
      {"zero_diameter", [](json& d) { d["particles"]["classes"][1]["diameter_m"] = 0; },
       "/particles/classes/1/diameter_m"},
      {"count_and_fraction", [](json& d) { d["particles"]["classes"][0]["mass_fraction"] = 0.5; },
       "/particles/classes/0"},
      {"neither_count_nor_fraction", [](json& d) { d["particles"]["classes"][2].erase("count"); },
       "/particles/classes/2"},
      {"fractional_count", [](json& d) { d["particles"]["classes"][0]["count"] = 10.5; },
       "/particles/classes/0/count"},
      {"absurd_class_count", [](json& d) { d["particles"]["classes"][0]["count"] = 3000000; },
       "/particles/classes/0/count"},
      {"absurd_total_count",
       [](json& d) {
         d["particles"]["classes"][0]["count"] = 1500000;
         d["particles"]["classes"][1]["count"] = 1500000;
       },
       "/particles/classes"},
      {"fractions_do_not_sum_to_one",
       [](json& d) {
         d["particles"]["total_mass_kg"] = 0.05;
         for (auto [i, f] : {std::pair{0, 0.5}, std::pair{1, 0.3}, std::pair{2, 0.2 + 1e-6}}) {
           d["particles"]["classes"][i].erase("count");
           d["particles"]["classes"][i]["mass_fraction"] = f;
         }
       },
       "/particles/classes"},
      {"fractions_without_total_mass",
       [](json& d) {
         for (auto [i, f] : {std::pair{0, 0.5}, std::pair{1, 0.3}, std::pair{2, 0.2}}) {
           d["particles"]["classes"][i].erase("count");
           d["particles"]["classes"][i]["mass_fraction"] = f;
         }
       },
       "/particles/total_mass_kg"},
      {"mixed_count_and_fraction",
       [](json& d) {
         d["particles"]["total_mass_kg"] = 0.05;
         d["particles"]["classes"][1].erase("count");
         d["particles"]["classes"][1]["mass_fraction"] = 1.0;
       },
       "/particles/classes/1"},
      {"duplicate_class_name", [](json& d) { d["particles"]["classes"][1]["name"] = "fines"; },
       "/particles/classes/1/name"},
      {"unknown_shape", [](json& d) { d["particles"]["classes"][0]["shape"] = {{"type", "cube"}}; },
       "/particles/classes/0/shape/type"},
      {"clump_member_without_radius",
       [](json& d) {
         d["particles"]["classes"][0]["shape"] = {{"type", "clump"},
                                                  {"members", json::array({{{"offset_rel", {0, 0, 0}}}})}};
       },
       "/particles/classes/0/shape/members/0/radius_rel"},
      {"clump_offset_not_a_triple",
       [](json& d) {
         d["particles"]["classes"][0]["shape"] = {
             {"type", "clump"}, {"members", json::array({{{"offset_rel", {0, 0}}, {"radius_rel", 1}}})}};
       },
       "/particles/classes/0/shape/members/0/offset_rel"},
      {"rod_with_gaps", [](json& d) { d["particles"]["classes"][0]["shape"] = {{"type", "rod"}, {"aspect_ratio", 5}, {"sphere_count", 2}}; },
       "/particles/classes/0/shape/sphere_count"},
      {"restitution_zero", [](json& d) { d["material"]["particle_particle"]["restitution"] = 0; },
       "/material/particle_particle/restitution"},
      {"restitution_above_one", [](json& d) { d["material"]["particle_wall"]["restitution"] = 1.5; },
       "/material/particle_wall/restitution"},
      {"stiffness_and_collision_time", [](json& d) { d["material"]["particle_wall"]["collision_time_s"] = 1e-4; },
       "/material/particle_wall"},
      {"negative_friction", [](json& d) { d["material"]["particle_particle"]["friction"] = -0.1; },
       "/material/particle_particle/friction"},
      {"zero_aperture", [](json& d) { d["deck"]["surface"]["aperture_m"] = 0; }, "/deck/surface/aperture_m"},
      {"negative_bar_width", [](json& d) { d["deck"]["surface"]["bar_width_m"] = -0.001; },
       "/deck/surface/bar_width_m"},
      {"slot_shorter_than_aperture",
       [](json& d) {
         d["deck"]["surface"]["hole"] = "slotted";
         d["deck"]["surface"]["slot_length_m"] = 0.004;
       },
       "/deck/surface/slot_length_m"},
      {"slotted_without_slot_length", [](json& d) { d["deck"]["surface"]["hole"] = "slotted"; },
       "/deck/surface/slot_length_m"},
      {"slot_length_on_square_hole", [](json& d) { d["deck"]["surface"]["slot_length_m"] = 0.01; },
       "/deck/surface/slot_length_m"},
      {"unknown_hole", [](json& d) { d["deck"]["surface"]["hole"] = "hexagonal"; }, "/deck/surface/hole"},
      {"unknown_surface_type", [](json& d) { d["deck"]["surface"]["type"] = "grizzly"; }, "/deck/surface/type"},
      {"vertical_deck", [](json& d) { d["deck"]["inclination_deg"] = 90; }, "/deck/inclination_deg"},
      {"unknown_motion_type", [](json& d) { d["motion"] = {{"type", "orbital"}}; }, "/motion/type"},
      {"motion_without_type", [](json& d) { d["motion"].erase("type"); }, "/motion/type"},
      {"key_of_other_motion", [](json& d) { d["motion"]["radius_m"] = 0.001; }, "/motion/radius_m"},
      {"minor_above_major",
       [](json& d) {
         d["motion"] = {{"type", "elliptical"}, {"major_amplitude_m", 0.001}, {"minor_amplitude_m", 0.002}};
       },
       "/motion/minor_amplitude_m"},
      {"two_time_steps", [](json& d) { d["run"]["time_step"]["dt_s"] = 1e-6; }, "/run/time_step"},
      {"empty_time_step", [](json& d) { d["run"]["time_step"] = json::object(); }, "/run/time_step"},
      {"negative_seed", [](json& d) { d["run"]["seed"] = -1; }, "/run/seed"},
      {"negative_gravity", [](json& d) { d["gravity_m_s2"] = -9.81; }, "/gravity_m_s2"},
      {"fill_box_inverted", [](json& d) { d["particles"]["packing"]["z_max_m"] = 0.0004; },
       "/particles/packing/z_max_m"},
      {"unknown_packing_type", [](json& d) { d["particles"]["packing"] = {{"type", "hexagonal"}}; },
       "/particles/packing/type"},
      {"diameter_and_distribution",
       [](json& d) {
         d["particles"]["classes"][0]["diameter"] = {{"distribution", "uniform"}, {"min_m", 0.0025}, {"max_m", 0.003},
                                                     {"basis", "number"}};
       },
       "/particles/classes/0"},
      {"unknown_distribution",
       [](json& d) {
         d["particles"]["classes"][0].erase("diameter_m");
         d["particles"]["classes"][0]["diameter"] = {{"distribution", "weibull"}, {"min_m", 0.0025}, {"max_m", 0.003}};
       },
       "/particles/classes/0/diameter/distribution"},
      {"normal_without_sd",
       [](json& d) {
         d["particles"]["classes"][0].erase("diameter_m");
         d["particles"]["classes"][0]["diameter"] = {
             {"distribution", "normal"}, {"mean_m", 0.003}, {"min_m", 0.0025}, {"max_m", 0.0035}, {"basis", "mass"}};
       },
       "/particles/classes/0/diameter/sd_m"},
      {"distribution_without_basis",
       [](json& d) {
         d["particles"]["classes"][0].erase("diameter_m");
         d["particles"]["classes"][0]["diameter"] = {{"distribution", "uniform"}, {"min_m", 0.0025}, {"max_m", 0.003}};
       },
       "/particles/classes/0/diameter/basis"},
      {"sieve_fraction_not_object",
       [](json& d) {
         d["particles"]["classes"][0].erase("diameter_m");
         d["particles"]["classes"][0]["diameter"] = {{"sieve_fractions", json::array({3})}};
       },
       "/particles/classes/0/diameter/sieve_fractions/0"},
      {"sieve_intervals_not_numbers", [](json& d) { d["output"] = {{"sieve_intervals_m", json::array({0.001, "x"})}}; },
       "/output/sieve_intervals_m/1"},
      // Found by solver::validate (physics), reported with the same pointer layout.
      {"distribution_inverted_bounds",
       [](json& d) {
         d["particles"]["classes"][0].erase("diameter_m");
         d["particles"]["classes"][0]["diameter"] = {{"distribution", "lognormal"}, {"median_m", 0.003}, {"sigma_ln", 0.1},
                                                     {"min_m", 0.0035}, {"max_m", 0.0025}, {"basis", "number"}};
       },
       "/particles/classes/0/diameter/max_m"},
      {"sieve_fractions_with_gap",
       [](json& d) {
         d["particles"]["classes"][0].erase("diameter_m");
         d["particles"]["classes"][0]["diameter"] = {
             {"sieve_fractions", json::array({{{"lower_m", 0.002}, {"upper_m", 0.0025}, {"mass_fraction", 0.5}},
                                              {{"lower_m", 0.0026}, {"upper_m", 0.003}, {"mass_fraction", 0.5}}})}};
       },
       "/particles/classes/0/diameter/sieve_fractions/1/lower_m"},
      {"sieve_fractions_do_not_sum_to_one",
       [](json& d) {
         d["particles"]["classes"][0].erase("diameter_m");
         d["particles"]["classes"][0]["diameter"] = {
             {"sieve_fractions", json::array({{{"lower_m", 0.002}, {"upper_m", 0.0025}, {"mass_fraction", 0.5}},
                                              {{"lower_m", 0.0025}, {"upper_m", 0.003}, {"mass_fraction", 0.4}}})}};
       },
       "/particles/classes/0/diameter/sieve_fractions"},
      {"sieve_intervals_descending", [](json& d) { d["output"] = {{"sieve_intervals_m", json::array({0.01, 0.001})}}; },
       "/output/sieve_intervals_m/1"},
      {"sieve_intervals_do_not_cover", [](json& d) { d["output"] = {{"sieve_intervals_m", json::array({0.001, 0.0065})}}; },
       "/output/sieve_intervals_m"},
      // Found by solver::validate (physics), reported with the same pointer layout.
      {"time_step_above_contact_time", [](json& d) { d["run"]["time_step"] = {{"dt_s", 1e-3}}; },
       "/run/time_step"},
      {"fill_box_lower_than_particle", [](json& d) { d["particles"]["packing"]["z_max_m"] = 0.005; },
       "/particles/packing/z_max_m"},
  };
  return list;
}

class SceneMalformed : public testing::TestWithParam<std::size_t> {};

TEST_P(SceneMalformed, ReportsExactlyOneProblemAtThePointer) {
  const Malformed& m = malformed_cases()[GetParam()];
  json doc = example_scene_json();
  m.mutate(doc);
  const std::vector<Problem> problems = problems_of(doc);
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, m.pointer) << problems[0].message;
  EXPECT_FALSE(problems[0].message.empty());
}

INSTANTIATE_TEST_SUITE_P(Cases, SceneMalformed, testing::Range<std::size_t>(0, malformed_cases().size()),
                         [](const testing::TestParamInfo<std::size_t>& param_info) {
                           return std::string(malformed_cases()[param_info.param].name);
                         });

TEST(SceneJson, ReportsAllProblemsAtOnce) {
  json doc = example_scene_json();
  doc["motion"]["frequency_hz"] = -1;
  doc["particles"]["classes"][2]["name"] = "fines";
  doc["run"]["colour"] = "red";
  const std::vector<Problem> problems = problems_of(doc);
  ASSERT_EQ(problems.size(), 3u) << pointers_of(problems);
  std::vector<std::string> pointers;
  for (const Problem& p : problems) pointers.push_back(p.pointer);
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/motion/frequency_hz"), pointers.end());
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/particles/classes/2/name"), pointers.end());
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/run/colour"), pointers.end());
}

TEST(SceneJson, ErrorMessageListsEveryProblem) {
  json doc = example_scene_json();
  doc["gravity_m_s2"] = "down";
  doc["deck"]["width_m"] = 0;
  try {
    parse_scene(doc);
    FAIL() << "expected ProblemsError";
  } catch (const ProblemsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/gravity_m_s2"), std::string::npos) << what;
    EXPECT_NE(what.find("/deck/width_m"), std::string::npos) << what;
  }
}

TEST(SceneJson, TextSyntaxErrorGivesByteOffset) {
  try {
    parse_scene_text(R"({"name": "x",, })");
    FAIL() << "expected ProblemsError";
  } catch (const ProblemsError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].pointer, "");
    EXPECT_NE(e.problems()[0].message.find("byte 14"), std::string::npos) << e.problems()[0].message;
  }
}

TEST(SceneJson, TextRoundTrip) {
  const Scene s = parse_scene(example_scene_json());
  EXPECT_EQ(parse_scene_text(scene_to_json(s).dump(2)), s);
}

class ScenePacking : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(testing::TempDir()) /
           ("jobs_packing_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "bed.csv") << "id,type,d_m,x_m,y_m,z_m\n"
                                       "1,1,0.003,0.005,0.005,0.004\n"
                                       "2,1,0.003,-0.005,0.004,0.006\n"
                                       "3,2,0.0045,0.0,-0.006,0.01\n"
                                       "4,3,0.007,0.002,0.002,0.02\n";
    doc_ = example_scene_json();
    doc_["particles"]["packing"] = {{"type", "csv"}, {"path", "bed.csv"}};
    doc_["particles"]["classes"][0]["count"] = 2;
    doc_["particles"]["classes"][1]["count"] = 1;
    doc_["particles"]["classes"][2]["count"] = 1;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
  json doc_;
};

TEST_F(ScenePacking, CsvIsReadRelativeToBaseDirAndDumpedInline) {
  const Scene s = parse_scene(doc_, {dir_, true});
  const auto& packing = std::get<solver::ImportedPacking>(s.particles.packing);
  ASSERT_EQ(packing.particles.size(), 4u);
  EXPECT_EQ(packing.source, "bed.csv");
  EXPECT_EQ(packing.particles[2].size_class, 1);  // CSV type 2 = second class
  EXPECT_EQ(packing.particles[3].z_m, 0.02);

  const json dumped = scene_to_json(s);
  EXPECT_EQ(dumped["particles"]["packing"]["type"], "inline");
  EXPECT_EQ(dumped["particles"]["packing"]["particles"][2], json::parse("[3, 2, 0.0045, 0.0, -0.006, 0.01]"));
  // The inline form needs no file: it parses without a base directory and gives the same scene.
  EXPECT_EQ(parse_scene(dumped), s);
  EXPECT_EQ(case_key(canonical_scene(dumped), 1), case_key(canonical_scene(doc_, {dir_, true}), 1));
}

TEST_F(ScenePacking, MissingFileIsReportedAtPath) {
  const std::vector<Problem> problems = problems_of(doc_, {dir_ / "elsewhere", true});
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/particles/packing/path");
}

TEST_F(ScenePacking, MalformedCsvIsReportedAtPath) {
  std::ofstream(dir_ / "bed.csv") << "id,type,d_m,x_m,y_m,z_m\n1,1,abc,0,0,0.004\n";
  const std::vector<Problem> problems = problems_of(doc_, {dir_, true});
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/particles/packing/path");
}

TEST_F(ScenePacking, CsvTypeBeyondClassesIsReportedAtPath) {
  std::ofstream(dir_ / "bed.csv") << "id,type,d_m,x_m,y_m,z_m\n1,4,0.003,0,0,0.004\n";
  const std::vector<Problem> problems = problems_of(doc_, {dir_, true});
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/particles/packing/path");
}

TEST_F(ScenePacking, CountMismatchWithCsvIsReportedAtTheClass) {
  doc_["particles"]["classes"][0]["count"] = 3;
  const std::vector<Problem> problems = problems_of(doc_, {dir_, true});
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/particles/classes/0/count");
}

TEST_F(ScenePacking, InlineRowProblemsPointAtTheCell) {
  json doc = scene_to_json(parse_scene(doc_, {dir_, true}));
  doc["particles"]["packing"]["particles"][1][1] = 7;  // no class 7
  std::vector<Problem> problems = problems_of(doc);
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/particles/packing/particles/1/1");

  doc = scene_to_json(parse_scene(doc_, {dir_, true}));
  doc["particles"]["packing"]["particles"][3][3] = 0.5;  // x far outside the 30 mm deck (solver check)
  problems = problems_of(doc);
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/particles/packing/particles/3/3");

  doc = scene_to_json(parse_scene(doc_, {dir_, true}));
  doc["particles"]["packing"]["particles"][2] = json::array({3, 2, 0.0045});
  problems = problems_of(doc);
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/particles/packing/particles/2");
}

TEST(SceneJson, EquivalentSpellingsShareTheCanonicalSceneAndKey) {
  const json written_out = example_scene_json();
  // Same scene: keys reordered, defaults omitted (gravity, inclination, hole, rolling friction),
  // numbers spelled differently (2500.0, 3e-3, 2.5E-2).
  const json terse = json::parse(R"({
    "run": {"seed": 1, "time_step": {"fraction_of_contact_time": 5e-2}, "output_interval_s": 0.01,
            "simulated_time_s": 1, "settle_time_s": 0.15},
    "motion": {"stroke_angle_deg": 45.0, "amplitude_m": 2e-3, "frequency_hz": 25.0, "type": "linear"},
    "deck": {"surface": {"bar_width_m": 1e-3, "aperture_m": 5e-3, "type": "punched_plate"},
             "side_wall_height_m": 0.03, "width_m": 0.03, "length_m": 3e-2},
    "material": {"particle_wall": {"normal_stiffness_n_per_m": 1e4},
                 "particle_particle": {"normal_stiffness_n_per_m": 1.0e4}},
    "particles": {"packing": {"min_gap_m": 5e-5, "z_max_m": 2.5E-2, "type": "random"},
                  "classes": [{"count": 120, "diameter_m": 3e-3, "name": "fines"},
                              {"count": 40, "diameter_m": 0.0045, "name": "near"},
                              {"count": 10.0, "diameter_m": 0.007, "name": "over"}],
                  "density_kg_m3": 2500.0},
    "name": "example"})");
  const std::string a = canonical_dump(canonical_scene(written_out));
  const std::string b = canonical_dump(canonical_scene(terse));
  EXPECT_EQ(a, b);
  EXPECT_EQ(case_key(canonical_scene(written_out), 1), case_key(canonical_scene(terse), 1));
  json changed = terse;
  changed["motion"]["frequency_hz"] = 25.000000000000004;
  EXPECT_NE(case_key(canonical_scene(changed), 1), case_key(canonical_scene(terse), 1));
}


// /run/integrator: every scheme name parses to its kind and is written back; the default
// (velocity_verlet) is omitted from the written JSON so that the canonical JSON and the case key of
// a scene that does not choose a scheme are exactly those from before the key existed.
TEST(SceneJsonIntegrator, EverySchemeRoundTrips) {
  for (std::size_t i = 0; i < solver::kIntegratorCount; ++i) {
    const auto kind = static_cast<solver::IntegratorKind>(i);
    json doc = example_scene_json();
    doc["run"]["integrator"] = std::string(solver::integrator_name(kind));
    const Scene s = parse_scene(doc);
    EXPECT_EQ(s.run.integrator, kind) << solver::integrator_name(kind);
    const json written = scene_to_json(s);
    EXPECT_EQ(parse_scene(written).run.integrator, kind);
    EXPECT_EQ(written["run"].contains("integrator"), kind != solver::IntegratorKind::velocity_verlet);
  }
}

TEST(SceneJsonIntegrator, DefaultKeepsTheCaseKey) {
  const json plain = example_scene_json();
  ASSERT_FALSE(plain["run"].contains("integrator"));
  json spelled = plain;
  spelled["run"]["integrator"] = "velocity_verlet";
  EXPECT_EQ(parse_scene(plain).run.integrator, solver::IntegratorKind::velocity_verlet);
  EXPECT_FALSE(canonical_scene(plain)["run"].contains("integrator"));
  EXPECT_EQ(canonical_dump(canonical_scene(plain)), canonical_dump(canonical_scene(spelled)));
  EXPECT_EQ(case_key(canonical_scene(plain), 1), case_key(canonical_scene(spelled), 1));
  json gear = plain;
  gear["run"]["integrator"] = "gear5";
  EXPECT_NE(case_key(canonical_scene(gear), 1), case_key(canonical_scene(plain), 1));
}

TEST(SceneJsonIntegrator, UnknownOrMistypedNameIsRejectedWithThePointer) {
  json doc = example_scene_json();
  doc["run"]["integrator"] = "leapfrog";
  auto problems = problems_of(doc);
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/run/integrator");
  EXPECT_NE(problems[0].message.find("leapfrog"), std::string::npos) << problems[0].message;
  for (const auto name : solver::kIntegratorNames)
    EXPECT_NE(problems[0].message.find(std::string(name)), std::string::npos) << problems[0].message;
  doc["run"]["integrator"] = 3;
  problems = problems_of(doc);
  ASSERT_EQ(problems.size(), 1u) << pointers_of(problems);
  EXPECT_EQ(problems[0].pointer, "/run/integrator");
}

// /run/threads (docs/threading.md): parsed and written back, omitted when 1 (the default) so that the
// case key of a scene without the key is unchanged; out of range or not an integer: one problem at
// /run/threads.
TEST(SceneJsonThreads, ParsedWrittenBackAndOmittedWhenOne) {
  json doc = example_scene_json();
  EXPECT_EQ(parse_scene(doc).run.threads, 1);
  EXPECT_FALSE(scene_to_json(parse_scene(doc))["run"].contains("threads"));
  doc["run"]["threads"] = 4;
  const Scene s = parse_scene(doc);
  EXPECT_EQ(s.run.threads, 4);
  EXPECT_EQ(scene_to_json(s)["run"]["threads"], 4);
  EXPECT_EQ(parse_scene(scene_to_json(s)).run.threads, 4);
  for (const json& bad : {json(0), json(solver::kMaxThreads + 1), json(2.5), json("2")}) {
    doc["run"]["threads"] = bad;
    const auto problems = problems_of(doc);
    ASSERT_EQ(problems.size(), 1u) << bad.dump() << pointers_of(problems);
    EXPECT_EQ(problems[0].pointer, "/run/threads");
  }
}

}  // namespace
}  // namespace sievebench::jobs

namespace sievebench::jobs {
namespace {

bool has_problem(const std::vector<Problem>& problems, const std::string& pointer, const std::string& fragment) {
  for (const Problem& p : problems) {
    if (p.pointer == pointer && p.message.find(fragment) != std::string::npos) return true;
  }
  return false;
}

// Scenes that used to be accepted and then run to "completed" with a wrong result.
TEST(SceneJsonRanges, OutOfRangeScenesAreRefusedWithTheirPointers) {
  struct Case {
    const char* name;
    std::function<void(json&)> mutate;
    const char* pointer;
    const char* fragment;
  };
  const Case cases[] = {
      {"frequency_1e308", [](json& d) { d["motion"]["frequency_hz"] = 1e308; }, "/motion/frequency_hz", "finite"},
      {"simulated_time_1e308", [](json& d) { d["run"]["simulated_time_s"] = 1e308; }, "/run/simulated_time_s", "2^53"},
      {"aperture_beyond_deck", [](json& d) { d["deck"]["surface"]["aperture_m"] = 1.0; }, "/deck/surface/aperture_m",
       "solid plate"},
      {"pp_stiffness_1e308",
       [](json& d) {
         d["material"]["particle_particle"].erase("collision_time_s");
         d["material"]["particle_particle"]["normal_stiffness_n_per_m"] = 1e308;
       },
       "/material/particle_particle/normal_stiffness_n_per_m", "no finite contact time"},
      {"amplitude_in_mm", [](json& d) { d["motion"] = {{"type", "linear"}, {"amplitude_m", 2}}; }, "/motion/amplitude_m",
       "half the deck length"},
      {"amplitude_in_mm_throw", [](json& d) { d["motion"] = {{"type", "linear"}, {"amplitude_m", 2}}; }, "/motion",
       "throw number"},
  };
  for (const Case& c : cases) {
    json doc = example_scene_json();
    c.mutate(doc);
    const std::vector<Problem> problems = problems_of(doc);
    EXPECT_TRUE(has_problem(problems, c.pointer, c.fragment)) << c.name << ": " << pointers_of(problems);
  }
}

// Hertz material: round trip, and bad values / keys refused with their JSON Pointer.
TEST(SceneJsonRanges, HertzMaterialRoundTripsAndBadValuesNameTheirKey) {
  json doc = example_scene_json();
  doc["material"]["particle_particle"] = {{"normal_law", "hertz"}, {"youngs_modulus_pa", 5e6}, {"poisson_ratio", 0.25},
                                          {"restitution", 0.5}, {"friction", 0.5}};
  const solver::Scene s = parse_scene(doc);
  EXPECT_EQ(s.material.particle_particle.law, (solver::NormalLawParams{solver::HertzMindlinParams{5e6, 0.25}}));
  EXPECT_EQ(parse_scene(scene_to_json(s)), s);
  EXPECT_EQ(scene_to_json(s)["material"]["particle_particle"]["normal_law"], "hertz");
  EXPECT_FALSE(scene_to_json(s)["material"]["particle_wall"].contains("normal_law"));
  const std::pair<std::function<void(json&)>, std::string> cases[] = {
      {[](json& d) { d["material"]["particle_particle"]["youngs_modulus_pa"] = -1; },
       "/material/particle_particle/youngs_modulus_pa"},
      {[](json& d) { d["material"]["particle_particle"].erase("youngs_modulus_pa"); },
       "/material/particle_particle/youngs_modulus_pa"},
      {[](json& d) { d["material"]["particle_particle"]["poisson_ratio"] = 0.6; },
       "/material/particle_particle/poisson_ratio"},
      {[](json& d) { d["material"]["particle_particle"]["normal_law"] = "hooke"; },
       "/material/particle_particle/normal_law"},
      {[](json& d) { d["material"]["particle_particle"]["normal_stiffness_n_per_m"] = 1e4; },
       "/material/particle_particle/normal_stiffness_n_per_m"},
      {[](json& d) { d["material"]["particle_particle"]["youngs_modulus_pa"] = 10.0; },
       "/material/particle_particle/youngs_modulus_pa"},
  };
  for (const auto& [mutate, pointer] : cases) {
    json bad = doc;
    mutate(bad);
    const std::vector<Problem> problems = problems_of(bad);
    EXPECT_TRUE(has_problem(problems, pointer, "")) << pointer << ": " << pointers_of(problems);
  }
}

// Every shape problem points at the key the user wrote (cuboid counts are spheres_x|y|z, not nx).
TEST(SceneJsonRanges, ShapeProblemsPointAtTheirJsonKeys) {
  const std::pair<json, std::string> cases[] = {
      {{{"type", "rod"}, {"aspect_ratio", 0.5}}, "aspect_ratio"},
      {{{"type", "rod"}, {"sphere_count", 1}}, "sphere_count"},
      {{{"type", "disc"}, {"aspect_ratio", 0.5}}, "aspect_ratio"},
      {{{"type", "disc"}, {"spheres_across", 30}}, "spheres_across"},
      {{{"type", "cuboid"}, {"spheres_x", 9}}, "spheres_x"},
      {{{"type", "cuboid"}, {"spheres_y", 9}}, "spheres_y"},
      {{{"type", "cuboid"}, {"spheres_z", 9}}, "spheres_z"},
      {{{"type", "cuboid"}, {"spacing_ratio", 1.5}}, "spacing_ratio"},
      {{{"type", "tetrahedron"}, {"spacing_ratio", 1.5}}, "spacing_ratio"},
      {{{"type", "dumbbell"}, {"spacing_ratio", 1.5}}, "spacing_ratio"},
      {{{"type", "clump"}, {"members", json::array()}}, "members"},
  };
  for (const auto& [shape, key] : cases) {
    json doc = example_scene_json();
    doc["particles"]["classes"][0]["shape"] = shape;
    const std::vector<Problem> problems = problems_of(doc);
    const std::string pointer = "/particles/classes/0/shape/" + key;
    ASSERT_FALSE(problems.empty()) << shape.dump();
    EXPECT_EQ(problems[0].pointer, pointer) << shape.dump() << ": " << pointers_of(problems);
    EXPECT_TRUE(doc.contains(json::json_pointer(pointer))) << pointer;
  }
}

}  // namespace
}  // namespace sievebench::jobs

namespace sievebench::jobs {
namespace {

// Size distributions and sieve intervals round-trip exactly; the class diameter is the mass median.
TEST(SceneJson, SizeDistributionsRoundTrip) {
  json doc = example_scene_json();
  auto& classes = doc["particles"]["classes"];
  classes[0].erase("diameter_m");
  classes[0]["diameter"] = {{"distribution", "lognormal"}, {"median_m", 0.003}, {"sigma_ln", 0.1},
                            {"min_m", 0.0025}, {"max_m", 0.0035}, {"basis", "number"}};
  classes[1].erase("diameter_m");
  classes[1]["diameter"] = {
      {"sieve_fractions", json::array({{{"lower_m", 0.004}, {"upper_m", 0.0045}, {"mass_fraction", 0.25}},
                                       {{"lower_m", 0.0045}, {"upper_m", 0.0049}, {"mass_fraction", 0.75}}})}};
  doc["output"] = {{"sieve_intervals_m", json::array({0.002, 0.003, 0.004, 0.0045, 0.005, 0.008})}};
  const Scene s = parse_scene(doc);
  ASSERT_TRUE(s.particles.classes[0].distribution.has_value());
  ASSERT_TRUE(s.particles.classes[1].distribution.has_value());
  EXPECT_EQ(s.particles.classes[1].distribution->basis, solver::SizeBasis::mass);
  // Sieve table: 25 % of the mass below 4.5 mm, uniform mass density above: x50,3 = 4.5 mm + (0.25/0.75) 0.4 mm
  // (tabulation error of the mass CDF < 1e-5 of the 0.4 mm interval).
  EXPECT_NEAR(s.particles.classes[1].diameter_m, 0.0045 + 0.4e-3 / 3.0, 1e-8);
  EXPECT_EQ(s.output.sieve_intervals_m.size(), 6u);
  const Scene back = parse_scene(scene_to_json(s));
  EXPECT_EQ(back, s);
}

}  // namespace
}  // namespace sievebench::jobs
