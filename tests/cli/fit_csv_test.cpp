// `sievebench fit-csv` end to end: a CSV generated from a known model is fitted by the binary, the
// parameters come back, the generating model ranks first; malformed input and usage errors exit
// with the documented codes (cli/command.h: 1 failure, 2 usage).
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <algorithm>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

struct Result {
  int exit_code = -1;
  std::string out, err;
};

class FitCsvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sievebench_cli_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = dir_ + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // Arguments are test-made paths and flags without shell metacharacters. At most 60 s (a blocked
  // read is killed by timeout(1) and fails the exit-code checks instead of hanging the suite).
  Result run(const std::string& args) {
    const std::string out = dir_ + "/out.txt", err = dir_ + "/err.txt";
    const std::string cmd = "timeout 60 " + std::string(SIEVEBENCH_EXE) + " " + args + " >" + out + " 2>" + err;
    const int st = std::system(cmd.c_str());
    Result r;
    r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  std::string dir_;
};

// Two classes (20 g and 30 g) with the same Weibull residual R = exp(-(t/tau)^n), tau = 2 s,
// n = 0.6, sampled every 1/30 s for 10 s with i.i.d. noise of 0.2 % of W0 (seeded): the whole
// undersize is then the same Weibull curve, so every one of the three fitted curves is Weibull.
std::string weibull_csv() {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::ostringstream s;
  s.precision(10);
  s << "t_s,fines,near\n";
  for (int i = 0; i <= 300; ++i) {
    const double t = i / 30.0, r = std::exp(-std::pow(t / 2.0, 0.6));
    const double e1 = i ? noise(rng) : 0.0, e2 = i ? noise(rng) : 0.0;
    s << t << "," << 0.02 * std::max(0.0, r + e1) << "," << 0.03 * std::max(0.0, r + e2) << "\n";
  }
  return s.str();
}

TEST_F(FitCsvTest, RecoversTheGeneratingModelAndRanksItFirst) {
  const std::string csv = write("batch.csv", weibull_csv());
  const Result r = run("fit-csv " + csv + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("amounts"), "mass");
  EXPECT_EQ(j.at("skipped_models"), nlohmann::json::array({"gaudin_trials"}));  // no geometry given
  int weibull_fits = 0;
  for (const auto& f : j.at("fits")) {
    if (f.at("model") != "weibull") continue;
    ++weibull_fits;
    EXPECT_EQ(f.at("status"), "ok") << f.dump();
    EXPECT_EQ(f.at("rank"), 1) << f.at("curve");
    // 301 points at 0.2 % noise give Wald SEs of about 1.5e-3 s in tau and 5e-4 in n (bounded
    // two-sided below to a factor ~3); bands of 0.5 % (0.01 s) and 0.004 are ~7 SE wide, so they
    // hold for any noise seed yet catch a wrong time base or normalisation.
    EXPECT_NEAR(f.at("params").at("tau_s").get<double>(), 2.0, 0.01) << f.at("curve");
    EXPECT_NEAR(f.at("params").at("n").get<double>(), 0.6, 0.004) << f.at("curve");
    const double se_tau = f.at("std_errors").at("tau_s").get<double>(), se_n = f.at("std_errors").at("n").get<double>();
    EXPECT_GT(se_tau, 5e-4);
    EXPECT_LT(se_tau, 5e-3);
    EXPECT_GT(se_n, 1.5e-4);
    EXPECT_LT(se_n, 1.5e-3);
  }
  EXPECT_EQ(weibull_fits, 3);  // fines, near, undersize
  const auto& models = j.at("models");
  ASSERT_FALSE(models.empty());
  EXPECT_EQ(models[0].at("model"), "weibull");
  EXPECT_EQ(models[0].at("comparisons"), 3);
  EXPECT_DOUBLE_EQ(models[0].at("win_rate").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(models[0].at("mean_rank").get<double>(), 1.0);
}

TEST_F(FitCsvTest, TableAndCsvFormatsAndAModelSubset) {
  const std::string csv = write("batch.csv", weibull_csv());
  const Result t = run("fit-csv " + csv + " --models first_order,weibull");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("fits:"), std::string::npos);
  EXPECT_NE(t.out.find("models:"), std::string::npos);
  EXPECT_NE(t.out.find("tau_s="), std::string::npos);
  EXPECT_EQ(t.out.find("two_population"), std::string::npos);
  const Result c = run("fit-csv " + csv + " --models first_order --format csv");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(c.out.rfind("curve,model,status,rank,", 0), 0u) << c.out.substr(0, 80);
}

TEST_F(FitCsvTest, MalformedCsvExitsOneNamingLineAndColumn) {
  const std::string bad_number = write("bad1.csv", "t_s,fines\n0,1\n0.5,0.9\n1.0,abc\n");
  Result r = run("fit-csv " + bad_number);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad1.csv:4:2: expected a finite number"), std::string::npos) << r.err;

  const std::string short_row = write("bad2.csv", "# comment\nt_s,a,b\n0,1,1\n0.5,0.9\n");
  r = run("fit-csv " + short_row);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad2.csv:4:0: expected 3 fields, got 2"), std::string::npos) << r.err;

  const std::string no_time = write("bad3.csv", "time,a\n0,1\n");
  r = run("fit-csv " + no_time);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad3.csv:1:1:"), std::string::npos) << r.err;

  const std::string negative = write("bad4.csv", "t_s,a\n0,1\n1,-0.5\n");
  r = run("fit-csv " + negative);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad4.csv:3:2: expected a value >= 0"), std::string::npos) << r.err;

  r = run("fit-csv " + dir_ + "/missing.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

// The DATA file may be any file: errors name file, line and column and what was expected, never its
// text; only regular files are read (a FIFO would block a plain open, a directory is no CSV).
TEST_F(FitCsvTest, ErrorsNeverQuoteTheFileAndOnlyRegularFilesAreRead) {
  const std::string secret = "root:$6$s3cr3tHash:19000:0:99999:7:::";
  for (const std::string& text : {secret + "\n", "t_s,a\n0," + secret + "\n", "t_s," + secret + "," + secret + "\n",
                                   "t_s,a\n" + secret + ",1\n"}) {
    const std::string csv = write("secret.csv", text);
    const Result r = run("fit-csv " + csv);
    EXPECT_EQ(r.exit_code, 1) << text;
    EXPECT_NE(r.err.find("secret.csv:"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("s3cr3t"), std::string::npos) << r.err;
  }
  const std::string fifo = dir_ + "/pipe.csv";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  Result r = run("fit-csv " + fifo);  // run() bounds the process by `timeout`
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("'" + fifo + "' is a FIFO, not a regular file"), std::string::npos) << r.err;
  r = run("fit-csv " + dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("'" + dir_ + "' is a directory, not a regular file"), std::string::npos) << r.err;
}

TEST_F(FitCsvTest, UsageErrorsExitTwo) {
  const std::string csv = write("ok.csv", weibull_csv());
  EXPECT_EQ(run("fit-csv").exit_code, 2);                                           // DATA missing
  EXPECT_EQ(run("fit-csv " + csv + " --models no_such_model").exit_code, 2);       // unknown model
  EXPECT_EQ(run("fit-csv " + csv + " --format xml").exit_code, 2);
  EXPECT_EQ(run("fit-csv " + csv + " --diameters-m 0.003").exit_code, 2);          // 1 value, 2 classes
  const Result joint = run("fit-csv " + csv + " --models gaudin_trials");           // needs geometry
  EXPECT_EQ(joint.exit_code, 2);
  EXPECT_NE(joint.err.find("--aperture-m"), std::string::npos) << joint.err;
  EXPECT_EQ(run("fit-csv " + csv + " --aperture-m -1").exit_code, 2);
}

TEST_F(FitCsvTest, JointModelWithGeometry) {
  const std::string csv = write("batch.csv", weibull_csv());
  const Result r = run("fit-csv " + csv +
                       " --models gaudin_trials,weibull --aperture-m 0.005 --bar-width-m 0.001 --diameters-m 0.003,0.0045"
                       " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  int joint = 0;
  for (const auto& f : j.at("fits")) {
    if (f.at("model") != "gaudin_trials") continue;
    ++joint;
    EXPECT_EQ(f.at("curve"), "(joint)");
    EXPECT_EQ(f.at("n_points"), 2 * 301);
    EXPECT_TRUE(f.at("rank").is_null());  // other data than any single curve: not ranked
  }
  EXPECT_EQ(joint, 1);
}


// What an lmfit user looks for in a fit report: R², BIC, χ² and reduced χ², 95 % intervals,
// the parameter correlation matrix (computed and stored before, not shown), the unit of the RMSE.
TEST_F(FitCsvTest, ReportHasIntervalsCorrelationsChiSquareBicAndUnits) {
  const std::string csv = write("batch.csv", weibull_csv());
  const Result r = run("fit-csv " + csv + " --models first_order,weibull --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("units").at("rmse").get<std::string>().find("R [-]") == 0);
  int checked = 0;
  for (const auto& f : j.at("fits")) {
    // A poor fit (first_order on Weibull data: RMSE ~0.075 > 0.05 on R) is converged and reported in
    // full too, as lmfit reports a bad fit: both ok and poor_fit rows are checked.
    if (f.at("status") != "ok" && f.at("status") != "poor_fit") continue;
    SCOPED_TRACE(f.at("model").get<std::string>() + " " + f.at("curve").get<std::string>());
    const int n = f.at("n_points"), p = f.at("n_params");
    EXPECT_EQ(f.at("dof"), n - p);
    // chi2 = SSE = N rmse² (unit weights); reduced = chi2 / (N - p): the same numbers twice.
    const double rmse = f.at("rmse"), chi2 = f.at("chi2"), red = f.at("reduced_chi2");
    EXPECT_NEAR(chi2, n * rmse * rmse, 1e-9 * chi2);
    EXPECT_NEAR(red, chi2 / (n - p), 1e-12 * red);
    EXPECT_TRUE(f.at("r2").is_number());
    EXPECT_LE(f.at("r2").get<double>(), 1.0);
    EXPECT_TRUE(f.at("bic").is_number());
    // BIC - AICc = k ln N - 2k - 2k(k+1)/(N-k-1) with k = p + 1 (fitting/fit_result.h).
    const double k = p + 1.0;
    EXPECT_NEAR(f.at("bic").get<double>() - f.at("aicc").get<double>(),
                k * std::log(n) - 2 * k - 2 * k * (k + 1) / (n - k - 1), 1e-6);
    for (const auto& [name, value] : f.at("params").items()) {
      const auto& ci = f.at("ci95").at(name);
      const double se = f.at("std_errors").at(name), v = value;
      // Wald: v -/+ t_{0.975, N-p} se, t ~ 1.968 at N - p ~ 300 (tables: 1.9679 at 300).
      EXPECT_NEAR(ci[0].get<double>(), v - 1.968 * se, 2e-3 * se);
      EXPECT_NEAR(ci[1].get<double>(), v + 1.968 * se, 2e-3 * se);
      for (const auto& [other, rho] : f.at("correlation").at(name).items()) {
        ASSERT_TRUE(rho.is_number());
        EXPECT_LE(std::abs(rho.get<double>()), 1.0 + 1e-12);
        EXPECT_NEAR(rho.get<double>(), f.at("correlation").at(other).at(name).get<double>(), 1e-12);  // symmetric
        if (other == name) {
          EXPECT_NEAR(rho.get<double>(), 1.0, 1e-12);
        }
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, 6);  // 2 models x (fines, near, undersize)
  const Result t = run("fit-csv " + csv + " --models weibull");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  for (const char* part : {"parameters:", "correlations:", "ci95_lo", "reduced_chi2", "bic", "r2", "in units of R [-]"}) {
    EXPECT_NE(t.out.find(part), std::string::npos) << part;
  }
}

// Fits that are not usable (poor_fit) used to tie at the last rank with a blank ΔAICc: now they are
// ranked after every usable fit of the curve by their AICc, with ΔAICc against the best, and say so.
TEST_F(FitCsvTest, PoorFitsAreRankedAfterTheUsableOnesByAicc) {
  const std::string csv = write("batch.csv", weibull_csv());
  const Result r = run("fit-csv " + csv + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::map<std::string, std::vector<nlohmann::json>> by_curve;
  for (const auto& f : j.at("fits")) by_curve[f.at("curve")].push_back(f);
  int poor = 0;
  for (const auto& [curve, fits] : by_curve) {
    if (curve == "(joint)") continue;
    int worst_usable = 0;
    std::vector<std::pair<double, int>> poor_ranks;  // (aicc, rank)
    for (const auto& f : fits) {
      if (f.at("rank").is_null()) continue;  // window fit (power_law)
      const bool usable = f.at("status") == "ok" || f.at("status") == "at_bound" || f.at("status") == "ambiguous";
      if (usable) worst_usable = std::max(worst_usable, f.at("rank").get<int>());
      if (!usable && f.at("aicc").is_number()) {
        poor_ranks.emplace_back(f.at("aicc").get<double>(), f.at("rank").get<int>());
        EXPECT_TRUE(f.at("delta_aicc").is_number()) << f.dump();
        EXPECT_GT(f.at("delta_aicc").get<double>(), 0.0);
        EXPECT_NE(f.at("rank_note").get<std::string>().find("ranked after the"), std::string::npos);
      }
    }
    std::sort(poor_ranks.begin(), poor_ranks.end());
    for (std::size_t i = 0; i < poor_ranks.size(); ++i) {
      EXPECT_GT(poor_ranks[i].second, worst_usable) << curve;
      if (i) {
        EXPECT_GT(poor_ranks[i].second, poor_ranks[i - 1].second) << curve << ": no tie";
      }
    }
    poor += static_cast<int>(poor_ranks.size());
  }
  EXPECT_GE(poor, 2) << "the Weibull data should give some poor fits (first_order, ...)";
}

// Coverage in simulation of the 95 % Wald interval: 200 independent curves R = exp(-k t), k = 0.8/s,
// 21 samples on [0, 5] s, i.i.d. Gaussian noise sd 0.01 (seeded), each fitted with first_order.
// The fraction of intervals holding k = 0.8 is 0.95 for a calibrated method; with 200 curves its
// binomial sd is 0.015, so [0.90, 0.99] (-3.2 / +2.6 sd) fails a miscalibrated interval (e.g.
// normal instead of t quantile with dof 20 would still pass: t_0.975,20 = 2.086 vs 1.960, coverage
// ~0.94; an interval from the SE without the s² rescaling, or 1 SE wide, fails).
TEST_F(FitCsvTest, NinetyFivePercentIntervalsCoverTheTrueParameter) {
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> noise(0.0, 0.01);
  const int n_curves = 200;
  std::ostringstream s;
  s.precision(12);
  s << "t_s";
  for (int c = 0; c < n_curves; ++c) s << ",c" << c;
  s << "\n";
  for (int i = 0; i <= 20; ++i) {
    const double t = 0.25 * i;
    s << t;
    for (int c = 0; c < n_curves; ++c) s << "," << std::max(0.0, std::exp(-0.8 * t) + (i ? noise(rng) : 0.0));
    s << "\n";
  }
  const std::string csv = write("many.csv", s.str());
  const Result r = run("fit-csv " + csv + " --models first_order --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  int covered = 0, n = 0;
  for (const auto& f : j.at("fits")) {
    if (f.at("curve").get<std::string>().rfind("c", 0) != 0) continue;  // the summed undersize
    ASSERT_EQ(f.at("status"), "ok") << f.dump();
    const auto& ci = f.at("ci95").at("k_per_s");
    covered += ci[0].get<double>() <= 0.8 && 0.8 <= ci[1].get<double>();
    ++n;
  }
  ASSERT_EQ(n, n_curves);
  const double coverage = static_cast<double>(covered) / n;
  EXPECT_GE(coverage, 0.90);
  EXPECT_LE(coverage, 0.99);
}

TEST_F(FitCsvTest, ChartOfTheMeasuredCurvesWithEveryFit) {
  const std::string csv = write("batch.csv", weibull_csv());
  const Result r = run("fit-csv " + csv + " --models first_order,weibull --chart " + dir_ + "/charts --size 1200x900");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string data = slurp(dir_ + "/charts/fit_batch.csv");
  ASSERT_FALSE(data.empty()) << r.err;
  EXPECT_EQ(data.rfind("scope,curve,series,model,fit_status,t_s,remaining_fraction\n", 0), 0u);
  EXPECT_NE(data.find(",column fines,data,"), std::string::npos);
  EXPECT_NE(data.find(",model,weibull,ok,"), std::string::npos);
  const std::string gp = slurp(dir_ + "/charts/fit_batch.gp");
  EXPECT_NE(gp.find("size 1200,900"), std::string::npos);
  EXPECT_NE(gp.find("title 'measured'"), std::string::npos);
  EXPECT_NE(gp.find("weibull: best, ΔAICc 0"), std::string::npos);  // the generating model wins
  EXPECT_EQ(run("fit-csv " + csv + " --chart " + dir_ + "/c2 --size 12x9").exit_code, 1);  // size out of range
}

// ---- Measurement uncertainties (--sigma-column) and held parameters (--fix) -------------------------

// Two mass classes (20 g, 30 g) following one Weibull R = exp(-(t/2)^0.6), 121 samples on [0, 10] s,
// heteroscedastic noise sd_R(t) = 0.002 + 0.008 t/10 on R drawn with the listed sigma itself (factor
// `noise_factor` on it), the sigma columns in grams-of-the-class units (sd_R x W0).
std::string weighted_csv(double noise_factor = 1.0) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> z(0.0, 1.0);
  std::ostringstream s;
  s.precision(12);
  s << "t_s,fines,near,sd_fines,sd_near\n";
  for (int i = 0; i <= 120; ++i) {
    const double t = i / 12.0, r = std::exp(-std::pow(t / 2.0, 0.6)), sd = 0.002 + 0.008 * t / 10.0;
    const double e1 = i ? noise_factor * sd * z(rng) : 0.0, e2 = i ? noise_factor * sd * z(rng) : 0.0;
    s << t << "," << 0.02 * std::max(0.0, r + e1) << "," << 0.03 * std::max(0.0, r + e2) << "," << 0.02 * sd << ","
      << 0.03 * sd << "\n";
  }
  return s.str();
}

TEST_F(FitCsvTest, SigmaColumnsWeightTheFitsAndTheReportSaysSo) {
  const std::string csv = write("w.csv", weighted_csv());
  const std::string sig = " --sigma-column fines=sd_fines --sigma-column near=sd_near";
  Result r = run("fit-csv " + csv + sig + " --models weibull,first_order --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("covariance"), "scaled by the reduced chi2 (lmfit default)");
  std::map<std::string, std::string> weights;
  for (const auto& f : j.at("fits")) {
    const std::string curve = f.at("curve");
    if (f.at("model") == "weibull") {
      weights[curve] = f.at("weights");
      EXPECT_EQ(f.at("se_method"), "wls_wald") << curve;
      EXPECT_EQ(f.at("status"), "ok") << f.dump();
      // The sigmas are the true noise sd: chi2/dof ~ 1 +/- sqrt(2/119) = 0.13; [0.6, 1.5] is beyond
      // 3 sd either side, and a chi2 on unscaled R (~1e-5) or on sigma in mass units fails it by
      // orders of magnitude. The undersize combines the class sigmas (sqrt of sum of squares, true
      // for independent class errors), so it calibrates too.
      EXPECT_GT(f.at("reduced_chi2").get<double>(), 0.6) << curve;
      EXPECT_LT(f.at("reduced_chi2").get<double>(), 1.5) << curve;
      EXPECT_EQ(f.at("dof").get<int>(), f.at("n_points").get<int>() - 2);
      EXPECT_EQ(f.at("fixed"), nlohmann::json::array());
    }
  }
  EXPECT_EQ(weights["fines"], "sigma column sd_fines");
  EXPECT_EQ(weights["near"], "sigma column sd_near");
  EXPECT_EQ(weights["undersize"], "sqrt(sum of squares) of the class sigma columns");
  EXPECT_EQ(weights.size(), 3u);        // sigma columns are not fitted as classes
  EXPECT_EQ(j.at("fits").size(), 6u);  // 2 models x (fines, near, undersize)

  r = run("fit-csv " + csv + sig + " --absolute-sigma --models weibull --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("covariance"), "absolute sigma: (J^T W J)^-1, normal quantile");
  for (const auto& f : j.at("fits")) EXPECT_EQ(f.at("se_method"), "wls_absolute");

  // One class, plain COLUMN; only the named class is weighted.
  const std::string one = write("one.csv", "t_s,fines,sd\n0,1,0.01\n1,0.7,0.01\n2,0.5,0.01\n3,0.36,0.01\n4,0.25,0.01\n"
                                           "5,0.18,0.01\n6,0.13,0.01\n7,0.09,0.01\n8,0.07,0.01\n");
  r = run("fit-csv " + one + " --sigma-column sd --models first_order --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("fits")[0].at("weights"), "sigma column sd");
  r = run("fit-csv " + csv + " --sigma-column fines=sd_fines --models first_order --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  for (const auto& f : j.at("fits")) {
    // The unnamed sigma column is then a class column of its own (header names decide).
    if (f.at("curve") == "near") {
      EXPECT_EQ(f.at("weights"), "none");
    } else if (f.at("curve") == "fines") {
      EXPECT_EQ(f.at("weights"), "sigma column sd_fines");
    }
  }

  // Table and CSV: a weights column only when sigmas are given.
  r = run("fit-csv " + csv + sig + " --models first_order --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("curve,model,status,weights,rank,", 0), 0u) << r.out.substr(0, 80);
  r = run("fit-csv " + csv + sig + " --models first_order");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("weighted fits: chi2 = sum of ((R_model - R)/sigma_R)^2"), std::string::npos) << r.out;

  // The chart draws error bars: sigma / W0 per sample (t = 0: 0.02 * 0.002 / 0.02 = 0.002).
  r = run("fit-csv " + csv + sig + " --models weibull --chart " + dir_ + "/charts");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string data = slurp(dir_ + "/charts/fit_w.csv");
  EXPECT_EQ(data.rfind("scope,curve,series,model,fit_status,t_s,remaining_fraction,sigma_fraction\n", 0), 0u)
      << data.substr(0, 100);
  const std::string first = "0,column fines,data,,,0,1,";
  const std::size_t at = data.find(first);
  ASSERT_NE(at, std::string::npos) << data.substr(0, 300);
  EXPECT_NEAR(std::stod(data.substr(at + first.size())), 0.002, 1e-12);  // rounding of the CSV text only
  EXPECT_NE(slurp(dir_ + "/charts/fit_w.gp").find(":'sigma_fraction' with yerrorbars"), std::string::npos);
}

// Coverage in simulation of the 95 % Wald intervals with known, unequal sigmas, for both covariance
// conventions: 400 curves R = exp(-(t/3)^0.7) (weibull at its example parameters), 41 samples on
// [0, 10] s, noise sd = f sigma_i with sigma_i = 0.002 + 0.006 t/10 listed in a sigma column per curve.
//  * default (scaled by the reduced chi^2, t quantile, dof 39), data with f = 1.5: the scale of the
//    sigmas is estimated, so the intervals cover although every sigma is 1.5x too small;
//  * --absolute-sigma (normal quantile), data with f = 1: covers;
//  * --absolute-sigma on the f = 1.5 data: the intervals are 1.5x too narrow and must under-cover
//    (expected P(|Z| < 1.96/1.5) = 0.81): the documented reason to prefer the default.
// With 400 curves the binomial sd of a 0.95 coverage is 0.011: [0.92, 0.98] is -2.8 / +2.8 sd, and
// the under-coverage check (< 0.88) sits 6 sd above 0.81 and 6 sd below 0.95. Fixed seeds.
TEST_F(FitCsvTest, WeightedIntervalsCoverInSimulationForBothConventions) {
  const int n_curves = 400;
  auto make = [&](double f, const std::string& name) {
    std::mt19937_64 rng(f == 1.0 ? 5150 : 5151);
    std::normal_distribution<double> z(0.0, 1.0);
    std::ostringstream s;
    s.precision(12);
    s << "t_s";
    for (int c = 0; c < n_curves; ++c) s << ",c" << c;
    for (int c = 0; c < n_curves; ++c) s << ",s" << c;
    s << "\n";
    for (int i = 0; i <= 40; ++i) {
      const double t = 0.25 * i, sd = 0.002 + 0.006 * t / 10.0;
      s << t;
      for (int c = 0; c < n_curves; ++c) s << "," << std::exp(-std::pow(t / 3.0, 0.7)) + (i ? f * sd * z(rng) : 0.0);
      for (int c = 0; c < n_curves; ++c) s << "," << sd;
      s << "\n";
    }
    return write(name, s.str());
  };
  std::string flags;
  for (int c = 0; c < n_curves; ++c) flags += " --sigma-column c" + std::to_string(c) + "=s" + std::to_string(c);
  auto coverage = [&](const std::string& csv, const std::string& extra, const std::string& what) {
    const Result r = run("fit-csv " + csv + flags + extra + " --models weibull --format json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    std::map<std::string, int> hit;
    int usable = 0;
    for (const auto& f : j.at("fits")) {
      if (f.at("status") != "ok") continue;
      ++usable;
      const auto& ci = f.at("ci95");
      hit["tau_s"] += ci.at("tau_s")[0].get<double>() <= 3.0 && 3.0 <= ci.at("tau_s")[1].get<double>();
      hit["n"] += ci.at("n")[0].get<double>() <= 0.7 && 0.7 <= ci.at("n")[1].get<double>();
    }
    EXPECT_GE(usable, n_curves * 98 / 100) << what;
    std::map<std::string, double> cov;
    for (const auto& [p, h] : hit) {
      cov[p] = static_cast<double>(h) / usable;
      std::printf("[coverage %s] %s %.3f (%d usable)\n", what.c_str(), p.c_str(), cov[p], usable);
    }
    return cov;
  };
  const std::string scaled_data = make(1.5, "sig15.csv"), exact_data = make(1.0, "sig10.csv");
  for (const auto& [p, c] : coverage(scaled_data, "", "scaled, sigma 1.5x too small")) {
    EXPECT_GE(c, 0.92) << p;
    EXPECT_LE(c, 0.98) << p;
  }
  for (const auto& [p, c] : coverage(exact_data, " --absolute-sigma", "absolute, sigma exact")) {
    EXPECT_GE(c, 0.92) << p;
    EXPECT_LE(c, 0.98) << p;
  }
  for (const auto& [p, c] : coverage(scaled_data, " --absolute-sigma", "absolute, sigma 1.5x too small"))
    EXPECT_LT(c, 0.88) << p;
}

TEST_F(FitCsvTest, FixedParameterIsHeldReportedAndNotCounted) {
  const std::string csv = write("batch.csv", weibull_csv());
  Result r = run("fit-csv " + csv + " --models first_order,weibull --fix weibull.n=0.6 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("fixed"), nlohmann::json::array({"weibull.n=0.6"}));
  int n_weibull = 0;
  for (const auto& f : j.at("fits")) {
    const int n = f.at("n_points");
    if (f.at("model") == "first_order") {
      EXPECT_EQ(f.at("fixed"), nlohmann::json::array());
      EXPECT_EQ(f.at("n_params"), 1);
      continue;
    }
    ++n_weibull;
    EXPECT_EQ(f.at("fixed"), nlohmann::json::array({"n"}));
    EXPECT_EQ(f.at("params").at("n").get<double>(), 0.6);  // exactly the given value
    EXPECT_TRUE(f.at("std_errors").at("n").is_null());
    EXPECT_TRUE(f.at("ci95").at("n")[0].is_null());
    EXPECT_EQ(f.at("n_params"), 1);
    EXPECT_EQ(f.at("dof"), n - 1);
    // n held at its true value: tau within the band of RecoversTheGeneratingModelAndRanksItFirst.
    EXPECT_NEAR(f.at("params").at("tau_s").get<double>(), 2.0, 0.01);
    EXPECT_TRUE(f.at("std_errors").at("tau_s").is_number());
  }
  EXPECT_EQ(n_weibull, 3);
  r = run("fit-csv " + csv + " --models weibull --fix weibull.n=0.6 --fix weibull.tau_s=2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("n=0.6 (fixed)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fixed (not fitted, not counted in n_params): weibull.n=0.6 weibull.tau_s=2"), std::string::npos);
  r = run("fit-csv " + csv + " --models weibull --fix weibull.n=0.6 --fix weibull.tau_s=2 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& f : nlohmann::json::parse(r.out).at("fits")) {  // everything held: evaluated, dof = N
    EXPECT_EQ(f.at("n_params"), 0);
    EXPECT_EQ(f.at("dof"), f.at("n_points"));
    EXPECT_EQ(f.at("se_method"), "none");
  }
  r = run("fit-csv " + csv + " --models weibull --fix weibull.n=0.6 --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("curve,model,parameter,value,std_error,ci95_lo,ci95_hi,fixed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(",weibull,n,0.6,,,,fixed"), std::string::npos) << r.out;
}

// Every bad --fix and --sigma-column is refused before anything is fitted or written (no chart
// directory appears), naming the flag value or the file, line and column.
TEST_F(FitCsvTest, BadFixAndSigmaColumnAreClearErrorsAndWriteNothing) {
  const std::string csv = write("batch.csv", weibull_csv());
  const std::string chart = " --chart " + dir_ + "/never";
  const std::vector<std::pair<std::string, std::string>> fixes{
      {"weibull.k=1.2", "model weibull has no parameter 'k'"},
      {"weibul.n=1", "unknown model 'weibul'"},
      {"weibull.n=abc", "expected MODEL.PARAM=VALUE with a finite number VALUE"},
      {"weibull.n=nan", "expected MODEL.PARAM=VALUE with a finite number VALUE"},
      {"weibull.n", "expected MODEL.PARAM=VALUE"},
      {"weibull.n=9", "outside the model's range [0.1, 5]"},
      {"two_population.k_slow_per_s=0.1", "fix them together"},
      {"gaudin_trials.m=2", "skipped (needs --aperture-m and --diameters-m)"}};
  for (const auto& [value, says] : fixes) {
    const Result r = run("fit-csv " + csv + " --fix " + value + chart);
    EXPECT_EQ(r.exit_code, 2) << value;
    EXPECT_NE(r.err.find("--fix '" + value + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << value;
  }
  EXPECT_EQ(run("fit-csv " + csv + " --models first_order --fix weibull.n=1").exit_code, 2);  // not fitted

  auto bad_sigma = [&](const std::string& name, const std::string& cell) {
    return write(name, "t_s,fines,sd\n0,1,0.01\n0.5,0.8,0.01\n1,0.6," + cell + "\n1.5,0.5,0.01\n");
  };
  const std::vector<std::tuple<std::string, std::string, std::string>> cells{
      {"zero.csv", "0", "zero.csv:4:3: expected a 1-sigma uncertainty > 0 (column 'sd')"},
      {"neg.csv", "-0.01", "neg.csv:4:3: expected a 1-sigma uncertainty > 0 (column 'sd')"},
      {"blank.csv", "", "blank.csv:4:3: expected a finite number (1-sigma uncertainty, column 'sd')"},
      {"nan.csv", "nan", "nan.csv:4:3: expected a finite number (1-sigma uncertainty, column 'sd')"},
      {"inf.csv", "inf", "inf.csv:4:3: expected a finite number (1-sigma uncertainty, column 'sd')"}};
  for (const auto& [name, cell, says] : cells) {
    const Result r = run("fit-csv " + bad_sigma(name, cell) + " --sigma-column fines=sd" + chart);
    EXPECT_EQ(r.exit_code, 1) << name;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << name;
  }
  Result r = run("fit-csv " + csv + " --sigma-column fines=sd_fines" + chart);  // no such column
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("batch.csv:1:0: no column 'sd_fines' (--sigma-column)"), std::string::npos) << r.err;
  const std::string w = write("w.csv", weighted_csv());
  r = run("fit-csv " + w + " --sigma-column sd_fines" + chart);  // plain form needs one class column
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sigma-column 'sd_fines'"), std::string::npos) << r.err;
  r = run("fit-csv " + w + " --sigma-column coarse=sd_fines" + chart);  // no such class
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("has no class column 'coarse'"), std::string::npos) << r.err;
  r = run("fit-csv " + w + " --sigma-column fines=sd_fines --sigma-column fines=sd_near" + chart);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already has a sigma column"), std::string::npos) << r.err;
  EXPECT_EQ(run("fit-csv " + w + " --sigma-column =sd_fines").exit_code, 2);
  EXPECT_EQ(run("fit-csv " + w + " --absolute-sigma").exit_code, 2);  // nothing to be absolute about
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/never"));
}

}  // namespace
