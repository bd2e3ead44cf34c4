// The pure chart model (jobs/chart*.h): data tables as CSV, Pareto marking, model curves evaluated from
// stored parameters, study -> map cells, and the gnuplot scripts' series and titles. Process handling
// (jobs/charts/gnuplot.h) with the no-gnuplot path forced by SIEVEBENCH_GNUPLOT. Rendering with a real gnuplot is
// in tests/integration/chart_test.cpp.
#include "jobs/charts/chart.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "jobs/charts/chart_output.h"
#include "jobs/charts/chart_residual.h"
#include "jobs/charts/chart_study.h"
#include "jobs/charts/chart_table.h"
#include "jobs/charts/gnuplot.h"
#include "jobs/charts/palette.h"
#include "fitting/model_registry.h"
#include "jobs/io/csv.h"

namespace sievebench::jobs {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Rows of `t` where column `col` equals `value`.
std::vector<std::vector<std::string>> rows_where(const ChartTable& t, const std::string& col, const std::string& value) {
  std::vector<std::vector<std::string>> out;
  for (const auto& r : t.rows) {
    if (r[t.column(col)] == value) out.push_back(r);
  }
  return out;
}

std::size_t count_where(const ChartTable& t, const std::vector<std::pair<std::string, std::string>>& eqs) {
  std::size_t n = 0;
  for (const auto& r : t.rows) {
    bool all = true;
    for (const auto& [c, v] : eqs) all = all && r[t.column(c)] == v;
    n += all;
  }
  return n;
}

// ---- table and CSV --------------------------------------------------------------------------------

TEST(ChartTable, CsvQuotesOnlyWhereNeededAndRoundTrips) {
  ChartTable t;
  t.columns = {"label", "t_s", "note"};
  t.add_row({"plain", csv_number(0.1), ""});
  t.add_row({"a,b", csv_number(2.0), "say \"hi\"\nthen\r\tok"});
  EXPECT_EQ(t.rows[1][2], "say \"hi\" then  ok");  // one line per cell
  const std::string csv = to_csv(t);
  EXPECT_EQ(csv, "label,t_s,note\nplain,0.1,\n\"a,b\",2,\"say \"\"hi\"\" then  ok\"\n");
  const auto back = read_csv(csv, "chart.csv");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].fields, t.columns);
  EXPECT_EQ(back[1].fields, t.rows[0]);
  EXPECT_EQ(back[2].fields, t.rows[1]);
  EXPECT_THROW(t.add_row({"too", "few"}), std::invalid_argument);
  EXPECT_THROW((void)t.column("nope"), std::out_of_range);
}

TEST(ChartTable, NumbersRoundTripAndNonFiniteIsMissing) {
  EXPECT_EQ(csv_number(std::nan("")), "");
  EXPECT_EQ(csv_number(INFINITY), "");
  const double v = 0.1 + 0.2;
  EXPECT_EQ(std::stod(csv_number(v)), v);  // shortest round-trip text, exact
}

// ---- text helpers ---------------------------------------------------------------------------------

TEST(ChartText, LabelsQuotingAndFileNames) {
  EXPECT_EQ(axis_label("/motion/frequency_hz"), "frequency [Hz]\n(/motion/frequency_hz)");
  EXPECT_EQ(axis_label("/run/time_step/fraction_of_contact_time"),
            "fraction of contact time\n(/run/time_step/fraction_of_contact_time)");
  EXPECT_EQ(axis_label("/material/particle_particle/normal_stiffness_n_per_m"),
            "normal stiffness [N/m]\n(/material/particle_particle/normal_stiffness_n_per_m)");
  // Single-quoted pieces (no substitution), control bytes as double-quoted octal escapes.
  EXPECT_EQ(gnuplot_string("a \"b\" \\ c\nd"), "'a \"b\" \\ c'.\"\\012\".'d'");
  EXPECT_EQ(gnuplot_string("it's `id` @m"), "'it''s `id` @m'");
  EXPECT_EQ(gnuplot_string(""), "''");
  EXPECT_EQ(gnuplot_string("\n"), "\"\\012\"");
  EXPECT_EQ(gnuplot_string(std::string("a\0\tb", 4)), "'a'.\"\\357\\277\\275\".\"\\011\".'b'");
  EXPECT_EQ(file_stem_token("my sweep/1"), "my_sweep_1");
  EXPECT_EQ(file_stem_token(std::string(300, 'a')), std::string(kMaxStemTokenChars, 'a'));
  EXPECT_EQ(display_value("\"gear5\""), "gear5");
  EXPECT_EQ(display_value("0.05"), "0.05");
  EXPECT_EQ(setting_label({{"/run/integrator", "\"verlet\""}, {"/run/time_step/fraction_of_contact_time", "0.05"}}),
            "integrator=verlet, fraction_of_contact_time=0.05");
}

// ---- pareto ---------------------------------------------------------------------------------------

ParetoPoint point(std::string label, double cost, double error, std::string group = "g") {
  ParetoPoint p;
  p.label = std::move(label);
  p.group = std::move(group);
  p.cost_cpu_s = cost;
  p.error = error;
  return p;
}

TEST(ChartPareto, FrontIsTheNonDominatedSetOfPlaceablePoints) {
  // Hand-checked: b is dominated by a (cost 2 > 1, error 0.6 > 0.5); d by c (same cost, larger error);
  // e equals a (neither strictly better: both stay); f has cost 0 (not on a log axis); g no error.
  const std::vector<ParetoPoint> pts = {point("a", 1, 0.5),   point("b", 2, 0.6),  point("c", 3, 0.2),
                                        point("d", 3, 0.25),  point("e", 1, 0.5),  point("f", 0, 0.0),
                                        point("g", 0.5, NAN), point("h", 10, 0.0)};
  EXPECT_EQ(pareto_front(pts), (std::vector<bool>{true, false, true, false, true, false, false, true}));
}

TEST(ChartPareto, CsvMarksThePointsAsPassedFrontFirstAndScriptHasSeries) {
  ParetoChartInput in;
  in.stem = "pareto_s";
  in.title = "accuracy vs cost: sweep s";
  in.error_column = "max_abs_delta_r";
  in.error_label = "max |ΔR|";
  in.tolerance = 0.02;
  in.points = {point("slow", 10, 0.0, "verlet"), point("fast", 1, 0.1, "euler"), point("mid", 3, 0.01, "verlet"),
               point("broken", NAN, NAN, "euler")};
  in.points[0].pareto = true;
  in.points[2].pareto = true;  // marked as given, even though the chart would not decide it
  in.points[3].verdict = "unstable";
  const Chart c = pareto_chart(in);
  EXPECT_EQ(c.data.columns, (std::vector<std::string>{"label", "group", "verdict", "cost_cpu_s", "max_abs_delta_r", "pareto",
                                                     "plot_y", "label_x", "label_y", "label_align"}));
  ASSERT_EQ(c.data.rows.size(), 4u);
  // Front rows first, by ascending cost (so the connecting line is one contiguous series).
  EXPECT_EQ(c.data.rows[0][0], "mid");
  EXPECT_EQ(c.data.rows[1][0], "slow");
  EXPECT_EQ(c.data.rows[2][0], "fast");
  EXPECT_EQ(c.data.rows[3][0], "broken");
  EXPECT_EQ(c.data.rows[0][5], "1");
  EXPECT_EQ(c.data.rows[2][5], "0");
  EXPECT_EQ(c.data.rows[3][3], "");  // missing cost stays missing
  ASSERT_EQ(c.notes.size(), 1u);
  EXPECT_TRUE(contains(c.notes[0], "broken (unstable)"));
  EXPECT_TRUE(contains(c.plot, "set logscale x"));
  EXPECT_TRUE(contains(c.plot, "title 'verlet'"));
  EXPECT_TRUE(contains(c.plot, "title 'euler'"));
  EXPECT_TRUE(contains(c.plot, "title 'Pareto front'"));
  EXPECT_TRUE(contains(c.plot, "set arrow 1 from graph 0, first 0.02 to graph 1, first 0.02 nohead"));
  EXPECT_TRUE(contains(c.plot, "set yrange [0:0.108]"));  // up to the largest error 0.1 plus 8 %
  EXPECT_TRUE(contains(c.plot, "title 'tolerance 0.02'"));
  EXPECT_TRUE(contains(c.plot, ":1 with labels"));  // by column number (strcol cuts quoted commas)
  EXPECT_TRUE(contains(c.plot, "'pareto_s.csv'"));
}

// Log error axis: logscale y, range a factor 2 around the positive errors and the tolerance
// (0.001 .. 0.1 -> [0.0005:0.2]); a point with error <= 0 is drawn in a band above the data (band
// at 1.6 x 0.2 = 0.32, range to 1.8 x 0.32 = 0.576) and named in the notes; the linear default has
// no logscale y and no band.
TEST(ChartPareto, LogErrorAxisPlacesOnlyPositiveErrors) {
  ParetoChartInput in;
  in.stem = "pareto_log";
  in.title = "restitution error vs cost";
  in.tolerance = 0.005;
  in.log_error = true;
  in.points = {point("exact", 4, 0.0, "a"), point("vv", 1, 0.04, "a"), point("ext", 1.1, 0.001, "a"),
               point("euler", 0.9, 0.1, "b")};
  const Chart c = pareto_chart(in);
  EXPECT_TRUE(contains(c.plot, "set logscale y"));
  EXPECT_TRUE(contains(c.plot, "set yrange [0.0005:0.576]"));
  EXPECT_TRUE(contains(c.plot, "title 'no error (unstable / failed)'"));
  // "exact" (the dearest: last row) at the band height 0.32 (round-off of 0.2 x 1.6 only).
  EXPECT_NEAR(std::stod(c.data.rows.back()[c.data.column("plot_y")]), 0.32, 1e-12);
  ASSERT_EQ(c.notes.size(), 1u);
  EXPECT_TRUE(contains(c.notes[0], "exact: error 0 <= 0 on the log error axis"));
  in.log_error = false;
  const Chart linear = pareto_chart(in);
  EXPECT_FALSE(contains(linear.plot, "set logscale y"));
  EXPECT_FALSE(contains(linear.plot, "no error (unstable / failed)"));
  EXPECT_TRUE(linear.notes.empty());
}

TEST(ChartPareto, GroupsLoseCommasAndMultiLineTitlesStayComments) {
  ParetoChartInput in;
  in.stem = "p";
  in.title = "first line\nsecond = line";
  in.points = {point("a, b", 1, 0.1, "euler, dt/20")};
  const Chart c = pareto_chart(in);
  EXPECT_EQ(c.data.rows[0][c.data.column("group")], "euler; dt/20");
  EXPECT_EQ(c.data.rows[0][c.data.column("label")], "a, b");  // labels are read by column number: kept
  EXPECT_TRUE(contains(c.plot, "strcol('group') eq 'euler; dt/20'"));
  const std::string gp = gnuplot_script(c);
  std::istringstream lines(gp.substr(0, gp.find("do for")));
  for (std::string line; std::getline(lines, line);) EXPECT_EQ(line.rfind('#', 0), 0u) << line;
}

TEST(ChartPareto, FromUserCsvComputesTheFrontAndNamesBadFields) {
  const std::string csv =
      "label,group,cost_cpu_s,error,extra\n"
      "euler dt/20,euler,0.5,0.12,x\n"
      "verlet dt/20,verlet,0.6,0.039,x\n"
      "gear5 dt/20,gear,1.4,0.004,x\n"
      "gear5 dt/10,gear,1.5,0.02,x\n";
  const ParetoChartInput in = pareto_input_from_csv(csv, "bench/restitution.csv");
  EXPECT_EQ(in.stem, "pareto_restitution");
  ASSERT_EQ(in.points.size(), 4u);
  EXPECT_EQ(in.points[2].group, "gear");
  EXPECT_DOUBLE_EQ(in.points[1].error, 0.039);
  EXPECT_TRUE(in.points[0].pareto);
  EXPECT_TRUE(in.points[1].pareto);
  EXPECT_TRUE(in.points[2].pareto);
  EXPECT_FALSE(in.points[3].pareto);  // dearer and less accurate than gear5 dt/20

  try {
    pareto_input_from_csv("label,cost_cpu_s\na,1\n", "x.csv");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "no column 'error'")) << e.what();
  }
  try {
    pareto_input_from_csv("label,cost_cpu_s,error\na,1,0.1\nb,fast,0.2\n", "x.csv");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "line 3, column cost_cpu_s")) << e.what();
  }
  EXPECT_THROW(pareto_input_from_csv("label,cost_cpu_s,error\n", "x.csv"), std::invalid_argument);
}

// ---- residual -------------------------------------------------------------------------------------

db::ResidualCurve curve(int index, const std::string& name, double d_m, double w0, double k_per_s) {
  db::ResidualCurve c;
  c.size_class = index;
  c.name = name;
  c.diameter_m = d_m;
  c.initial_mass_kg = w0;
  c.initial_count = 10;
  for (int i = 0; i <= 10; ++i) {
    const double t = 0.1 * i;
    c.t_s.push_back(t);
    c.mass_kg.push_back(w0 * std::exp(-k_per_s * t));
    c.count.push_back(10);
  }
  return c;
}

db::FitRecord fit(int scope, const std::string& model, const std::string& status, const std::string& params) {
  db::FitRecord f;
  f.scope = scope;
  f.model = model;
  f.status = status;
  f.params_json = params;
  return f;
}

const ResidualPanel& panel(const ResidualChartInput& in, int scope) {
  for (const auto& p : in.panels) {
    if (p.scope == scope) return p;
  }
  throw std::runtime_error("no panel " + std::to_string(scope));
}

const ModelCurve& model(const ResidualPanel& p, const std::string& name) {
  for (const auto& m : p.models) {
    if (m.model == name) return m;
  }
  throw std::runtime_error("no model " + name);
}

class ResidualInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Deck: square holes a = 5 mm, bars w = 1 mm; class 2 (7 mm) cannot pass and is not fitted.
    deck_.aperture_m = 0.005;
    deck_.wire_width_m = 0.001;
    classes_ = {curve(0, "fines", 0.003, 0.02, 2.0), curve(1, "near", 0.0045, 0.01, 0.5),
                curve(2, "over", 0.007, 0.03, 0.0)};
    fits_ = {fit(0, "first_order", "ok", R"({"k_per_s": 2})"),
             fit(-1, "weibull", "poor_fit", R"({"tau_s": 1.2, "n": 0.9})"),
             fit(-1, "gaudin_trials", "ok", R"({"nu_per_s": 3, "m": 2})"),
             fit(0, "power_law", "ok", R"({"c_per_s_pow_b": 0.5, "b": 1})"),
             fit(1, "nth_order", "no_passage", R"({"k": null, "n": null})")};
    in_ = residual_input(classes_, fits_, deck_);
  }
  fitting::DeckGeometry deck_;
  std::vector<db::ResidualCurve> classes_;
  std::vector<db::FitRecord> fits_;
  ResidualChartInput in_;
};

TEST_F(ResidualInputTest, PanelsAreTheFittedScopesWithTheStoredSamples) {
  ASSERT_EQ(in_.panels.size(), 3u);  // class 0, class 1, whole undersize; oversize class 2 excluded
  const ResidualPanel& fines = panel(in_, 0);
  EXPECT_EQ(fines.label, "class 0 fines, d = 3 mm");
  ASSERT_EQ(fines.t_s.size(), 11u);
  EXPECT_NEAR(fines.remaining_fraction[5], std::exp(-2.0 * 0.5), 1e-12);  // stored mass / initial mass
  // Undersize by mass: (0.02 e^{-2t} + 0.01 e^{-0.5t}) / 0.03.
  EXPECT_NEAR(panel(in_, -1).remaining_fraction[10], (0.02 * std::exp(-2.0) + 0.01 * std::exp(-0.5)) / 0.03, 1e-12);
}

TEST_F(ResidualInputTest, ModelsAreEvaluatedFromStoredParametersOnAFineGrid) {
  const ModelCurve& fo = model(panel(in_, 0), "first_order");
  ASSERT_EQ(fo.t_s.size(), static_cast<std::size_t>(kResidualGridPoints));
  EXPECT_DOUBLE_EQ(fo.t_s.front(), 0.0);
  EXPECT_DOUBLE_EQ(fo.t_s.back(), 1.0);  // last sample time
  // R = exp(-k t), the same closed form evaluated twice: equal up to rounding.
  for (std::size_t i = 0; i < fo.t_s.size(); i += 20) EXPECT_NEAR(fo.remaining_fraction[i], std::exp(-2.0 * fo.t_s[i]), 1e-12);
  EXPECT_TRUE(fo.usable);
  const ModelCurve& wb = model(panel(in_, -1), "weibull");
  EXPECT_FALSE(wb.usable);  // poor_fit: drawn dashed
  EXPECT_NEAR(wb.remaining_fraction[100], std::exp(-std::pow(0.5 / 1.2, 0.9)), 1e-12);
}

TEST_F(ResidualInputTest, JointModelIsDrawnPerClassAndAsTheMassWeightedUndersizeMixture) {
  // Gaudin: R_i = (1 - p_i)^(nu t), p_i = ((a - d_i)/(a + w))^m; fines: ((5-3)/6)^2 = 1/9.
  const double p0 = 1.0 / 9.0, p1 = std::pow(0.5 / 6.0, 2.0);
  const ModelCurve& g0 = model(panel(in_, 0), "gaudin_trials");
  const ModelCurve& g1 = model(panel(in_, 1), "gaudin_trials");
  const ModelCurve& gu = model(panel(in_, -1), "gaudin_trials");
  const std::size_t k = 200;  // t = 1 s
  EXPECT_NEAR(g0.remaining_fraction[k], std::pow(1.0 - p0, 3.0), 1e-12);
  EXPECT_NEAR(g1.remaining_fraction[k], std::pow(1.0 - p1, 3.0), 1e-12);
  EXPECT_NEAR(gu.remaining_fraction[k], (0.02 * std::pow(1.0 - p0, 3.0) + 0.01 * std::pow(1.0 - p1, 3.0)) / 0.03, 1e-12);
}

TEST_F(ResidualInputTest, WindowedModelStopsAtItsWindowAndUnfittedModelsAreNoted) {
  // power_law E = c t^b = 0.5 t reaches the window limit E = 0.3 at t = 0.6 s (grid step 5 ms).
  const ModelCurve& pl = model(panel(in_, 0), "power_law");
  ASSERT_FALSE(pl.t_s.empty());
  for (double r : pl.remaining_fraction) EXPECT_LE(1.0 - r, kPowerLawWindowMaxPassed);
  EXPECT_NEAR(pl.t_s.back(), 0.6, 0.0051);
  EXPECT_THROW(model(panel(in_, 1), "nth_order"), std::runtime_error);
  bool noted = false;
  for (const auto& n : in_.notes) noted = noted || contains(n, "nth_order (class 1, no_passage)");
  EXPECT_TRUE(noted);
}

TEST_F(ResidualInputTest, ChartCsvHasOneRowGroupPerModelAndScriptNamesThem) {
  in_.sweep_name = "dt-study";
  in_.job_id = 7;
  in_.run_id = 5;
  in_.seed = 3;
  in_.setting = {{"/run/time_step/fraction_of_contact_time", "0.05"}};
  const Chart c = residual_chart(in_);
  EXPECT_EQ(c.stem, "residual_7");
  EXPECT_EQ(c.data.columns,
            (std::vector<std::string>{"scope", "curve", "series", "model", "fit_status", "t_s", "remaining_fraction"}));
  EXPECT_EQ(count_where(c.data, {{"scope", "0"}, {"series", "data"}}), 11u);
  EXPECT_EQ(count_where(c.data, {{"scope", "0"}, {"model", "first_order"}}), static_cast<std::size_t>(kResidualGridPoints));
  EXPECT_EQ(count_where(c.data, {{"scope", "-1"}, {"model", "gaudin_trials"}}), static_cast<std::size_t>(kResidualGridPoints));
  EXPECT_EQ(count_where(c.data, {{"scope", "2"}}), 0u);
  // Words and units, not raw keys (fraction_of_contact_time=0.05) in the title.
  EXPECT_TRUE(contains(c.title, "sweep dt-study, job 7 (run 5, seed 3)\nfraction of contact time = 0.05")) << c.title;
  EXPECT_TRUE(contains(c.plot, "set multiplot layout 2,2"));
  EXPECT_TRUE(contains(c.plot, "title 'DEM run'"));
  EXPECT_TRUE(contains(c.plot, "title 'first_order'"));
  EXPECT_TRUE(contains(c.plot, "title 'weibull (poor_fit)'"));
  EXPECT_TRUE(contains(c.plot, "strcol('model') eq 'gaudin_trials'"));
  EXPECT_TRUE(contains(c.plot, "set xlabel 'time since vibration start t [s]'"));
  EXPECT_TRUE(contains(c.plot, "set ylabel 'remaining mass fraction R [-]'"));

  const std::string gp = gnuplot_script(c, PngTerminal::pngcairo);
  EXPECT_TRUE(contains(gp, "set terminal pngcairo noenhanced size 1440,1120"));
  EXPECT_TRUE(contains(gp, "set terminal svg noenhanced"));
  EXPECT_TRUE(contains(gp, "set output 'residual_7'.'.'.ext"));
  EXPECT_TRUE(contains(gp, "set datafile columnheaders"));
  EXPECT_TRUE(contains(gnuplot_script(c, PngTerminal::png), "set terminal png noenhanced"));
}

// ---- ranking --------------------------------------------------------------------------------------

fitting::ModelSummary summary(std::string model, double mean_rank, int n_ranked) {
  fitting::ModelSummary m;
  m.model = std::move(model);
  m.mean_rank = mean_rank;
  m.n_ranked = n_ranked;
  m.n_runs = 2;
  m.win_rate = mean_rank == 1.0 ? 1.0 : 0.0;
  return m;
}

TEST(ChartRanking, HeatmapCellsPerModelAndValueWithUnrankedCellsMarked) {
  ParameterRanking by;
  by.parameter = "/motion/frequency_hz";
  by.groups = {{"20", {summary("first_order", 2.5, 2), summary("weibull", 1.0, 2), summary("power_law", NAN, 0)}},
               {"30", {summary("first_order", 1.5, 2), summary("weibull", 1.5, 2)}}};
  const Chart c = ranking_chart("freq", by, 4, 8);
  EXPECT_EQ(c.stem, "ranking_freq");
  ASSERT_EQ(c.data.rows.size(), 6u);  // 3 models x 2 values
  for (const std::string m : {"first_order", "weibull", "power_law"}) EXPECT_EQ(rows_where(c.data, "model", m).size(), 2u);
  const auto fo20 = rows_where(c.data, "label", "2.50");
  ASSERT_EQ(fo20.size(), 1u);
  EXPECT_EQ(fo20[0][c.data.column("model")], "first_order");
  EXPECT_EQ(fo20[0][c.data.column("value")], "20");
  EXPECT_EQ(fo20[0][c.data.column("mean_rank")], "2.5");
  EXPECT_EQ(rows_where(c.data, "label", "n/a").size(), 2u);  // power_law never ranked; absent at 30
  EXPECT_EQ(rows_where(c.data, "mean_rank", "").size(), 2u);
  EXPECT_TRUE(contains(c.title, "sweep freq by /motion/frequency_hz (4 runs, 8 curves compared)"));
  EXPECT_TRUE(contains(c.plot, "set xtics ('20' 0, '30' 1)"));
  // Rows by rank (weibull averages 1.25, first_order 2.0, power_law never ranked), viridis palette.
  EXPECT_TRUE(contains(c.plot, "set ytics ('weibull' 0, 'first_order' 1, 'power_law' 2)"));
  EXPECT_TRUE(contains(c.plot, "set palette defined (0 '#fde725'"));
  EXPECT_FALSE(contains(c.plot, "#d73027"));
  EXPECT_TRUE(contains(c.plot, "set xlabel 'frequency [Hz]'.\"\\012\".'(/motion/frequency_hz)'"));
  EXPECT_TRUE(contains(c.plot, "set cbrange [1:3]"));
  EXPECT_TRUE(contains(c.plot, "with boxxyerror"));
  EXPECT_TRUE(contains(c.plot, "with labels"));
}

// ---- study adapters and stability -----------------------------------------------------------------

SettingSummary setting(std::string integrator, std::string frac, Verdict v, double d, double cpu, bool pareto = false) {
  SettingSummary s;
  s.setting = {{"/run/integrator", "\"" + integrator + "\""}, {"/run/time_step/fraction_of_contact_time", frac}};
  s.verdict = v;
  s.max_abs_delta_r = d;
  s.median_cpu_s = cpu;
  s.pareto = pareto;
  return s;
}

Study small_study() {
  Study s;
  s.sweep_name = "stab";
  s.axes = {"/run/integrator", "/run/time_step/fraction_of_contact_time"};
  s.options.tolerance_max_abs_delta_r = 0.02;
  s.reference_index = 0;
  s.settings = {setting("verlet", "0.02", Verdict::reference, 0.0, 4.0, true),
                setting("verlet", "0.2", Verdict::ok, 0.01, 0.5, true),
                setting("verlet", "1.2", Verdict::unstable, NAN, NAN),
                setting("euler", "0.02", Verdict::ok, 0.015, 3.5),
                setting("euler", "0.2", Verdict::wrong, 0.08, 0.4, true)};
  return s;
}

TEST(ChartStudy, ResolveAxisByPointerOrUniqueLastToken) {
  const std::vector<std::string> axes = {"/run/integrator", "/run/time_step/fraction_of_contact_time", "/a/x", "/b/x"};
  EXPECT_EQ(resolve_axis(axes, "integrator", "--x"), "/run/integrator");
  EXPECT_EQ(resolve_axis(axes, "/b/x", "--x"), "/b/x");
  try {
    resolve_axis(axes, "x", "--y");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "names several axes")) << e.what();
  }
  try {
    resolve_axis(axes, "frequency_hz", "--x");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "--x: 'frequency_hz' is not a swept axis (swept: /run/integrator,")) << e.what();
  }
}

TEST(ChartStudy, ParetoInputTakesTheStudysVerdictsAndFront) {
  const ParetoChartInput in = pareto_input(small_study());
  ASSERT_EQ(in.points.size(), 5u);
  EXPECT_EQ(in.points[1].label, "integrator=verlet, fraction_of_contact_time=0.2");
  EXPECT_EQ(in.points[1].group, "integrator=verlet");
  EXPECT_EQ(in.points[4].verdict, "wrong");
  EXPECT_TRUE(in.points[4].pareto);
  EXPECT_FALSE(in.points[3].pareto);
  ASSERT_TRUE(in.tolerance);
  EXPECT_DOUBLE_EQ(*in.tolerance, 0.02);
  EXPECT_EQ(in.error_column, "max_abs_delta_r");
  EXPECT_TRUE(contains(in.title, "sweep stab over integrator x fraction_of_contact_time"));
  EXPECT_TRUE(contains(in.title, "reference integrator=verlet, fraction_of_contact_time=0.02"));
}

TEST(ChartStudy, StabilityCellsCoverTheGridAndMissingCellsAreNoData) {
  const StabilityChartInput in = stability_input(small_study());
  EXPECT_EQ(in.x_axis, "/run/integrator");
  EXPECT_EQ(in.y_axis, "/run/time_step/fraction_of_contact_time");
  EXPECT_EQ(in.x_values, (std::vector<std::string>{"\"verlet\"", "\"euler\""}));
  EXPECT_EQ(in.y_values, (std::vector<std::string>{"0.02", "0.2", "1.2"}));
  const Chart c = stability_chart(in);
  ASSERT_EQ(c.data.rows.size(), 6u);  // 2 x 3 grid; euler at 1.2 was never run
  const auto missing = rows_where(c.data, "verdict", "no_data");
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0][c.data.column("x_value")], "euler");
  EXPECT_EQ(missing[0][c.data.column("y_value")], "1.2");
  for (const std::string v : {"reference", "ok", "wrong", "unstable"}) {
    EXPECT_FALSE(rows_where(c.data, "verdict", v).empty()) << v;
  }
  EXPECT_EQ(rows_where(c.data, "verdict", "failed").size(), 0u);
  // A key entry exactly for each category present.
  EXPECT_TRUE(contains(c.plot, "title 'unstable'"));
  EXPECT_TRUE(contains(c.plot, "title 'stable but wrong (beyond tolerance)'"));
  EXPECT_TRUE(contains(c.plot, "title 'no data'"));
  EXPECT_FALSE(contains(c.plot, "title 'failed (other cause)'"));
  EXPECT_TRUE(contains(c.title, "stability map: sweep stab, integrator x fraction_of_contact_time"));
  EXPECT_TRUE(contains(c.title, "tolerance max |ΔR| = 0.02"));
  EXPECT_EQ(rows_where(c.data, "label", "0.08").size(), 1u);  // the wrong cell carries its |ΔR|
}

TEST(ChartStudy, StabilitySwapsAxesAndMergesAThirdAxisIntoTheWorstVerdict) {
  Study s = small_study();
  const StabilityChartInput swapped = stability_input(s, "fraction_of_contact_time", "integrator");
  EXPECT_EQ(swapped.x_axis, "/run/time_step/fraction_of_contact_time");
  // One axis only: a single row, y empty.
  Study one = s;
  one.axes = {"/run/integrator"};
  const StabilityChartInput row = stability_input(one, "integrator");
  EXPECT_EQ(row.y_axis, "");
  ASSERT_EQ(row.cells.size(), 2u);
  // verlet merges reference, ok, unstable -> unstable with the largest finite |dR|.
  EXPECT_EQ(row.cells[0].verdict, "unstable");
  EXPECT_EQ(row.cells[0].n_settings, 3);
  EXPECT_DOUBLE_EQ(row.cells[0].max_abs_delta_r, 0.01);
  EXPECT_EQ(row.cells[1].verdict, "wrong");
  EXPECT_EQ(stability_chart(row).data.rows.size(), 2u);
  EXPECT_THROW(stability_input(s, "integrator", "/run/integrator"), std::runtime_error);
  Study none = s;
  none.axes.clear();
  EXPECT_THROW(stability_input(none), std::runtime_error);
}

TEST(ChartStudy, StabilityChartRejectsUnknownVerdictAndValue) {
  StabilityChartInput in;
  in.sweep_name = "x";
  in.x_axis = "/a";
  in.x_values = {"1"};
  in.cells = {{"1", "", "exploded", NAN, 1}};
  EXPECT_THROW(stability_chart(in), std::invalid_argument);
  in.cells = {{"2", "", "ok", NAN, 1}};
  EXPECT_THROW(stability_chart(in), std::invalid_argument);
}

// ---- gnuplot process and the no-gnuplot path ----------------------------------------------------

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ChartGnuplot, EnvironmentVariableForcesMissingGnuplot) {
  ScopedEnv env(kGnuplotEnv, "/nonexistent");
  const GnuplotLocation loc = find_gnuplot();
  EXPECT_FALSE(loc.path);
  EXPECT_EQ(loc.looked_at, "SIEVEBENCH_GNUPLOT=/nonexistent");
}

TEST(ChartGnuplot, RunProcessCapturesOutputExitCodeAndTimesOut) {
  const ProcessOutcome echo = run_process({"/bin/echo", "hello", "world"}, "/", 10.0);
  EXPECT_EQ(echo.exit_code, 0);
  EXPECT_EQ(echo.output, "hello world\n");
  const ProcessOutcome missing = run_process({"/nonexistent/binary"}, "/", 10.0);
  EXPECT_EQ(missing.exit_code, 127);
  const ProcessOutcome slow = run_process({"/bin/sleep", "5"}, "/", 0.2);
  EXPECT_TRUE(slow.timed_out);
  EXPECT_EQ(slow.signal, SIGKILL);
}

TEST(ChartGnuplot, WithoutGnuplotTheDataAndScriptAreStillWritten) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("chart_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ParetoChartInput in;
  in.stem = "pareto_x";
  in.title = "t";
  in.points = {point("a", 1, 0.1)};
  in.points[0].pareto = true;
  const Chart c = pareto_chart(in);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "pareto_x.png") << "stale";
  const ChartFiles f = write_chart(c, dir, GnuplotLocation{std::nullopt, "PATH=/nowhere"});
  EXPECT_FALSE(f.rendered);
  EXPECT_TRUE(contains(f.message, "gnuplot not found (PATH=/nowhere; set SIEVEBENCH_GNUPLOT")) << f.message;
  std::ifstream csv(f.csv);
  const std::string text((std::istreambuf_iterator<char>(csv)), {});
  EXPECT_EQ(text, to_csv(c.data));
  EXPECT_GT(std::filesystem::file_size(f.script), 0u);
  EXPECT_FALSE(std::filesystem::exists(f.png));  // a stale image is removed, never left as if current
  std::filesystem::remove_all(dir);
}

// ---- injection: no text reaches gnuplot as code -----------------------------------------------------

// Texts with every gnuplot metacharacter (backquotes, $( ), system(), breaking out of either quote
// kind, newline + `!` shell escape, @macro, ';', a final backslash, CR/TAB): each would create a
// marker file m<n> in `d` if gnuplot or a shell it started ran any part of it, and each carries a
// tag "tag<n>ok" that must be drawn as text.
std::vector<std::string> hostile_texts(const std::filesystem::path& d) {
  const std::string p = d.string() + "/";
  return {
      "tag1ok `touch " + p + "m1`",
      "tag2ok $(touch " + p + "m2)",
      "tag3ok system(\"touch " + p + "m3\")",
      "tag4ok '.system('touch " + p + "m4').'",
      "tag5ok \".system(\"touch " + p + "m5\").\" \\`touch " + p + "m5b\\`",
      "tag6ok\n!touch " + p + "m6\nsystem 'touch " + p + "m6b'",
      "tag7ok @mac ; system 'touch " + p + "m7' ; print 1",
      "tag8ok ends in a backslash \\",
      "tag9ok \r\t`touch " + p + "m9` ' \"",
  };
}

std::string json_string(const std::string& text) { return nlohmann::json(text).dump(); }

class ChartInjection : public ::testing::Test {
 protected:
  void SetUp() override {
    gnuplot_ = find_gnuplot();
    if (!gnuplot_.path) GTEST_SKIP() << "gnuplot not installed (bootstrap.sh installs gnuplot-nox)";
    std::string tmpl = (std::filesystem::temp_directory_path() / "chart_injection_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    texts_ = hostile_texts(dir_);
    for (const auto& t : texts_) all_ += (all_.empty() ? "" : " | ") + t;
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }

  // Renders `c` into dir_/out with the real gnuplot; then nothing but the chart's four files exists
  // under dir_, and the SVG shows every tag in `tags`.
  void render_and_check(const Chart& c, const std::vector<std::string>& tags) {
    SCOPED_TRACE(c.kind);
    const ChartFiles f = write_chart(c, dir_ / "out", gnuplot_);
    ASSERT_TRUE(f.rendered) << f.message;
    std::set<std::string> names;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir_)) {
      names.insert(std::filesystem::relative(e.path(), dir_).string());
    }
    std::set<std::string> expected = {"out", "out/" + c.stem + ".csv", "out/" + c.stem + ".gp",
                                      "out/" + c.stem + ".png", "out/" + c.stem + ".svg"};
    if (f.has_pdf) expected.insert("out/" + c.stem + ".pdf");
    EXPECT_EQ(names, expected);  // no marker file m<n>: nothing ran
    std::ifstream in(f.svg);
    const std::string svg((std::istreambuf_iterator<char>(in)), {});
    for (const auto& tag : tags) EXPECT_TRUE(contains(svg, tag)) << tag << " not drawn";
    std::filesystem::remove_all(dir_ / "out");
  }

  static std::vector<std::string> tags(std::size_t n) {
    std::vector<std::string> out;
    for (std::size_t i = 1; i <= n; ++i) out.push_back("tag" + std::to_string(i) + "ok");
    return out;
  }

  GnuplotLocation gnuplot_;
  std::filesystem::path dir_;
  std::vector<std::string> texts_;
  std::string all_;  // every text, one title
};

TEST_F(ChartInjection, ResidualTitlesKeysAndPanelLabelsAreText) {
  ResidualChartInput in;
  in.sweep_name = all_;
  in.job_id = 3;
  in.setting = {{"/a/" + texts_[0], json_string(texts_[1])}};
  for (std::size_t k = 0; k < texts_.size(); ++k) {
    ResidualPanel p;
    p.scope = static_cast<int>(k);
    p.label = texts_[k];  // class labels come from the scene
    p.t_s = {0.0, 1.0};
    p.remaining_fraction = {1.0, 0.5};
    p.models.push_back(ModelCurve{"first_order", texts_[k], false, {0.0, 1.0}, {1.0, 0.4}});  // status in the key
    in.panels.push_back(p);
  }
  in.notes = texts_;  // script comments
  render_and_check(residual_chart(in), tags(texts_.size()));
}

TEST_F(ChartInjection, RankingTitleAxisAndTicLabelsAreText) {
  ParameterRanking by;
  by.parameter = "/x/" + texts_[5];
  for (const auto& t : texts_) by.groups.push_back({json_string(t), {summary(t, 1.0, 1)}});
  render_and_check(ranking_chart(all_, by, 9, 9), tags(texts_.size()));
}

TEST_F(ChartInjection, ParetoTitleLabelsGroupsAndErrorLabelAreText) {
  ParetoChartInput in;
  in.stem = "pareto_" + file_stem_token(all_);
  in.title = all_;
  in.error_label = texts_[6];
  in.tolerance = 0.1;
  for (std::size_t k = 0; k < texts_.size(); ++k) {
    in.points.push_back(point(texts_[k], 1.0 + static_cast<double>(k), 0.5 / (1.0 + static_cast<double>(k)), texts_[k]));
  }
  const std::vector<bool> front = pareto_front(in.points);
  for (std::size_t k = 0; k < front.size(); ++k) in.points[k].pareto = front[k];
  render_and_check(pareto_chart(in), tags(texts_.size()));
}

TEST_F(ChartInjection, StabilityTitleAxesAndValuesAreText) {
  StabilityChartInput in;
  in.sweep_name = all_;
  in.x_axis = "/x/" + texts_[0];
  in.y_axis = "/y/" + texts_[5];
  for (std::size_t k = 0; k < 5; ++k) in.x_values.push_back(json_string(texts_[k]));
  for (std::size_t k = 5; k < texts_.size(); ++k) in.y_values.push_back(json_string(texts_[k]));
  in.tolerance_max_abs_delta_r = 0.02;
  in.cells.push_back({in.x_values[0], in.y_values[0], "ok", 0.01, 1});
  render_and_check(stability_chart(in), tags(texts_.size()));
}

Study small_study_for_pareto() { return small_study(); }

// ---- defects of the charts a user reported, one test each -----------------------------------------

TEST(ChartDefects, AxisValuesInLabelsHaveAtMostFourSignificantDigits) {
  // A dt/t_c of 1/16 computed in floating point used to show as 0.06250000000000011.
  EXPECT_EQ(display_value("0.06250000000000011"), "0.0625");
  EXPECT_EQ(display_value("0.1234567"), "0.1235");
  EXPECT_EQ(display_value("25"), "25");  // integers as typed
  EXPECT_EQ(display_value("\"0.06250000000000011\""), "0.06250000000000011");  // strings as typed
  EXPECT_EQ(setting_label({{"/run/time_step/fraction_of_contact_time", "0.06250000000000011"}}),
            "fraction_of_contact_time=0.0625");
  EXPECT_EQ(setting_caption({{"/motion/frequency_hz", "25"}, {"/motion/amplitude_m", "0.0020000000000000005"}}),
            "frequency = 25 Hz, amplitude = 0.002 m");
}

TEST(ChartDefects, LongTitlesAreWrappedAndGetATopMarginForEveryLine) {
  const std::string title = "model ranking: sweep a-rather-long-sweep-name by /run/time_step/fraction_of_contact_time "
                            "(120 runs, 480 curves compared)\ncell = mean AICc rank within each curve, 1 = best; "
                            "grey = not ranked; best overall: first_order_residue (average mean rank 1.25)";
  const std::string wrapped = wrap_text(title, 60);
  std::istringstream lines(wrapped);
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) EXPECT_LE(line.size(), 60u) << line;
  EXPECT_GE(n, 4);
  // Words survive intact and in order.
  std::string flat = wrapped;
  std::replace(flat.begin(), flat.end(), '\n', ' ');
  std::string flat_title = title;
  std::replace(flat_title.begin(), flat_title.end(), '\n', ' ');
  EXPECT_EQ(flat, flat_title);
  const std::string cmd = title_commands(title, 600);  // (600 - 40) / 9 = 62 characters per line
  const int lines_out = 1 + static_cast<int>(std::count(cmd.begin(), cmd.end(), '\\'));  // one "\012" per break
  EXPECT_GE(lines_out, 4);
  EXPECT_TRUE(contains(cmd, "set tmargin " + std::to_string(static_cast<int>(std::ceil(1.35 * lines_out + 1.5)))))
      << cmd;
}

TEST(ChartDefects, ParetoLabelsDoNotOverlapRangeFitsTheDataUnstableIsShownErrorIsNamed) {
  // Five settings clustered within a few percent in cost and error (they used to be labelled on top
  // of each other), costs <= 1.2 s (the x axis used to run to 30 s), one unstable setting with a cost
  // but no error (it used to be dropped, with a note on stderr only).
  ParetoChartInput in;
  in.stem = "p";
  in.title = "t";
  in.error_label = "error: max |ΔR(t)| against the reference [-] (lower = more accurate)";
  in.points = {point("dt=0.02", 1.2, 0.0100), point("dt=0.025", 1.15, 0.0102), point("dt=0.03", 1.1, 0.0104),
               point("dt=0.035", 1.05, 0.0106), point("dt=0.04", 1.0, 0.0108), point("dt=0.2", 0.2, 0.05)};
  ParetoPoint unstable = point("dt=1.5", 0.1, NAN);
  unstable.verdict = "unstable";
  in.points.push_back(unstable);
  const Chart c = pareto_chart(in);
  // x range: a factor 1.5 below the cheapest (0.1 s) and 2 above the dearest (1.2 s).
  EXPECT_TRUE(contains(c.plot, "set xrange [0.0666667:2.4]")) << c.plot;
  // The unstable setting is on the chart, marked, and in the notes.
  EXPECT_TRUE(contains(c.plot, "title 'no error (unstable / failed)'"));
  const auto rows = rows_where(c.data, "label", "dt=1.5");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(rows[0][c.data.column("plot_y")].empty());
  EXPECT_TRUE(contains(c.notes.at(0), "dt=1.5 (unstable): no error"));
  // Label boxes (6 px per character, 13 px high, in the 670 x 490 px plot area the chart assumes)
  // do not overlap each other.
  const double lx0 = std::log(0.1 / 1.5), lx1 = std::log(2.4);
  double ytop = 0;
  for (const auto& r : c.data.rows) ytop = std::max(ytop, std::stod(r[c.data.column("label_y")]));
  struct Box {
    double u0, v0, u1, v1;
  };
  std::vector<Box> boxes;
  const std::string range = c.plot.substr(c.plot.find("set yrange [") + 12);
  const double y0 = std::stod(range), y1 = std::stod(range.substr(range.find(':') + 1));
  for (const auto& r : c.data.rows) {
    const double u = (std::log(std::stod(r[c.data.column("label_x")])) - lx0) / (lx1 - lx0) * 670.0;
    const double v = (std::stod(r[c.data.column("label_y")]) - y0) / (y1 - y0) * 490.0;
    const double w = 6.0 * r[c.data.column("label")].size();
    const bool left = r[c.data.column("label_align")] == "left";
    boxes.push_back({left ? u : u - w, v - 6.5, left ? u + w : u, v + 6.5});
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      const bool apart = boxes[i].u1 <= boxes[j].u0 + 1e-9 || boxes[j].u1 <= boxes[i].u0 + 1e-9 ||
                         boxes[i].v1 <= boxes[j].v0 + 1e-9 || boxes[j].v1 <= boxes[i].v0 + 1e-9;
      EXPECT_TRUE(apart) << c.data.rows[i][0] << " overlaps " << c.data.rows[j][0];
    }
  }
  // The study's y label names an error, not an accuracy.
  const ParetoChartInput from_study = pareto_input(small_study_for_pareto());
  EXPECT_EQ(from_study.error_label.rfind("error: max |ΔR(t)|", 0), 0u) << from_study.error_label;
  EXPECT_FALSE(contains(from_study.title, "accuracy"));
}

TEST(ChartDefects, EveryModelHasItsOwnStyleAndOnePaletteServesAllKinds) {
  // 9 nearly identical model curves used to share colours: every registered model now differs from
  // every other in colour, dash type or marker (and in marker alone for any two).
  const auto& reg = fitting::registry();
  std::set<std::tuple<std::string, int, int>> styles;
  std::set<int> markers;
  for (const auto& m : reg) {
    const SeriesStyle s = model_style(m.name);
    styles.insert({s.color, s.dash_type, s.point_type});
    markers.insert(s.point_type);
  }
  EXPECT_EQ(styles.size(), reg.size());
  EXPECT_EQ(markers.size(), reg.size());
  // Verdicts, series and tolerance colours come from the one palette (no red-green pair).
  const std::set<std::string> palette(std::begin(kSeriesColors), std::end(kSeriesColors));
  for (const auto& k : verdict_categories()) {
    EXPECT_TRUE(palette.count(std::string(k.color)) || k.color == kMissingColor) << k.keyword;
  }
  EXPECT_NE(std::string(verdict_categories()[1].color), "#1A9850");
  EXPECT_EQ(viridis_palette(false).rfind("set palette defined (0 '#440154'", 0), 0u);
}

TEST_F(ResidualInputTest, LegendNamesTheBestModelAndNoPanelIsEmpty) {
  // Two comparable usable fits on class 0 with AICc -50 (best) and -47.5 (ΔAICc 2.5).
  fits_.push_back(fit(0, "weibull", "ok", R"({"tau_s": 0.5, "n": 1})"));
  fits_[0].aicc = -50.0;
  fits_.back().aicc = -47.5;
  in_ = residual_input(classes_, fits_, deck_);
  EXPECT_TRUE(model(panel(in_, 0), "first_order").best);
  EXPECT_DOUBLE_EQ(model(panel(in_, 0), "weibull").delta_aicc, 2.5);
  const Chart c = residual_chart(in_);
  EXPECT_TRUE(contains(c.plot, "title 'first_order: best, ΔAICc 0'"));
  EXPECT_TRUE(contains(c.plot, "title 'weibull: ΔAICc 2.5'"));
  EXPECT_TRUE(contains(c.plot, "title 'weibull (poor_fit)'"));  // fit status on the undersize panel
  // 3 panels in a 2 x 2 layout: the fourth cell holds the shared key instead of staying empty.
  EXPECT_TRUE(contains(c.plot, "set multiplot layout 2,2"));
  EXPECT_TRUE(contains(c.plot, "unset border"));
  EXPECT_EQ(std::count(c.plot.begin(), c.plot.end(), '\n') > 0, true);
  std::size_t plots = 0;
  for (std::size_t p = 0; (p = c.plot.find("\nplot ", p)) != std::string::npos; ++p) ++plots;
  EXPECT_EQ(plots, 4u);  // 3 panels + the key cell
  // Two panels: no free cell, each panel keeps its own key, no key-only plot.
  ResidualChartInput two = in_;
  two.panels.pop_back();
  const Chart c2 = residual_chart(two);
  EXPECT_TRUE(contains(c2.plot, "set multiplot layout 1,2"));
  EXPECT_FALSE(contains(c2.plot, "unset border"));
  // A curve without samples gets no (empty) panel, only a note.
  ResidualChartInput empty = in_;
  empty.panels[1].t_s.clear();
  empty.panels[1].remaining_fraction.clear();
  const Chart c3 = residual_chart(empty);
  EXPECT_TRUE(contains(c3.plot, "set multiplot layout 1,2"));
  EXPECT_TRUE(contains(c3.notes.back(), "has no samples"));
}

TEST(ChartDefects, SizeIsTheCallersAndPdfIsRenderedBesidePngAndSvg) {
  Chart c;
  c.kind = "pareto";
  c.stem = "p";
  c.title = "t";
  c.data.columns = {"x", "y"};
  c.data.add_row({"1", "2"});
  c.data.add_row({"2", "3"});
  c.plot = "plot 'p.csv' using 'x':'y' with lines notitle\n";
  c.width_px = 1600;
  c.height_px = 1000;
  const std::string gp = gnuplot_script(c, PngTerminal::pngcairo, true);
  EXPECT_TRUE(contains(gp, "do for [ext in 'png svg pdf']"));
  EXPECT_TRUE(contains(gp, "pngcairo noenhanced size 1600,1000"));
  EXPECT_TRUE(contains(gp, "svg noenhanced size 1600,1000"));
  EXPECT_TRUE(contains(gp, "pdfcairo noenhanced size 16.667in,10.417in"));  // 96 px per inch
  EXPECT_TRUE(contains(gnuplot_script(c, PngTerminal::pngcairo, false), "do for [ext in 'png svg'] {"));
  const GnuplotLocation g = find_gnuplot();
  if (!g.path) GTEST_SKIP() << "gnuplot not installed: script checked, PDF not rendered";
  if (!probe_pdf_terminal(*g.path)) GTEST_SKIP() << "this gnuplot has no pdfcairo terminal";
  std::string tmpl = (std::filesystem::temp_directory_path() / "chart_pdf_XXXXXX").string();
  ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
  const ChartFiles f = write_chart(c, tmpl, g);
  ASSERT_TRUE(f.rendered) << f.message;
  EXPECT_TRUE(f.has_pdf);
  std::ifstream in(f.pdf, std::ios::binary);
  std::string head(5, '\0');
  in.read(head.data(), 5);
  EXPECT_EQ(head, "%PDF-");
  std::filesystem::remove_all(tmpl);
}

}  // namespace
}  // namespace sievebench::jobs
