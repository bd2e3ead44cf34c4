// jobs/analysis/fit_report.h: Student t quantiles against tables, Wald intervals and chi-square from
// a FitResult, and the report ranking that orders poor fits instead of tying them.
#include "jobs/analysis/fit_report.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sievebench::jobs {
namespace {

TEST(FitReport, StudentTQuantilesMatchTables) {
  // Two-sided 95 % critical values (e.g. NIST/SEMATECH e-Handbook, table 1.3.6.7.2), 4 decimals.
  const std::pair<double, double> table[] = {{1, 12.7062}, {2, 4.3027}, {3, 3.1824}, {4, 2.7764}, {5, 2.5706},
                                             {10, 2.2281}, {20, 2.0860}, {30, 2.0423}, {100, 1.9840}, {1000, 1.9623}};
  for (const auto& [nu, t] : table) EXPECT_NEAR(student_t_quantile(0.975, nu), t, 2e-4) << nu;  // table rounding + expansion
  EXPECT_NEAR(student_t_quantile(0.995, 10), 3.1693, 5e-4);
  EXPECT_NEAR(normal_quantile(0.975), 1.959963985, 1e-8);
  EXPECT_NEAR(normal_quantile(0.001), -3.090232306, 1e-8);
  EXPECT_TRUE(std::isnan(student_t_quantile(0.4, 5)));
  EXPECT_TRUE(std::isnan(student_t_quantile(0.975, 0)));
}

fitting::FitResult result(const std::string& model, fitting::FitStatus st, double aicc) {
  fitting::FitResult f;
  f.model = model;
  f.status = st;
  f.aicc = aicc;
  f.n_points = 12;
  f.n_params = 2;
  f.param_names = {"a", "b"};
  f.params = {1.0, 2.0};
  f.std_errors = {0.1, NAN};
  f.sse = 0.5;
  return f;
}

TEST(FitReport, WaldIntervalsAndChiSquare) {
  const fitting::FitResult f = result("m", fitting::FitStatus::ok, -3.0);
  const auto ci = wald_intervals(f, 0.95);
  ASSERT_EQ(ci.size(), 2u);
  EXPECT_NEAR(ci[0].lo, 1.0 - 2.2281 * 0.1, 1e-4);  // dof 10
  EXPECT_NEAR(ci[0].hi, 1.0 + 2.2281 * 0.1, 1e-4);
  EXPECT_TRUE(std::isnan(ci[1].lo));  // no SE, no interval
  const ChiSquare c = chi_square(f);
  EXPECT_EQ(c.dof, 10);
  EXPECT_DOUBLE_EQ(c.chi2, 0.5);
  EXPECT_DOUBLE_EQ(c.reduced_chi2, 0.05);
}

TEST(FitReport, PoorFitsRankAfterUsableOnesByAicc) {
  using S = fitting::FitStatus;
  const std::vector<fitting::FitResult> fits = {result("a", S::ok, -10), result("b", S::poor_fit, -4),
                                                result("c", S::ok, -12), result("d", S::poor_fit, -6),
                                                result("e", S::no_passage, NAN), result("f", S::poor_fit, -6)};
  const auto r = rank_for_report(fits);
  EXPECT_EQ(r[2].ranked.rank, 1);
  EXPECT_EQ(r[0].ranked.rank, 2);
  EXPECT_EQ(r[3].ranked.rank, 3);  // d and f: equal AICc, equal rank
  EXPECT_EQ(r[5].ranked.rank, 3);
  EXPECT_EQ(r[1].ranked.rank, 5);
  EXPECT_EQ(r[4].ranked.rank, 6);  // no AICc: last
  EXPECT_DOUBLE_EQ(r[1].ranked.delta_aicc, 8.0);  // against the best usable fit
  EXPECT_DOUBLE_EQ(r[1].ranked.akaike_weight, 0.0);
  EXPECT_TRUE(r[0].note.empty());
  EXPECT_NE(r[1].note.find("poor_fit: ranked after the 2 usable fits by AICc"), std::string::npos) << r[1].note;
  EXPECT_NE(r[4].note.find("no AICc"), std::string::npos);
}

}  // namespace
}  // namespace sievebench::jobs
