// `sievebench demo` with the real solver (6 points x 2 seeds of the example scene, ~40 s on 2 cores),
// then `rank`: the benchmark prints groups and bootstrap intervals, ranks gaudin_trials and
// power_law beside the other models, and where gaudin_trials fits poorly its message names the
// assumption that fails (its thresholds are the same as for every other model).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

TEST(RankDemo, GroupsIntervalsAndProbabilisticModelsRanked) {
  Sandbox box;
  const auto demo = box.run({"demo", "-j", "2"}, {}, 600);
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  EXPECT_NE(demo.out.find("group 0: "), std::string::npos) << demo.out;
  EXPECT_NE(demo.out.find("mean_rank_ci"), std::string::npos);
  EXPECT_NE(demo.out.find("noise floor"), std::string::npos);

  const auto rank = box.run({"rank", "--format", "json"}, {}, 120);
  ASSERT_EQ(rank.exit_code, 0) << rank.err;
  const nlohmann::json j = nlohmann::json::parse(rank.out);
  EXPECT_EQ(j.at("n_points"), 6);
  EXPECT_EQ(j.at("n_seeds"), 2);
  EXPECT_TRUE(j.at("friedman_p").is_number());
  EXPECT_TRUE(j.at("noise_floor").is_number());
  EXPECT_GT(j.at("noise_floor").get<double>(), 0.0);
  bool gaudin = false, power = false;
  for (const auto& m : j.at("models")) {
    const std::string name = m.at("model");
    ASSERT_TRUE(m.at("mean_rank_ci").is_array());
    ASSERT_EQ(m.at("mean_rank_ci").size(), 2u);
    EXPECT_LE(m.at("mean_rank_ci")[0].get<double>(), m.at("mean_rank").get<double>()) << name;
    EXPECT_GE(m.at("mean_rank_ci")[1].get<double>(), m.at("mean_rank").get<double>()) << name;
    EXPECT_TRUE(m.at("win_rate_ci").is_array());
    EXPECT_TRUE(m.at("group").is_number_integer());
    EXPECT_TRUE(m.contains("cross_seed_error"));
    EXPECT_TRUE(m.contains("error_over_noise_floor"));
    if (name == "gaudin_trials" || name == "power_law") {
      EXPECT_EQ(m.at("blocks"), j.at("n_blocks")) << name;  // ranked in every block
      EXPECT_TRUE(m.at("cross_seed_error").is_number()) << name;
      (name == "gaudin_trials" ? gaudin : power) = true;
    }
  }
  EXPECT_TRUE(gaudin);
  EXPECT_TRUE(power);
  ASSERT_TRUE(j.at("by_parameter").is_array());
  EXPECT_FALSE(j.at("by_parameter").empty());

  // Every gaudin_trials fit that is not ok says which assumption fails, or is at a bound.
  const auto bad = box.scalar(
      "SELECT count(*) FROM fits WHERE model = 'gaudin_trials' AND status NOT IN ('ok', 'at_bound') "
      "AND message NOT LIKE 'assumption fails:%'");
  EXPECT_EQ(bad, 0);

  const auto csv = box.run({"rank", "--format", "csv"}, {}, 120);
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  // One table per CSV: by default every section with a `section` column (`--table` picks one
  // section with its own columns, tests/cli/output_test.cpp).
  EXPECT_EQ(csv.out.rfind("section,parameter,value,", 0), 0u) << csv.out.substr(0, 200);
  EXPECT_EQ(csv.out.find("\n\n"), std::string::npos);  // one table
  for (const char* section : {"\nsummary,", "\nmodel,", "\nparameter_spread,", "\nnoise_floor,"})
    EXPECT_NE(csv.out.find(section), std::string::npos) << section;
}

}  // namespace
}  // namespace sievebench::testing
