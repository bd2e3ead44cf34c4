// Designs of experiments (jobs/documents/design.h): Latin hypercube strata, Sobol' points against published
// values and their net property, discrepancy against random points, reproducibility, and design
// sweep documents (values, problems with their pointers, resubmission).
#include "jobs/documents/design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "db/job_listing.h"
#include "db/sqlite.h"
#include "jobs/documents/example_scene.h"
#include "jobs/io/problem.h"
#include "jobs/execution/submit.h"
#include "jobs/documents/sweep_spec.h"
#include "tests/db/temp_db.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

TEST(Design, LatinHypercubeHasOneSamplePerStratumPerAxis) {
  for (std::size_t n : {1u, 7u, 64u, 2500u}) {  // 2500 > kMaxMaximinPoints: the plain design
    const auto p = latin_hypercube(n, 3, 42);
    ASSERT_EQ(p.size(), n);
    for (std::size_t a = 0; a < 3; ++a) {
      std::vector<int> count(n, 0);
      for (const auto& x : p) {
        ASSERT_GE(x[a], 0.0);
        ASSERT_LT(x[a], 1.0);
        ++count[static_cast<std::size_t>(std::floor(x[a] * static_cast<double>(n)))];
      }
      EXPECT_TRUE(std::all_of(count.begin(), count.end(), [](int c) { return c == 1; })) << "n " << n << " axis " << a;
    }
  }
}

TEST(Design, SeedsReproduceAndDifferentSeedsDiffer) {
  EXPECT_EQ(latin_hypercube(20, 2, 7), latin_hypercube(20, 2, 7));
  EXPECT_NE(latin_hypercube(20, 2, 7), latin_hypercube(20, 2, 8));
  EXPECT_EQ(sobol_points(16, 3, 7), sobol_points(16, 3, 7));
  EXPECT_NE(sobol_points(16, 3, 7), sobol_points(16, 3, 8));
}

// First points of the Sobol' sequence with the Joe-Kuo direction numbers in Gray-code order (as
// printed by Joe & Kuo's reference program sobol.cc for D = 3).
TEST(Design, SobolMatchesPublishedPoints) {
  const std::vector<std::vector<double>> expected = {{0, 0, 0},          {0.5, 0.5, 0.5},       {0.75, 0.25, 0.25},
                                                     {0.25, 0.75, 0.75}, {0.375, 0.375, 0.625}, {0.875, 0.875, 0.125},
                                                     {0.625, 0.125, 0.875}, {0.125, 0.625, 0.375}};
  EXPECT_EQ(sobol_points_unscrambled(8, 3), expected);
}

// (t, m, s)-net property in the first two dimensions (t = 0): the first 2^m points put exactly one
// point in every elementary box of volume 2^-m, for the unscrambled and the digitally shifted set.
TEST(Design, SobolFirstTwoDimensionsAreZeroNets) {
  const int m = 6;
  const std::size_t n = std::size_t{1} << m;
  for (const auto& pts : {sobol_points_unscrambled(n, 2), sobol_points(n, 2, 99)}) {
    for (int k = 0; k <= m; ++k) {
      std::set<std::pair<long, long>> boxes;
      for (const auto& x : pts) {
        boxes.insert({static_cast<long>(std::floor(x[0] * std::ldexp(1.0, k))),
                      static_cast<long>(std::floor(x[1] * std::ldexp(1.0, m - k)))});
      }
      EXPECT_EQ(boxes.size(), n) << "k " << k;
    }
  }
}

// Centred L2 discrepancy against 50 sets of iid uniform points of the same size: the shifted Sobol'
// set must beat every one of them and a quarter of their median; the maximin LHS their median.
TEST(Design, LowDiscrepancyAgainstRandomPoints) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t d : {2u, 5u}) {
    const std::size_t n = 64;
    std::vector<double> random_cd;
    for (int rep = 0; rep < 50; ++rep) {
      std::vector<std::vector<double>> p(n, std::vector<double>(d));
      for (auto& x : p) {
        for (auto& v : x) v = u(rng);
      }
      random_cd.push_back(centred_l2_discrepancy_squared(p));
    }
    std::sort(random_cd.begin(), random_cd.end());
    const double sobol = centred_l2_discrepancy_squared(sobol_points(n, d, 3));
    const double lhs = centred_l2_discrepancy_squared(latin_hypercube(n, d, 3));
    EXPECT_LT(sobol, random_cd.front()) << "d " << d;
    EXPECT_LT(sobol, 0.25 * random_cd[25]) << "d " << d;
    EXPECT_LT(lhs, random_cd[25]) << "d " << d;
  }
}

TEST(Design, CentredDiscrepancyClosedFormOnOnePoint) {
  // One point at the centre, d = 1: (13/12) − 2 (1) + (1) = 1/12.
  EXPECT_NEAR(centred_l2_discrepancy_squared({{0.5}}), 1.0 / 12.0, 1e-15);
  // One point at 0, d = 1: z = ½: 13/12 − 2 (1 + ¼ − ⅛) + (1 + ½) = 13/12 − 9/4 + 3/2 = 1/3.
  EXPECT_NEAR(centred_l2_discrepancy_squared({{0.0}}), 1.0 / 3.0, 1e-15);
}

TEST(Design, ValueMappingLinearLogInteger) {
  EXPECT_DOUBLE_EQ(design_value({10, 30, false, false}, 0.25), 15.0);
  EXPECT_NEAR(design_value({1e-3, 1e-1, true, false}, 0.5), 1e-2, 1e-15);
  EXPECT_NEAR(design_unit({1e-3, 1e-1, true, false}, 1e-2), 0.5, 1e-12);
  // Integers 2..4: u in thirds maps to each once.
  const DesignRange r{2, 4, false, true};
  EXPECT_EQ(design_value(r, 0.1), 2.0);
  EXPECT_EQ(design_value(r, 0.5), 3.0);
  EXPECT_EQ(design_value(r, 0.9), 4.0);
}

json design_doc(const std::string& mode) {
  return {{"name", "d"},
          {"base", example_scene_json()},
          {"mode", mode},
          {"samples", 10},
          {"design_seed", 5},
          {"axes",
           {{{"path", "/motion/frequency_hz"}, {"min", 15}, {"max", 35}},
            {{"path", "/motion/amplitude_m"}, {"min", 0.001}, {"max", 0.003}, {"scale", "log"}}}},
          {"replicates", 2}};
}

TEST(DesignSweep, LhsAndSobolExpandToSamplesTimesSeedsInsideTheRanges) {
  for (const char* mode : {"lhs", "sobol"}) {
    const SweepSpec s = parse_sweep(design_doc(mode), {});
    EXPECT_EQ(point_count(s), 10u);
    const std::vector<JobSpec> jobs = expand(s);
    ASSERT_EQ(jobs.size(), 20u);
    std::set<double> freqs;
    for (const JobSpec& j : jobs) {
      const double f = j.axes["/motion/frequency_hz"].get<double>(), a = j.axes["/motion/amplitude_m"].get<double>();
      EXPECT_GE(f, 15.0);
      EXPECT_LE(f, 35.0);
      EXPECT_GE(a, 0.001);
      EXPECT_LE(a, 0.003);
      freqs.insert(f);
    }
    EXPECT_EQ(freqs.size(), 10u) << mode;
    // The same document gives the same jobs.
    const std::vector<JobSpec> again = expand(parse_sweep(design_doc(mode), {}));
    for (std::size_t i = 0; i < jobs.size(); ++i) EXPECT_EQ(jobs[i].case_key, again[i].case_key);
  }
}

TEST(DesignSweep, LhsStrataHoldOnTheLogAxisInLogSpace) {
  const SweepSpec s = parse_sweep(design_doc("lhs"), {});
  std::set<int> strata;
  for (const json& v : s.axes[1].values) {
    strata.insert(static_cast<int>(std::floor(design_unit({0.001, 0.003, true, false}, v.get<double>()) * 10.0)));
  }
  EXPECT_EQ(strata.size(), 10u);
}

TEST(DesignSweep, IntegerAxisGivesIntegers) {
  json doc = design_doc("lhs");
  doc["axes"] = {{{"path", "/motion/frequency_hz"}, {"min", 15}, {"max", 35}, {"integer", true}}};
  const SweepSpec s = parse_sweep(doc, {});
  for (const json& v : s.axes[0].values) {
    EXPECT_TRUE(v.is_number_integer()) << v;
    EXPECT_GE(v.get<int>(), 15);
    EXPECT_LE(v.get<int>(), 35);
  }
}

std::vector<Problem> problems_of(const json& doc) {
  try {
    parse_sweep(doc, {});
  } catch (const ProblemsError& e) {
    return e.problems();
  }
  return {};
}

bool has_problem_at(const std::vector<Problem>& ps, const std::string& pointer) {
  return std::any_of(ps.begin(), ps.end(), [&](const Problem& p) { return p.pointer == pointer; });
}

TEST(DesignSweep, InvalidCombinationsAreProblemsWithTheirPointer) {
  json doc = design_doc("lhs");
  doc.erase("samples");
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/samples"));

  doc = design_doc("lhs");
  doc["axes"][0]["values"] = {20, 25};
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/axes/0/values"));

  doc = design_doc("sobol");
  doc["axes"][0]["max"] = 10;
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/axes/0/max"));

  doc = design_doc("sobol");
  doc["axes"][1]["min"] = -1;
  doc["axes"][1]["max"] = 1;
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/axes/1/min"));

  doc = design_doc("lhs");
  doc["axes"][1]["scale"] = "cubic";
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/axes/1/scale"));

  doc = design_doc("lhs");
  doc["samples"] = 0;
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/samples"));

  doc = design_doc("grid");  // samples and design_seed belong to a design
  doc["axes"] = {{{"path", "/motion/frequency_hz"}, {"values", {20, 25}}}};
  const auto ps = problems_of(doc);
  EXPECT_TRUE(has_problem_at(ps, "/samples"));
  EXPECT_TRUE(has_problem_at(ps, "/design_seed"));

  doc = design_doc("grid");
  doc.erase("samples");
  doc.erase("design_seed");  // a range axis without a design mode
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/axes/0"));

  doc = design_doc("sobol");
  json axes = json::array();
  for (int i = 0; i < 9; ++i) axes.push_back({{"path", "/particles/classes/0/diameter_m"}, {"min", 0.001}, {"max", 0.002}});
  doc["axes"] = axes;
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/axes"));

  doc = design_doc("lhs");
  doc["axes"][0]["path"] = "/run/seed";
  EXPECT_TRUE(has_problem_at(problems_of(doc), "/axes/0/path"));
}

TEST(DesignSweep, ResubmittingTheSameDesignAddsNothing) {
  db::testing::TempDb tmp;
  const FakeClock clock;
  const SubmitReport a = submit_sweep(design_doc("sobol"), tmp.dir(), tmp.path(), false, clock);
  EXPECT_EQ(a.n_new, 20);
  const SubmitReport b = submit_sweep(design_doc("sobol"), tmp.dir(), tmp.path(), false, clock);
  EXPECT_EQ(b.n_new, 0);
  EXPECT_EQ(b.n_existing, 20);
  db::Connection c = tmp.open();
  EXPECT_EQ(db::list_jobs(c).size(), 20u);
}

}  // namespace
}  // namespace sievebench::jobs
