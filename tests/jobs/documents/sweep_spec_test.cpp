#include "jobs/documents/sweep_spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "fitting/model_registry.h"
#include "jobs/io/canonical.h"
#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

json sweep_with(const json& axes) {
  json s = {{"name", "t"}, {"base", example_scene_json()}, {"axes", axes}};
  return s;
}

std::vector<Problem> sweep_problems(const json& doc, const std::filesystem::path& dir = {}) {
  try {
    expand(parse_sweep(doc, dir));
  } catch (const ProblemsError& e) {
    return e.problems();
  }
  return {};
}

std::string describe(const std::vector<Problem>& problems) {
  std::string out;
  for (const Problem& p : problems) {
    out += '[';
    out += format_problem(p);
    out += "] ";
  }
  return out;
}

std::vector<double> numbers(const SweepAxis& axis) {
  std::vector<double> out;
  for (const json& v : axis.values) out.push_back(v.get<double>());
  return out;
}

TEST(SweepSpec, GridExpandsInNestedLoopOrderWithSeedsInnermost) {
  json doc = sweep_with(json::parse(R"([{"path": "/motion/frequency_hz", "values": [20, 25, 30]},
                                         {"path": "/motion/amplitude_m", "values": [0.001, 0.002]}])"));
  doc["seeds"] = {5, 9};
  const SweepSpec spec = parse_sweep(doc, {});
  const std::vector<JobSpec> jobs = expand(spec);
  ASSERT_EQ(jobs.size(), 12u);
  EXPECT_EQ(point_count(spec), 6u);
  const double f[] = {20, 20, 20, 20, 25, 25, 25, 25, 30, 30, 30, 30};
  const double a[] = {0.001, 0.001, 0.002, 0.002};
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    EXPECT_EQ(jobs[i].axes["/motion/frequency_hz"].get<double>(), f[i]) << i;
    EXPECT_EQ(jobs[i].axes["/motion/amplitude_m"].get<double>(), a[i % 4]) << i;
    EXPECT_EQ(jobs[i].seed, i % 2 == 0 ? 5u : 9u) << i;
    const json scene = json::parse(jobs[i].scene_json);
    EXPECT_EQ(scene["motion"]["frequency_hz"].get<double>(), f[i]);
    EXPECT_EQ(scene["run"]["seed"].get<std::uint64_t>(), jobs[i].seed);
    EXPECT_EQ(jobs[i].case_key, case_key(scene, jobs[i].seed));
    EXPECT_EQ(jobs[i].scene_json, canonical_dump(scene));
  }
  std::set<std::string> keys;
  for (const JobSpec& j : jobs) keys.insert(j.case_key);
  EXPECT_EQ(keys.size(), jobs.size());
  // Deterministic: a second expansion gives the same jobs in the same order.
  const std::vector<JobSpec> again = expand(parse_sweep(doc, {}));
  for (std::size_t i = 0; i < jobs.size(); ++i) EXPECT_EQ(again[i].case_key, jobs[i].case_key);
}

TEST(SweepSpec, ZipPairsValuesAndReplicatesGiveSeedsFromOne) {
  json doc = sweep_with(json::parse(R"([{"path": "/motion/frequency_hz", "values": [20, 25, 30]},
                                         {"path": "/motion/amplitude_m", "values": [0.001, 0.002, 0.003]}])"));
  doc["mode"] = "zip";
  doc["replicates"] = 2;
  const std::vector<JobSpec> jobs = expand(parse_sweep(doc, {}));
  ASSERT_EQ(jobs.size(), 6u);
  EXPECT_EQ(jobs[2].axes, json::parse(R"({"/motion/frequency_hz": 25, "/motion/amplitude_m": 0.002})"));
  EXPECT_EQ(jobs[2].seed, 1u);
  EXPECT_EQ(jobs[3].seed, 2u);
}

TEST(SweepSpec, WithoutAxesOrSeedsItIsTheBaseSceneOnce) {
  json doc = {{"name", "single"}, {"base", example_scene_json()}};
  doc["base"]["run"]["seed"] = 42;
  const std::vector<JobSpec> jobs = expand(parse_sweep(doc, {}));
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].seed, 42u);
  EXPECT_EQ(jobs[0].axes, json::object());
  EXPECT_EQ(jobs[0].scene_json, canonical_dump(canonical_scene(doc["base"])));
}

TEST(SweepSpec, LinspaceIncludesBothEnds) {
  const SweepSpec spec =
      parse_sweep(sweep_with(json::parse(R"([{"path": "/motion/frequency_hz",
                                              "linspace": {"start": 20, "stop": 30, "num": 5}}])")), {});
  // 20 + k * 10 / 4 is exact in binary for every k.
  EXPECT_EQ(numbers(spec.axes.at(0)), (std::vector<double>{20, 22.5, 25, 27.5, 30}));
  const SweepSpec one =
      parse_sweep(sweep_with(json::parse(R"([{"path": "/motion/frequency_hz",
                                              "linspace": {"start": 20, "stop": 30, "num": 1}}])")), {});
  EXPECT_EQ(numbers(one.axes.at(0)), (std::vector<double>{20}));
}

TEST(SweepSpec, LogspaceIsBaseToTheLinspacedExponents) {
  const SweepSpec spec = parse_sweep(
      sweep_with(json::parse(R"([{"path": "/material/particle_particle/normal_stiffness_n_per_m",
                                  "logspace": {"start_exp": 3, "stop_exp": 5, "num": 3}}])")),
      {});
  const std::vector<double> v = numbers(spec.axes.at(0));
  ASSERT_EQ(v.size(), 3u);
  // std::pow(10, integer) is within 1 ulp of the power of ten (glibc pow error < 1 ulp).
  EXPECT_DOUBLE_EQ(v[0], 1e3);
  EXPECT_DOUBLE_EQ(v[1], 1e4);
  EXPECT_DOUBLE_EQ(v[2], 1e5);
  const SweepSpec base2 = parse_sweep(
      sweep_with(json::parse(R"([{"path": "/run/simulated_time_s",
                                  "logspace": {"start_exp": -1, "stop_exp": 1, "num": 3, "base": 2}}])")),
      {});
  EXPECT_EQ(numbers(base2.axes.at(0)), (std::vector<double>{0.5, 1.0, 2.0}));
}

TEST(SweepSpec, RangeExcludesStopAndKeepsIntegers) {
  const SweepSpec ints = parse_sweep(
      sweep_with(json::parse(R"([{"path": "/particles/classes/0/count", "range": {"start": 100, "stop": 130, "step": 10}}])")),
      {});
  ASSERT_EQ(ints.axes.at(0).values.size(), 3u);
  EXPECT_TRUE(ints.axes[0].values[0].is_number_integer());
  EXPECT_EQ(ints.axes[0].values, (std::vector<json>{100, 110, 120}));
  // 0.3 / 0.1 = 2.9999999999999996 in binary; still three values 0, 0.1, 0.2 (stop excluded).
  const SweepSpec floats = parse_sweep(
      sweep_with(json::parse(R"([{"path": "/deck/inclination_deg", "range": {"start": 0, "stop": 0.3, "step": 0.1}}])")),
      {});
  ASSERT_EQ(floats.axes.at(0).values.size(), 3u);
  EXPECT_DOUBLE_EQ(floats.axes[0].values[2].get<double>(), 0.2);
  const SweepSpec down = parse_sweep(
      sweep_with(json::parse(R"([{"path": "/motion/frequency_hz", "range": {"start": 30, "stop": 15, "step": -5}}])")),
      {});
  EXPECT_EQ(down.axes.at(0).values, (std::vector<json>{30, 25, 20}));
}

TEST(SweepSpec, OptionalKeyAbsentFromTheBaseCanBeSwept) {
  const std::vector<JobSpec> jobs = expand(parse_sweep(
      sweep_with(json::parse(R"([{"path": "/run/neighbor_skin_m", "values": [0.0003, 0.0006]}])")), {}));
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(json::parse(jobs[1].scene_json)["run"]["neighbor_skin_m"].get<double>(), 0.0006);
}

TEST(SweepSpec, DefaultedKeyMissingFromTheUserBaseCanBeSwept) {
  json doc = sweep_with(json::parse(R"([{"path": "/gravity_m_s2", "values": [9.81, 3.71]}])"));
  doc["base"].erase("gravity_m_s2");
  EXPECT_EQ(expand(parse_sweep(doc, {})).size(), 2u);
}

TEST(SweepSpec, WholeObjectAxisSwitchesVariantAlternatives) {
  const std::vector<JobSpec> jobs = expand(parse_sweep(
      sweep_with(json::parse(R"([{"path": "/motion", "values": [{"type": "circular", "radius_m": 0.001},
                                                                 {"type": "linear"}]}])")),
      {}));
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(json::parse(jobs[0].scene_json)["motion"]["type"], "circular");
}

struct BadSweep {
  const char* name;
  std::function<void(json&)> mutate;
  const char* pointer;
};

const std::vector<BadSweep>& bad_sweeps() {
  static const std::vector<BadSweep> list{
      {"pointer_to_nothing", [](json& d) { d["axes"][1]["path"] = "/motion/frequency_hertz"; }, "/axes/1/path"},
      {"pointer_below_a_number", [](json& d) { d["axes"][1]["path"] = "/motion/amplitude_m/x"; }, "/axes/1/path"},
      {"array_index_out_of_range", [](json& d) { d["axes"][1]["path"] = "/particles/classes/7/count"; },
       "/axes/1/path"},
      {"not_a_json_pointer", [](json& d) { d["axes"][1]["path"] = "motion/amplitude_m"; }, "/axes/1/path"},
      {"whole_scene", [](json& d) { d["axes"][1]["path"] = ""; }, "/axes/1/path"},
      {"seed_axis", [](json& d) { d["axes"][1]["path"] = "/run/seed"; }, "/axes/1/path"},
      {"duplicate_axis", [](json& d) { d["axes"][1]["path"] = "/motion/frequency_hz"; }, "/axes/1/path"},
      {"overlapping_axis", [](json& d) { d["axes"][1] = {{"path", "/motion"}, {"values", {json::object()}}}; },
       "/axes/1/path"},
      {"empty_axis", [](json& d) { d["axes"][0]["values"] = json::array(); }, "/axes/0/values"},
      {"values_not_array", [](json& d) { d["axes"][0]["values"] = 20; }, "/axes/0/values"},
      {"two_value_sources",
       [](json& d) { d["axes"][0]["linspace"] = {{"start", 1}, {"stop", 2}, {"num", 2}}; }, "/axes/0"},
      {"no_value_source", [](json& d) { d["axes"][0].erase("values"); }, "/axes/0"},
      {"wrong_value_type", [](json& d) { d["axes"][0]["values"][1] = "25 Hz"; }, "/axes/0/values/1"},
      {"duplicate_value", [](json& d) { d["axes"][0]["values"][2] = 20.0; }, "/axes/0/values/2"},
      {"generated_numbers_for_string",
       [](json& d) {
         d["axes"][1] = {{"path", "/name"}, {"linspace", {{"start", 1}, {"stop", 2}, {"num", 2}}}};
       },
       "/axes/1/linspace"},
      {"linspace_num_zero", [](json& d) { d["axes"][0] = {{"path", "/motion/frequency_hz"},
                                                           {"linspace", {{"start", 1}, {"stop", 2}, {"num", 0}}}}; },
       "/axes/0/linspace/num"},
      {"range_empty", [](json& d) { d["axes"][0] = {{"path", "/motion/frequency_hz"},
                                                     {"range", {{"start", 30}, {"stop", 20}, {"step", 5}}}}; },
       "/axes/0/range"},
      {"range_zero_step", [](json& d) { d["axes"][0] = {{"path", "/motion/frequency_hz"},
                                                         {"range", {{"start", 20}, {"stop", 30}, {"step", 0}}}}; },
       "/axes/0/range/step"},
      {"logspace_base_one",
       [](json& d) {
         d["axes"][0] = {{"path", "/motion/frequency_hz"},
                         {"logspace", {{"start_exp", 1}, {"stop_exp", 2}, {"num", 2}, {"base", 1}}}};
       },
       "/axes/0/logspace/base"},
      {"unknown_axis_key", [](json& d) { d["axes"][0]["unit"] = "Hz"; }, "/axes/0/unit"},
      {"zip_length_mismatch", [](json& d) { d["mode"] = "zip"; }, "/axes/1"},
      {"unknown_mode", [](json& d) { d["mode"] = "random"; }, "/mode"},
      {"unknown_sweep_key", [](json& d) { d["colour"] = "blue"; }, "/colour"},
      {"missing_name", [](json& d) { d.erase("name"); }, "/name"},
      {"seeds_and_replicates",
       [](json& d) {
         d["seeds"] = {1};
         d["replicates"] = 2;
       },
       "/seeds"},
      {"duplicate_seed", [](json& d) { d["seeds"] = {1, 2, 1}; }, "/seeds/2"},
      {"negative_seed", [](json& d) { d["seeds"] = {1, -2}; }, "/seeds/1"},
      {"zero_replicates", [](json& d) { d["replicates"] = 0; }, "/replicates"},
      {"zero_max_attempts", [](json& d) { d["max_attempts"] = 0; }, "/max_attempts"},
      {"negative_time_limit", [](json& d) { d["time_limit_s"] = -5; }, "/time_limit_s"},
      {"unknown_fit_model", [](json& d) { d["fit_models"] = {"first_order", "magic"}; }, "/fit_models/1"},
      {"base_and_base_file", [](json& d) { d["base_file"] = "x.json"; }, ""},
      {"invalid_base", [](json& d) { d["base"]["deck"]["width_m"] = -1; }, "/base/deck/width_m"},
      {"too_many_jobs",
       [](json& d) {
         d["axes"][0] = {{"path", "/motion/frequency_hz"}, {"linspace", {{"start", 10}, {"stop", 40}, {"num", 60000}}}};
       },
       "/axes"},
  };
  return list;
}

class SweepMalformed : public testing::TestWithParam<std::size_t> {};

TEST_P(SweepMalformed, ReportsExactlyOneProblemAtThePointer) {
  const BadSweep& bad = bad_sweeps()[GetParam()];
  json doc = sweep_with(json::parse(R"([{"path": "/motion/frequency_hz", "values": [20, 25, 30]},
                                         {"path": "/motion/amplitude_m", "values": [0.001, 0.002]}])"));
  bad.mutate(doc);
  std::vector<Problem> problems;
  try {
    parse_sweep(doc, {});
  } catch (const ProblemsError& e) {
    problems = e.problems();
  }
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].pointer, bad.pointer) << problems[0].message;
}

INSTANTIATE_TEST_SUITE_P(Cases, SweepMalformed, testing::Range<std::size_t>(0, bad_sweeps().size()),
                         [](const testing::TestParamInfo<std::size_t>& param_info) {
                           return std::string(bad_sweeps()[param_info.param].name);
                         });

// A grid of integer `range` axes with the given lengths over numeric fields of the base scene (the
// values need not be physical: the sweep must be refused before any case is expanded or validated).
json grid_of_sizes(const std::vector<std::int64_t>& sizes) {
  static const char* const paths[] = {"/motion/frequency_hz", "/motion/amplitude_m", "/motion/stroke_angle_deg",
                                      "/deck/length_m", "/deck/width_m"};
  json axes = json::array();
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    axes.push_back({{"path", paths[i]}, {"range", {{"start", 1}, {"stop", sizes[i] + 1}, {"step", 1}}}});
  }
  return sweep_with(axes);
}

std::vector<Problem> parse_problems(const json& doc) {
  try {
    parse_sweep(doc, {});
  } catch (const ProblemsError& e) {
    return e.problems();
  }
  return {};
}

// 82609 x 69341 x 7103 x 3977 x 114 = 2^64 + 230: unchecked size_t arithmetic counted 230 jobs;
// 65536^4 = 2^64 wrapped to an empty sweep. Both are refused at /axes, never expanded.
TEST(SweepSpec, CaseCountOverflowIsRefusedBeforeExpansion) {
  for (const std::vector<std::int64_t>& sizes :
       {std::vector<std::int64_t>{82609, 69341, 7103, 3977, 114}, std::vector<std::int64_t>{65536, 65536, 65536, 65536}}) {
    const std::vector<Problem> problems = parse_problems(grid_of_sizes(sizes));
    ASSERT_EQ(problems.size(), 1u) << describe(problems);
    EXPECT_EQ(problems[0].pointer, "/axes");
    EXPECT_NE(problems[0].message.find("more than 18446744073709551615 jobs"), std::string::npos) << problems[0].message;
    EXPECT_NE(problems[0].message.find("limit of 100000"), std::string::npos) << problems[0].message;
  }
  // The points fit in size_t (2^63) but points x seeds (2^64) does not.
  json doc = grid_of_sizes({65536, 65536, 65536, 32768});
  doc["replicates"] = 2;
  const std::vector<Problem> problems = parse_problems(doc);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].pointer, "/axes");
  EXPECT_NE(problems[0].message.find("more than 18446744073709551615 jobs"), std::string::npos) << problems[0].message;
}

TEST(SweepSpec, JobLimitIsInclusiveAndSeedsCount) {
  // 1000 x 100 = kMaxSweepJobs is accepted (parse only; not expanded here) ...
  json doc = grid_of_sizes({1000, 100});
  EXPECT_TRUE(parse_problems(doc).empty()) << describe(parse_problems(doc));
  EXPECT_EQ(job_count(parse_sweep(doc, {})), std::optional<std::size_t>(kMaxSweepJobs));
  // ... one more seed doubles it past the limit; without axes the seeds themselves are at fault.
  doc["replicates"] = 2;
  std::vector<Problem> problems = parse_problems(doc);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_NE(problems[0].message.find("has 200000 jobs (1000 x 100 values x 2 seeds)"), std::string::npos)
      << problems[0].message;
  json seeds_only = sweep_with(json::array());
  seeds_only["seeds"] = json::array();
  for (std::size_t s = 0; s <= kMaxSweepJobs; ++s) seeds_only["seeds"].push_back(s);
  problems = parse_problems(seeds_only);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].pointer, "/seeds");
}

TEST(SweepSpec, InvalidExpandedCaseIsReportedWithItsAxisValuesAndScenePointer) {
  const json doc = sweep_with(json::parse(R"([{"path": "/deck/surface/aperture_m", "values": [0.005, -1]},
                                               {"path": "/motion/frequency_hz", "values": [20, 25]}])"));
  const SweepSpec spec = parse_sweep(doc, {});  // the sweep itself is well-formed
  const std::vector<Problem> problems = sweep_problems(doc);
  ASSERT_EQ(problems.size(), 2u) << describe(problems);  // aperture -1 at both frequencies
  for (const Problem& p : problems) {
    EXPECT_EQ(p.pointer, "/deck/surface/aperture_m");
    EXPECT_NE(p.context.find(R"("/deck/surface/aperture_m":-1)"), std::string::npos) << p.context;
  }
  EXPECT_NE(problems[0].context.find("case 2"), std::string::npos) << problems[0].context;
  EXPECT_NE(problems[1].context.find("case 3"), std::string::npos) << problems[1].context;
}

TEST(SweepSpec, PhysicsProblemOfAnExpandedCaseIsReported) {
  // dt = 1e-3 s is far above the ~1.4e-4 s contact time of 3 mm spheres at k_n = 1e4 N/m.
  const json doc = sweep_with(json::parse(R"([{"path": "/run/time_step", "values": [{"dt_s": 1e-6}, {"dt_s": 1e-3}]}])"));
  const std::vector<Problem> problems = sweep_problems(doc);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].pointer, "/run/time_step");
  EXPECT_NE(problems[0].context.find("case 1"), std::string::npos);
}

TEST(SweepSpec, EquivalentCasesAreDuplicates) {
  // Different JSON, same scene (min_gap_m spelled out at its default): one case key, so a problem.
  const json doc = sweep_with(json::parse(R"([{"path": "/particles/packing", "values": [
      {"type": "random", "z_max_m": 0.025},
      {"type": "random", "z_max_m": 0.025, "min_gap_m": 5e-5}]}])"));
  ASSERT_NO_THROW(parse_sweep(doc, {}));
  const std::vector<Problem> problems = sweep_problems(doc);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_NE(problems[0].context.find("case 1"), std::string::npos) << problems[0].context;
  EXPECT_NE(problems[0].message.find("case 0"), std::string::npos) << problems[0].message;
}

TEST(SweepSpec, DuplicateValuesAreReportedBeforeExpansion) {
  const json doc = sweep_with(json::parse(R"([{"path": "/motion/amplitude_m", "values": [0.002, 0.0020000000000000000001]}])"));
  std::vector<Problem> problems;
  try {
    parse_sweep(doc, {});
  } catch (const ProblemsError& e) {
    problems = e.problems();
  }
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].pointer, "/axes/0/values/1");
}

TEST(SweepSpec, FitModelsDefaultToTheWholeRegistry) {
  const SweepSpec spec = parse_sweep(sweep_with(json::array()), {});
  ASSERT_EQ(spec.fit_models.size(), fitting::registry().size());
  for (std::size_t i = 0; i < spec.fit_models.size(); ++i) EXPECT_EQ(spec.fit_models[i], fitting::registry()[i].name);
  json doc = sweep_with(json::array());
  doc["fit_models"] = {"weibull", "first_order"};
  EXPECT_EQ(parse_sweep(doc, {}).fit_models, (std::vector<std::string>{"weibull", "first_order"}));
}

TEST(SweepSpec, RecordsForTheQueue) {
  json doc = sweep_with(json::parse(R"([{"path": "/motion/frequency_hz", "values": [20, 25]}])"));
  doc["priority"] = 4;
  doc["max_attempts"] = 2;
  doc["time_limit_s"] = 120;
  doc["fit_models"] = {"first_order"};
  const SweepSpec spec = parse_sweep(doc, {});
  const db::SweepSpec record = to_sweep_record(spec);
  EXPECT_EQ(record.name, "t");
  EXPECT_EQ(record.priority, 4);
  EXPECT_EQ(record.max_attempts, 2);
  EXPECT_EQ(record.time_limit_s, 120.0);
  EXPECT_EQ(record.fit_models_json, R"(["first_order"])");
  // The stored spec is the resolved document: the base fully defaulted, values and seeds written out,
  // and it reads back to the same sweep.
  const json stored = json::parse(record.spec_json);
  EXPECT_EQ(record.spec_json, canonical_dump(resolved_document(spec)));
  EXPECT_EQ(record.spec_sha, sha256_hex(record.spec_json));
  EXPECT_EQ(stored["base"], spec.base_scene);
  EXPECT_EQ(stored["axes"][0]["values"], json({20, 25}));
  EXPECT_EQ(stored["seeds"], json({1}));
  EXPECT_EQ(stored["priority"], 4);
  EXPECT_EQ(stored["time_limit_s"], 120);
  EXPECT_EQ(to_sweep_record(parse_sweep(stored, {})).spec_json, record.spec_json);
  const JobSpec job = expand(spec).at(1);
  const db::NewJob row = to_new_job(job);
  EXPECT_EQ(row.case_key, job.case_key);
  EXPECT_EQ(row.params_json, job.scene_json);
  EXPECT_EQ(json::parse(row.axes_json), json::parse(R"({"/motion/frequency_hz": 25})"));
  EXPECT_EQ(row.seed, 1);
}

class SweepFiles : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(testing::TempDir()) /
           ("jobs_sweep_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_ / "scenes");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SweepFiles, BaseFileIsReadRelativeToTheSweep) {
  std::ofstream(dir_ / "scenes" / "base.json") << example_scene_json().dump(2);
  const json doc = json::parse(R"({"name": "f", "base_file": "scenes/base.json",
                                   "axes": [{"path": "/motion/frequency_hz", "values": [20, 30]}]})");
  const std::vector<JobSpec> jobs = expand(parse_sweep(doc, dir_));
  ASSERT_EQ(jobs.size(), 2u);
  json inline_doc = sweep_with(doc["axes"]);
  EXPECT_EQ(jobs[1].case_key, expand(parse_sweep(inline_doc, {})).at(1).case_key);
}

TEST_F(SweepFiles, ProblemsInTheBaseFileNameTheFile) {
  json scene = example_scene_json();
  scene["deck"]["colour"] = "green";
  std::ofstream(dir_ / "scenes" / "base.json") << scene.dump();
  const json doc = json::parse(R"({"name": "f", "base_file": "scenes/base.json"})");
  const std::vector<Problem> problems = sweep_problems(doc, dir_);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].pointer, "/deck/colour");
  EXPECT_NE(problems[0].context.find("base.json"), std::string::npos);
}

TEST_F(SweepFiles, MissingBaseFileIsReported) {
  const std::vector<Problem> problems = sweep_problems(json::parse(R"({"name": "f", "base_file": "nope.json"})"), dir_);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].pointer, "/base_file");
}

}  // namespace
}  // namespace sievebench::jobs
