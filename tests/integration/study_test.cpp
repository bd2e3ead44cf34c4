// `sievebench study` end to end on a tiny real sweep: the real solver, `work -j 2`, then the study
// in csv and json. The accuracy numbers are recomputed here from the stored residual samples with
// plain SQL (same output grid for all runs, so sample i of every run is at the same time up to
// rounding) as an independent check of the loading and averaging path.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

const std::string kAxis = "/run/time_step/fraction_of_contact_time";

// 30 particles, 0.1 s settling, 0.2 s vibration (21 samples per class); dt/t_c in {0.02, 0.05, 0.2}
// and 3.0 (dt three times the contact time, allowed by allow_unsafe_time_step: overlaps explode and
// the solver ends the run as unstable), 2 seeds each.
nlohmann::json study_sweep() {
  nlohmann::json base = jobs::example_scene_json();
  base["particles"]["classes"] = {{{"name", "fines"}, {"diameter_m", 0.003}, {"count", 20}},
                                  {{"name", "near"}, {"diameter_m", 0.0045}, {"count", 8}},
                                  {{"name", "over"}, {"diameter_m", 0.007}, {"count", 2}}};
  base["run"]["settle_time_s"] = 0.1;
  base["run"]["simulated_time_s"] = 0.2;
  base["run"]["allow_unsafe_time_step"] = true;
  return {{"name", "dt-study"},
          {"base", base},
          {"axes", {{{"path", kAxis}, {"values", {0.02, 0.05, 0.2, 3.0}}}}},
          {"replicates", 2},
          {"max_attempts", 1},
          {"fit_models", {"first_order"}}};
}

// setting value -> class -> sample index -> mean over the setting's seeds of R.
using Means = std::map<double, std::map<int, std::vector<double>>>;

Means means_from_db(const Sandbox& box) {
  db::Connection c = box.connect();
  db::Statement s = c.prepare(
      "SELECT json_extract(j.axes_json, '$.\"" + kAxis + "\"'), j.id, rs.size_class, rs.mass_kg / sc.initial_mass_kg"
      " FROM jobs j JOIN runs r ON r.job_id = j.id JOIN residual_samples rs ON rs.run_id = r.id"
      " JOIN size_classes sc ON sc.run_id = r.id AND sc.size_class = rs.size_class"
      " WHERE j.state = 'done' ORDER BY j.id, rs.size_class, rs.t_s");
  std::map<double, std::map<int, std::vector<double>>> sum;
  std::map<double, std::map<int, std::map<std::int64_t, std::size_t>>> seen;  // per job: next index
  std::map<double, std::set<std::int64_t>> jobs;
  while (s.step()) {
    const double v = s.column_double(0);
    const std::int64_t job = s.column_int64(1);
    const int k = s.column_int(2);
    std::size_t& i = seen[v][k][job];
    std::vector<double>& acc = sum[v][k];
    if (acc.size() <= i) acc.resize(i + 1, 0.0);
    acc[i++] += s.column_double(3);
    jobs[v].insert(job);
  }
  for (auto& [v, by_class] : sum) {
    for (auto& [k, acc] : by_class) {
      for (double& x : acc) x /= static_cast<double>(jobs[v].size());
    }
  }
  return sum;
}

double max_abs_delta(const std::map<int, std::vector<double>>& a, const std::map<int, std::vector<double>>& ref) {
  double worst = 0.0;
  for (const auto& [k, r] : ref) {
    const std::vector<double>& x = a.at(k);
    for (std::size_t i = 0; i < std::min(x.size(), r.size()); ++i) worst = std::max(worst, std::fabs(x[i] - r[i]));
  }
  return worst;
}

TEST(IntegrationStudy, TinyTimeStepStudyReferenceVerdictsAndErrors) {
  Sandbox box;
  box.write("sweep.json", study_sweep().dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const auto w = box.run({"work", "-j", "2", "--quiet"}, {}, 120);
  ASSERT_EQ(w.exit_code, 0) << w.err;
  ASSERT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 6);
  ASSERT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'failed' AND failure_class = 'unstable'"), 2);

  const auto j = box.run({"study", "dt-study", "--format", "json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json study = nlohmann::json::parse(j.out);
  // Auto reference: the smallest dt/t_c does the most particle-steps.
  EXPECT_EQ(study["reference"], (nlohmann::json{{kAxis, 0.02}}));
  ASSERT_TRUE(study["reference_noise"].is_number());
  // Two seeds of a chaotic 30-particle bed differ, but a residual fraction stays in [0, 1].
  EXPECT_GT(study["reference_noise"].get<double>(), 0.0);
  EXPECT_LE(study["reference_noise"].get<double>(), 1.0);
  ASSERT_EQ(study["settings"].size(), 4u);

  const Means means = means_from_db(box);
  std::map<double, std::string> verdict;
  for (const nlohmann::json& s : study["settings"]) {
    const double v = s[kAxis].get<double>();
    verdict[v] = s["verdict"].get<std::string>();
    if (v == 3.0) {
      EXPECT_EQ(s["n_unstable"], 2);
      EXPECT_EQ(s["n_done"], 0);
      EXPECT_TRUE(s["max_abs_delta_r"].is_null());
      EXPECT_NE(s["failure_message"].get<std::string>(), "");
      EXPECT_FALSE(s["pareto"].get<bool>());
      continue;
    }
    EXPECT_EQ(s["n_done"], 2);
    ASSERT_TRUE(s["max_abs_delta_r"].is_number()) << s.dump();
    ASSERT_TRUE(s["median_cpu_s"].is_number());
    EXPECT_GT(s["median_cpu_s"].get<double>(), 0.0);
    EXPECT_GT(s["median_particle_steps_per_s"].get<double>(), 0.0);
    // Independent recomputation from the samples: only rounding of the averages (and of the sample
    // times, ~1e-17 s apart between settings) separates the two, so 1e-9 is generous.
    EXPECT_NEAR(s["max_abs_delta_r"].get<double>(), max_abs_delta(means.at(v), means.at(0.02)), 1e-9) << v;
    if (v != 0.02) {
      EXPECT_GT(s["max_abs_delta_r"].get<double>(), 0.0);
      EXPECT_LE(s["max_abs_delta_r"].get<double>(), 1.0);
      EXPECT_EQ(s["verdict"], s["max_abs_delta_r"].get<double>() > 0.02 ? "wrong" : "ok");
    }
    // t50/t90 errors exist only where a class of both curves reaches 1 - x within 0.2 s (null
    // otherwise); where they exist they are finite, >= 0, and 0 for the reference itself.
    for (const char* key : {"t50_rel_err", "t90_rel_err"}) {
      if (!s[key].is_number()) continue;
      EXPECT_TRUE(std::isfinite(s[key].get<double>())) << key;
      EXPECT_GE(s[key].get<double>(), 0.0) << key;
      if (v == 0.02) {
        EXPECT_EQ(s[key].get<double>(), 0.0) << key;
      }
    }
  }
  EXPECT_EQ(verdict[0.02], "reference");
  EXPECT_EQ(verdict[3.0], "unstable");

  // csv: one row per setting with unit-carrying columns; the header line names the reference.
  const auto c = box.run({"study", "dt-study", "--format", "csv", "--tolerance", "1"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  std::istringstream lines(c.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, kAxis + ",n_runs,n_done,n_unstable,n_failed,dt_s,median_cpu_s,median_wall_s,median_particle_steps,"
                            "median_particle_steps_per_s,median_sphere_steps,max_abs_delta_r,t50_rel_err,t90_rel_err,verdict,pareto");
  int rows = 0, ok = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    ++rows;
    if (line.find(",ok,") != std::string::npos) ++ok;
  }
  EXPECT_EQ(rows, 4);
  EXPECT_EQ(ok, 2);  // tolerance 1 admits every finite |dR| of a fraction
  EXPECT_NE(c.err.find("reference: " + kAxis + " = 0.02"), std::string::npos) << c.err;

  // Explicit reference by the axis's last token.
  const auto e = box.run({"study", "dt-study", "--format", "json", "--reference", "fraction_of_contact_time=0.05"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(nlohmann::json::parse(e.out)["reference"], (nlohmann::json{{kAxis, 0.05}}));

  // Errors: unknown sweep 1, unusable reference 1, malformed flag 2.
  const auto u = box.run({"study", "no-such-sweep"});
  EXPECT_EQ(u.exit_code, 1);
  EXPECT_NE(u.err.find("no-such-sweep"), std::string::npos);
  EXPECT_EQ(box.run({"study", "dt-study", "--reference", kAxis + "=3"}).exit_code, 1);  // no done run
  EXPECT_EQ(box.run({"study", "dt-study", "--reference", "oops"}).exit_code, 2);
  EXPECT_EQ(box.run({"study"}).exit_code, 2);
}

}  // namespace
}  // namespace sievebench::testing
