// Malformed sweep/scene input through the real `sievebench submit`: every case exits 1, names the
// offending JSON Pointer on stderr, and leaves the database file byte for byte unchanged (or not
// created at all when it did not exist).
#include <gtest/gtest.h>

#include <functional>

#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

struct BadInput {
  std::string name;
  std::string text;     // the sweep file
  std::string pointer;  // expected in the message ("(document)" for the root)
};

nlohmann::json valid_sweep() {
  return {{"name", "bad"},
          {"base", short_scene("s")},
          {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {20, 25}}}}}};
}

std::string edit(const std::function<void(nlohmann::json&)>& f) {
  nlohmann::json d = valid_sweep();
  f(d);
  return d.dump();
}

std::string axis(const nlohmann::json& a) {
  return edit([&](nlohmann::json& d) { d["axes"] = nlohmann::json::array({a}); });
}

std::vector<BadInput> bad_inputs() {
  using J = nlohmann::json;
  return {
      {"syntax", R"({"name": "x",)", "(document)"},
      {"duplicate_key", R"({"name":"a","name":"b","base":{}})", "/name"},
      {"top_level_array", "[1, 2]", "(document)"},
      {"unknown_key", edit([](J& d) { d["colour"] = "red"; }), "/colour"},
      {"name_wrong_type", edit([](J& d) { d["name"] = 5; }), "/name"},
      {"name_empty", edit([](J& d) { d["name"] = ""; }), "/name"},
      {"no_base", edit([](J& d) { d.erase("base"); }), "(document)"},
      {"base_file_missing", edit([](J& d) { d.erase("base"); d["base_file"] = "nope.json"; }), "/base_file"},
      {"axes_not_array", edit([](J& d) { d["axes"] = {{"path", "/x"}}; }), "/axes"},
      {"pointer_to_nothing", axis({{"path", "/motion/speed_hz"}, {"values", {1}}}), "/axes/0/path"},
      {"not_a_pointer", axis({{"path", "motion"}, {"values", {1}}}), "/axes/0/path"},
      {"empty_axis", axis({{"path", "/motion/frequency_hz"}, {"values", J::array()}}), "/axes/0/values"},
      {"duplicate_axis", edit([](J& d) {
         d["axes"] = {{{"path", "/motion/frequency_hz"}, {"values", {20}}},
                      {{"path", "/motion/frequency_hz"}, {"values", {25}}}};
       }), "/axes/1/path"},
      {"axis_value_wrong_type", axis({{"path", "/motion/frequency_hz"}, {"values", {"fast"}}}), "/axes/0/values/0"},
      {"axis_negative_frequency", axis({{"path", "/motion/frequency_hz"}, {"values", {20, -5}}}),
       "/motion/frequency_hz: must be > 0"},
      {"axis_zero_aperture", axis({{"path", "/deck/surface/aperture_m"}, {"values", {0.005, 0}}}),
       "/deck/surface/aperture_m: must be > 0"},
      {"base_negative_aperture", edit([](J& d) { d["base"]["deck"]["surface"]["aperture_m"] = -0.001; }),
       "/base/deck/surface/aperture_m"},
      {"zero_diameter", edit([](J& d) { d["base"]["particles"]["classes"][0]["diameter_m"] = 0; }),
       "/base/particles/classes/0/diameter_m"},
      {"axis_negative_diameter", axis({{"path", "/particles/classes/1/diameter_m"}, {"values", {-0.004}}}),
       "/particles/classes/1/diameter_m: must be > 0"},
      {"absurd_particle_count", edit([](J& d) { d["base"]["particles"]["classes"][0]["count"] = 1000000000; }),
       "/base/particles/classes/0/count"},
      {"negative_count", edit([](J& d) { d["base"]["particles"]["classes"][0]["count"] = -3; }),
       "/base/particles/classes/0/count"},
      {"zero_deck_length", edit([](J& d) { d["base"]["deck"]["length_m"] = 0; }), "/base/deck/length_m"},
      {"restitution_above_one", edit([](J& d) { d["base"]["material"]["particle_particle"]["restitution"] = 1.5; }),
       "/base/material/particle_particle/restitution"},
      {"unknown_scene_key", edit([](J& d) { d["base"]["particles"]["colour"] = "red"; }), "/base/particles/colour"},
      {"zero_max_attempts", edit([](J& d) { d["max_attempts"] = 0; }), "/max_attempts"},
      {"seeds_and_replicates", edit([](J& d) { d["seeds"] = {1}; d["replicates"] = 2; }), "/seeds"},
      {"negative_seed", edit([](J& d) { d["seeds"] = {-1}; }), "/seeds/0"},
      {"negative_time_limit", edit([](J& d) { d["time_limit_s"] = -1; }), "/time_limit_s"},
      {"unknown_mode", edit([](J& d) { d["mode"] = "diagonal"; }), "/mode"},
      {"zip_unequal_axes", edit([](J& d) {
         d["mode"] = "zip";
         d["axes"] = {{{"path", "/motion/frequency_hz"}, {"values", {20, 25}}},
                      {{"path", "/motion/amplitude_m"}, {"values", {0.001}}}};
       }), "/axes/1"},
      {"linspace_zero_points", axis({{"path", "/motion/frequency_hz"}, {"linspace", {{"start", 10}, {"stop", 20}, {"num", 0}}}}),
       "/axes/0/linspace/num"},
      {"unknown_fit_model", edit([](J& d) { d["fit_models"] = {"magic"}; }), "/fit_models/0"},
      {"too_many_jobs", edit([](J& d) {
         d["axes"] = {{{"path", "/motion/frequency_hz"}, {"linspace", {{"start", 10}, {"stop", 40}, {"num", 1000}}}}};
         d["replicates"] = 1000;
       }), "/axes"},
      {"seed_as_axis", axis({{"path", "/run/seed"}, {"values", {1, 2}}}), "/axes/0/path"},
  };
}

TEST(SubmitInput, MalformedInputIsRejectedWithItsPointerAndChangesNothing) {
  Sandbox box;
  const auto cases = bad_inputs();
  ASSERT_GE(cases.size(), 20u);
  // No database yet: a rejected submit must not create one.
  for (const BadInput& c : cases) {
    box.write(c.name + ".json", c.text);
    const auto r = box.run({"submit", c.name + ".json"});
    EXPECT_EQ(r.exit_code, 1) << c.name << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.pointer), std::string::npos) << c.name << ": expected '" << c.pointer << "' in\n" << r.err;
    EXPECT_NE(r.err.find("nothing submitted"), std::string::npos) << c.name;
  }
  EXPECT_FALSE(std::filesystem::exists(box.db()));

  // With a database holding a sweep: byte-for-byte unchanged, no WAL left behind.
  box.write("good.json", valid_sweep().dump());
  ASSERT_EQ(box.run({"submit", "good.json"}).exit_code, 0);
  ASSERT_FALSE(std::filesystem::exists(box.db() + "-wal"));  // the last connection checkpointed it
  const std::string before = box.read("sievebench.db");
  for (const BadInput& c : cases) {
    const auto r = box.run({"submit", c.name + ".json"});
    EXPECT_EQ(r.exit_code, 1) << c.name;
    EXPECT_NE(r.err.find(c.pointer), std::string::npos) << c.name << "\n" << r.err;
  }
  EXPECT_EQ(box.read("sievebench.db"), before);
  EXPECT_FALSE(std::filesystem::exists(box.db() + "-wal"));
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs"), 2);
}

TEST(SubmitInput, UsageErrorsExitTwo) {
  Sandbox box;
  EXPECT_EQ(box.run({"submit"}).exit_code, 2);
  EXPECT_EQ(box.run({"submit", "missing.json"}).exit_code, 2);
  EXPECT_EQ(box.run({"work", "-j", "0"}).exit_code, 2);
  EXPECT_EQ(box.run({"rerun"}).exit_code, 2);
  EXPECT_EQ(box.run({"status", "--format", "xml"}).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(box.db()));
  const auto s = box.run({"status"});
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(s.err.find("no database"), std::string::npos) << s.err;
  EXPECT_FALSE(std::filesystem::exists(box.db()));
}

TEST(SubmitInput, DryRunWritesNothing) {
  Sandbox box;
  box.write("good.json", valid_sweep().dump());
  const auto r = box.run({"submit", "good.json", "--dry-run"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 would be new"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(box.db()));
}

TEST(SubmitInput, EveryCommandHasHelp) {
  Sandbox box;
  for (const char* cmd : {"init", "submit", "work", "worker", "status", "show", "query", "export", "rerun", "cancel",
                          "demo", "scene", "simulate"}) {
    const auto r = box.run({cmd, "--help"});
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << cmd;
  }
  const auto main_help = box.run({"--help"});
  EXPECT_EQ(main_help.out.find("  worker "), std::string::npos) << "worker must be hidden:\n" << main_help.out;
}

}  // namespace
}  // namespace sievebench::testing
