// What a person sees from the `sievebench` binary, one test per reported defect: numbers in tables
// and CSV, table width, one table per CSV, --help text, the dry-run case list, `show` sections and
// times, `scene --job`, sanity warnings, `study` on a physical sweep, `work` progress from per-job
// progress. Each test reproduces the defect's situation and checks the fixed output.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Display width of a UTF-8 line (code points; the tables hold ASCII and a few symbols).
std::size_t width(const std::string& line) {
  std::size_t n = 0;
  for (unsigned char c : line) n += (c & 0xC0) != 0x80;
  return n;
}

class CliOutput : public ::testing::Test {
 protected:
  // A sweep of 2 x 2 points x `seeds` seeds over the example scene with awkward numbers: a dt/t_c of
  // 0.025 (not exactly representable) and a frequency of 20.123456789 Hz.
  // `output_interval_s` > 0 replaces the scene's 10 ms (6 samples in 0.05 s: too few for any fit,
  // which needs >= 8 distinct samples, fitting/fit.cpp).
  void submit(const std::string& name = "out", int seeds = 1, double output_interval_s = 0.0) {
    nlohmann::json base = short_scene(name);
    if (output_interval_s > 0.0) base["run"]["output_interval_s"] = output_interval_s;
    nlohmann::json sweep = {{"name", name},
                            {"base", base},
                            {"axes",
                             {{{"path", "/run/time_step/fraction_of_contact_time"}, {"values", {0.025, 0.05}}},
                              {{"path", "/motion/frequency_hz"}, {"values", {20.123456789, 25}}}}},
                            {"replicates", seeds}};
    box_.write(name + ".json", sweep.dump());
    const auto r = box_.run({"submit", name + ".json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  Sandbox box_;
};

// `--format ENUM:value in {csv->1,json->2,table->0} OR {1,2,0}` in every --help.
TEST_F(CliOutput, HelpReadsFormatTableCsvJson) {
  for (const char* cmd : {"query", "status", "rank", "study", "show"}) {
    const auto r = box_.run({cmd, "--help"});
    ASSERT_EQ(r.exit_code, 0) << cmd;
    EXPECT_TRUE(contains(r.out, "--format table|csv|json")) << cmd << ":\n" << r.out;
    EXPECT_FALSE(contains(r.out, "ENUM")) << cmd << ":\n" << r.out;
    EXPECT_FALSE(contains(r.out, "->")) << cmd << ":\n" << r.out;
    EXPECT_TRUE(contains(r.out, "--wide")) << cmd;
  }
}

// Tables printed 10 significant digits, CSV 17 (0.025000000000000001).
TEST_F(CliOutput, TablesShowFourDigitsCsvAndJsonTheShortestExactForm) {
  submit();
  const auto csv = box_.run({"query", "--format", "csv"});
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_TRUE(contains(csv.out, ",0.025,")) << csv.out;
  EXPECT_TRUE(contains(csv.out, ",20.123456789,")) << csv.out;
  EXPECT_FALSE(contains(csv.out, "0.025000000000000001")) << csv.out;
  const auto json = box_.run({"query", "--format", "json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_TRUE(contains(json.out, "20.123456789")) << json.out;
  EXPECT_TRUE(contains(json.out, "0.025")) << json.out;
  const auto table = box_.run({"query", "--wide"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_TRUE(contains(table.out, "20.12 ")) << table.out;
  EXPECT_FALSE(contains(table.out, "20.123")) << table.out;
  EXPECT_TRUE(contains(table.out, "0.025")) << table.out;
}

// `rank` lines were 191 characters wide: tables wrap at 120 unless --wide.
TEST_F(CliOutput, TablesFit120ColumnsUnlessWide) {
  submit();
  const auto wide = box_.run({"query", "--wide"});
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  std::size_t widest = 0;
  for (const std::string& l : lines_of(wide.out)) widest = std::max(widest, width(l));
  ASSERT_GT(widest, 120u) << "the test needs a table wider than 120 columns:\n" << wide.out;
  const auto fit = box_.run({"query"});
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  for (const std::string& l : lines_of(fit.out)) EXPECT_LE(width(l), 120u) << l;
  // Nothing is lost: every column name appears, and each block repeats the first column (job id).
  std::size_t blocks = 0, job4 = 0;
  for (const std::string& l : lines_of(fit.out)) {
    blocks += l.rfind("job ", 0) == 0;
    job4 += l.rfind("4 ", 0) == 0;
  }
  EXPECT_GE(blocks, 2u) << fit.out;
  EXPECT_EQ(job4, blocks) << fit.out;
  for (const char* column : {"job", "sweep", "state", "seed", "fraction_of_contact_time", "frequency_hz",
                             "final_remaining_fraction", "n_fits"}) {
    EXPECT_TRUE(contains(fit.out, column)) << column;
  }
}

// `submit --dry-run` counted the jobs but did not list them.
TEST_F(CliOutput, DryRunListsEveryCase) {
  nlohmann::json sweep = {{"name", "dry"},
                          {"base", short_scene("dry")},
                          {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {20, 30}}}}},
                          {"seeds", {7, 8}}};
  box_.write("dry.json", sweep.dump());
  const auto r = box_.run({"submit", "dry.json", "--dry-run"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::regex row(R"(^(\d+)\s+(20|30)\s+([78])\s+new\s+([0-9a-f]{64})\s*$)");
  std::set<std::string> keys, points;
  for (const std::string& l : lines_of(r.out)) {
    std::smatch m;
    if (!std::regex_match(l, m, row)) continue;
    keys.insert(m[4]);
    points.insert(m[2].str() + "/" + m[3].str());
  }
  EXPECT_EQ(keys.size(), 4u) << r.out;
  EXPECT_EQ(points, (std::set<std::string>{"20/7", "20/8", "30/7", "30/8"})) << r.out;
  EXPECT_FALSE(std::filesystem::exists(box_.db()));  // still writes nothing
}

// `rank --format csv` stacked two different tables in one CSV. Also: two sweeps of different base
// scenes with the same axis values are told apart in rank's point labels (by sweep name).
TEST_F(CliOutput, RankCsvIsOneTable) {
  // 11 samples per curve so that the models are fitted (the parameter_spread table has rows).
  submit("rk", 2, 0.005);
  nlohmann::json other_base = short_scene("rk");
  other_base["run"]["output_interval_s"] = 0.005;
  nlohmann::json other = {{"name", "rk-b"},
                          {"base", other_base},
                          {"axes",
                           {{{"path", "/run/time_step/fraction_of_contact_time"}, {"values", {0.025, 0.05}}},
                            {{"path", "/motion/frequency_hz"}, {"values", {20.123456789, 25}}}}},
                          {"replicates", 2}};
  other["base"]["deck"]["surface"]["aperture_m"] = 0.0055;  // another base scene, the same axes
  box_.write("rk-b.json", other.dump());
  ASSERT_EQ(box_.run({"submit", "rk-b.json"}).exit_code, 0);
  const auto w = box_.run({"work", "-j", "2", "--quiet"}, kFakeEnv, 120);
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto noise = box_.run({"rank", "--format", "csv", "--table", "noise_floor"});
  ASSERT_EQ(noise.exit_code, 0) << noise.err;
  EXPECT_TRUE(contains(noise.out, ",rk: frequency_hz=25 fraction_of_contact_time=0.025,")) << noise.out;
  EXPECT_TRUE(contains(noise.out, ",rk-b: frequency_hz=25 fraction_of_contact_time=0.025,")) << noise.out;
  for (const char* table : {"models", "summary", "parameter_spread", "noise_floor"}) {
    const auto r = box_.run({"rank", "--format", "csv", "--table", table});
    ASSERT_EQ(r.exit_code, 0) << table << ": " << r.err;
    const std::vector<std::string> lines = lines_of(r.out);
    ASSERT_GE(lines.size(), 2u) << table << ":\n" << r.out;
    EXPECT_EQ(lines[0].rfind("parameter,value,", 0), 0u) << lines[0];
    const auto fields = [](const std::string& l) {  // the numbers and names here hold no quotes
      return std::count(l.begin(), l.end(), ',');
    };
    for (const std::string& l : lines) {
      EXPECT_FALSE(l.empty()) << table << ": a blank line separates stacked tables";
      if (l.find('"') == std::string::npos) {
        EXPECT_EQ(fields(l), fields(lines[0])) << table << ": " << l;
      }
    }
  }
  EXPECT_EQ(box_.run({"rank", "--format", "csv", "--table", "nope"}).exit_code, 2);
  // Without --table: every section in one table, told apart by the `section` column.
  const auto all = box_.run({"rank", "--format", "csv"});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  const std::vector<std::string> all_lines = lines_of(all.out);
  ASSERT_GE(all_lines.size(), 5u) << all.out;
  EXPECT_EQ(all_lines[0].rfind("section,parameter,value,", 0), 0u) << all_lines[0];
  std::set<std::string> sections;
  for (std::size_t k = 1; k < all_lines.size(); ++k) {
    ASSERT_FALSE(all_lines[k].empty()) << "a blank line separates stacked tables";
    sections.insert(all_lines[k].substr(0, all_lines[k].find(',')));
  }
  EXPECT_EQ(sections, (std::set<std::string>{"summary", "model", "parameter_spread", "noise_floor"}));

  // `fit` printed one line per run and no ETA: now one progress line (on a terminal) and a summary;
  // --verbose keeps the per-run lines.
  const auto quiet = box_.run({"fit", "--refit"}, {}, 300);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(lines_of(quiet.out).size(), 1u) << quiet.out;
  EXPECT_EQ(quiet.out.rfind("fit: 16 runs,", 0), 0u) << quiet.out;
  const auto verbose = box_.run({"fit", "--refit", "--verbose"}, {}, 300);
  ASSERT_EQ(verbose.exit_code, 0) << verbose.err;
  EXPECT_EQ(lines_of(verbose.out).size(), 17u) << verbose.out;
  const std::string shell = "cd '" + box_.dir() + "' && timeout 300 script -q -e -c '" + std::string(SIEVEBENCH_EXE) +
                            " fit --refit' '" + box_.path("fit.typescript") + "' >'" + box_.path("fit.out") + "' 2>&1";
  ASSERT_EQ(std::system(shell.c_str()), 0);
  const std::string tty = box_.read("fit.typescript");
  EXPECT_TRUE(std::regex_search(tty, std::regex(R"(fit \[#*\.*\] \d+% (ETA \d+ s )?\d+/16 runs)"))) << tty;
  EXPECT_EQ(tty.find("run 1:"), std::string::npos) << tty;
}

// `show` printed raw Unix times and the run as one JSON blob; there was no way to get a job's scene.
TEST_F(CliOutput, ShowHasSectionsAndIsoTimesAndSceneJobPrintsTheScene) {
  submit("sh");
  const auto w = box_.run({"work", "-j", "1", "--quiet", "--max-jobs", "1"}, kFakeEnv, 120);
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto r = box_.run({"show", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(created_at: \d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)"))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ\s+\d{4}-\d\d-\d\dT)"))) << r.out;
  for (const char* section : {"job 1\n", "\nattempts:\n", "\nrun:\n", "  stop_reason: "})
    EXPECT_TRUE(contains(r.out, section)) << section << "\n" << r.out;
  EXPECT_FALSE(std::regex_search(r.out, std::regex(R"(\b1[6-9]\d{8}\.\d)"))) << "a raw Unix time:\n" << r.out;
  const auto scene = box_.run({"scene", "--job", "1"});
  ASSERT_EQ(scene.exit_code, 0) << scene.err;
  EXPECT_EQ(nlohmann::json::parse(scene.out), nlohmann::json::parse(box_.text("SELECT params_json FROM jobs WHERE id = 1")));
  const auto missing = box_.run({"scene", "--job", "99"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_TRUE(contains(missing.err, "no job 99")) << missing.err;
}

// A deck path of 20 % of the deck length and a very soft contact passed `scene --check` silently.
TEST_F(CliOutput, SanityWarningsReachSceneCheckDryRunAndSimulate) {
  nlohmann::json s = short_scene("warn");
  const double length_m = s["deck"]["length_m"].get<double>();
  s["motion"]["amplitude_m"] = 0.2 * length_m;  // warning (>= 10 %), not an error (< 50 %)
  s["motion"]["frequency_hz"] = 2.0;           // keep the throw number modest
  s["material"]["particle_particle"].erase("normal_stiffness_n_per_m");
  s["material"]["particle_particle"]["collision_time_s"] = 0.01;  // soft: overlap >> 5 % of the radius
  box_.write("warn.json", s.dump());
  const auto check = box_.run({"scene", "--check", "warn.json"});
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_TRUE(contains(check.err, "warning: warn.json: /motion/amplitude_m: ")) << check.err;
  EXPECT_TRUE(contains(check.err, "warning: warn.json: /material/particle_particle/collision_time_s: overlap up to"))
      << check.err;
  box_.write("ok.json", short_scene("ok").dump());  // control: the example scene warns of nothing
  const auto quiet = box_.run({"scene", "--check", "ok.json"});
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
  nlohmann::json sweep = {{"name", "warn"}, {"base", s}, {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {2, 3}}}}}};
  box_.write("sweep.json", sweep.dump());
  const auto dry = box_.run({"submit", "sweep.json", "--dry-run"});
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_TRUE(contains(dry.err, "warning: {\"/motion/frequency_hz\":2}: /motion/amplitude_m: ")) << dry.err;
  const auto sim = box_.run({"simulate", "warn.json", "--quiet"}, {}, 300);
  EXPECT_TRUE(contains(sim.err, "warning: warn.json: /motion/amplitude_m: ")) << sim.err;
}

// `study` on a sweep over physical parameters took one operating point as the reference.
TEST_F(CliOutput, StudyOnAPhysicalSweepIsAnError) {
  nlohmann::json sweep = {{"name", "phys"},
                          {"base", short_scene("phys")},
                          {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {20, 30}}}}}};
  box_.write("phys.json", sweep.dump());
  ASSERT_EQ(box_.run({"submit", "phys.json"}).exit_code, 0);
  const auto r = box_.run({"study", "phys"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "is not a study")) << r.err;
  EXPECT_TRUE(contains(r.err, "/motion/frequency_hz")) << r.err;
}

// The `work` bar counted finished jobs only: one long job sat at 0 % with no ETA. Run under a
// pseudo-terminal (script(1)) so the progress line is drawn; one job sleeping 6 s with a 3 s lease
// (heartbeat with its progress every 1 s) must show a percentage above 0 while 0/1 jobs are done.
TEST_F(CliOutput, WorkProgressCountsTheRunningJobsProgress) {
  nlohmann::json sweep = {{"name", "slow"}, {"base", short_scene("slow fake:sleep=6")}};
  box_.write("slow.json", sweep.dump());
  ASSERT_EQ(box_.run({"submit", "slow.json"}).exit_code, 0);
  const std::string cmd = std::string("SIEVEBENCH_TEST_FAKE_SOLVER=1 ") + SIEVEBENCH_EXE + " work -j 1 --lease-s 3";
  const std::string shell = "cd '" + box_.dir() + "' && timeout 60 script -q -e -c \"" + cmd + "\" '" +
                            box_.path("typescript.txt") + "' >'" + box_.path("script.out") + "' 2>&1";
  [[maybe_unused]] const int rc = std::system(shell.c_str());  // work's exit code: not the point here
  const std::string out = box_.read("typescript.txt");
  const std::regex partial(R"(work \[#*\.*\] ([1-9]\d?)% ETA \d+ s 0/1 jobs)");
  EXPECT_TRUE(std::regex_search(out, partial)) << out;
}

}  // namespace
}  // namespace sievebench::testing
