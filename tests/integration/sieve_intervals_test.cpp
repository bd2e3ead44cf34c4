// Sieve-interval curves end to end through the queue: a tiny real sweep whose fines class has a
// uniform diameter distribution and whose scene asks for /output/sieve_intervals_m, through
// `submit`, `work` (run, store, fit) and `rank --scope intervals`. Checks that the interval curves
// are stored and add up to their class at every sample, that every interval that can pass is
// fitted with every model (the joint one once), that intervals without mass or above the aperture
// get no fit row, and that the default `rank` output does not show intervals.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "jobs/documents/example_scene.h"
#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

// 24 fines uniform in [2, 4) mm and 4 coarse 7 mm particles on the example's 5 mm punched plate;
// 0.1 s settling, 0.2 s vibration (21 samples); 2 seeds. Edges 2, 3, 4, 6, 8 mm: fines in
// [2, 3) and [3, 4), coarse in [6, 8) (cannot pass), every other (class, interval) empty.
nlohmann::json interval_sweep() {
  nlohmann::json base = jobs::example_scene_json();
  base["particles"]["classes"] = {
      {{"name", "fines"},
       {"count", 24},
       {"diameter", {{"distribution", "uniform"}, {"min_m", 0.002}, {"max_m", 0.004}, {"basis", "number"}}}},
      {{"name", "coarse"}, {"diameter_m", 0.007}, {"count", 4}}};
  base["output"] = {{"sieve_intervals_m", {0.002, 0.003, 0.004, 0.006, 0.008}}};
  base["run"]["settle_time_s"] = 0.1;
  base["run"]["simulated_time_s"] = 0.2;
  return {{"name", "iv"},
          {"base", base},
          {"axes", nlohmann::json::array()},
          {"replicates", 2},
          {"max_attempts", 1},
          {"fit_models", {"first_order", "gaudin_trials"}}};
}

TEST(IntegrationSieveIntervals, StoredFittedAndRankedThroughTheQueue) {
  Sandbox box;
  box.write("sweep.json", interval_sweep().dump());
  const auto sub = box.run({"submit", "sweep.json"});
  ASSERT_EQ(sub.exit_code, 0) << sub.err;
  const auto w = box.run({"work", "-j", "2", "--quiet"}, {}, 120);
  ASSERT_EQ(w.exit_code, 0) << w.err;
  ASSERT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 2);

  // 2 classes x 4 intervals per run, 21 samples each.
  EXPECT_EQ(box.scalar("SELECT count(*) FROM sieve_intervals"), 2 * 2 * 4);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM interval_samples"), 2 * 2 * 4 * 21);
  EXPECT_EQ(box.scalar("SELECT sum(initial_count) FROM sieve_intervals WHERE size_class = 0"), 2 * 24);
  EXPECT_EQ(box.scalar("SELECT sum(initial_count) FROM sieve_intervals WHERE size_class = 1 AND lower_m = 0.006"),
            2 * 4);
  // The intervals add up to their class at every sample: counts exactly, masses to 1e-9 relative
  // (sums of the same particle masses in another order).
  const std::string sums =
      " FROM residual_samples rs JOIN (SELECT s.run_id, i.size_class, s.t_s, sum(s.count) AS n, sum(s.mass_kg) AS m"
      " FROM interval_samples s JOIN sieve_intervals i ON i.run_id = s.run_id AND i.interval = s.interval"
      " GROUP BY s.run_id, i.size_class, s.t_s) x ON x.run_id = rs.run_id AND x.size_class = rs.size_class"
      " AND x.t_s = rs.t_s";
  EXPECT_EQ(box.scalar("SELECT count(*)" + sums), 2 * 2 * 21);
  EXPECT_EQ(box.scalar("SELECT count(*)" + sums + " WHERE x.n <> rs.count OR abs(x.m - rs.mass_kg) > 1e-9 * rs.mass_kg"),
            0);

  // Fitted by the workers: per run the two fines intervals with first_order and all of them at once
  // with gaudin_trials (interval -1); the empty and the coarse intervals get no row.
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs WHERE fits_pending = 1"), 0);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM interval_fits"), 2 * 3);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM interval_fits WHERE model = 'gaudin_trials' AND interval = -1"), 2);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM v_interval_fits WHERE model = 'first_order' AND class_name = 'fines'"
                       " AND lower_m < 0.0045"),
            2 * 2);
  EXPECT_EQ(box.text("SELECT group_concat(DISTINCT json_extract(f.extra_json, '$.curve_label')) FROM"
                     " (SELECT extra_json FROM interval_fits WHERE model = 'first_order' ORDER BY interval) f"),
            "fines[2-3 mm],fines[3-4 mm]");
  // Class fits as always: fines and the undersize with first_order, gaudin_trials once per run.
  EXPECT_EQ(box.scalar("SELECT count(*) FROM fits"), 2 * 3);

  // A second fit pass has nothing to do.
  const auto fit = box.run({"fit"}, {}, 60);
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM interval_fits"), 2 * 3);

  const auto rank = box.run({"rank", "--scope", "intervals", "--format", "json"}, {}, 60);
  ASSERT_EQ(rank.exit_code, 0) << rank.err;
  const nlohmann::json j = nlohmann::json::parse(rank.out);
  EXPECT_EQ(j.at("n_blocks"), 2);  // 1 point x the two fines intervals
  std::set<std::string> curves;
  for (const auto& n : j.at("noise_floor_blocks")) curves.insert(n.at("curve").get<std::string>());
  EXPECT_EQ(curves, (std::set<std::string>{"fines[2-3 mm]", "fines[3-4 mm]"}));

  // Without interval fits (a sweep of plain classes) the request is a clear error.
  Sandbox plain;
  nlohmann::json sweep = interval_sweep();
  sweep["base"].erase("output");
  sweep["base"]["particles"]["classes"][0] = {{"name", "fines"}, {"diameter_m", 0.003}, {"count", 24}};
  plain.write("sweep.json", sweep.dump());
  ASSERT_EQ(plain.run({"submit", "sweep.json"}).exit_code, 0);
  ASSERT_EQ(plain.run({"work", "-j", "2", "--quiet"}, {}, 120).exit_code, 0);
  const auto none = plain.run({"rank", "--scope", "intervals"}, {}, 60);
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.err.find("no sieve-interval fits to rank"), std::string::npos) << none.err;
  EXPECT_EQ(plain.scalar("SELECT count(*) FROM sieve_intervals"), 0);

  const auto by_class = box.run({"rank", "--format", "json"}, {}, 60);
  ASSERT_EQ(by_class.exit_code, 0) << by_class.err;
  EXPECT_EQ(by_class.out.find("mm]"), std::string::npos);
}

}  // namespace
}  // namespace sievebench::testing
