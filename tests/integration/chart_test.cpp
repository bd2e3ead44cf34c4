// `sievebench chart` end to end with the real binary: a small real study (the example scene shrunk to
// 30 particles and 0.2 s, dt/t_c x frequency x 2 seeds) is submitted and worked (fits run after each
// run), then every chart kind is produced. The CSVs are checked against what the library computes
// from the same database (fits, ranking, study); the images for validity (PNG signature and IEND
// chunk, well-formed SVG by a tag-stack parser). Image checks are skipped only where gnuplot is not
// installed; the no-gnuplot path is forced with SIEVEBENCH_GNUPLOT=/nonexistent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "db/fit_store.h"
#include "db/result_store.h"
#include "fitting/model_registry.h"
#include "jobs/charts/chart.h"
#include "jobs/charts/chart_residual.h"
#include "jobs/charts/chart_table.h"
#include "jobs/charts/gnuplot.h"
#include "jobs/io/csv.h"
#include "jobs/analysis/ranking.h"
#include "jobs/analysis/study.h"
#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Header name -> column index, and the data records.
struct Csv {
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<std::string>> rows;
  const std::string& at(std::size_t row, const std::string& name) const { return rows[row].at(col.at(name)); }
};

Csv read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  for (jobs::CsvRecord& r : jobs::read_csv(text, "chart.csv")) records.push_back(std::move(r.fields));
  Csv c;
  if (records.empty()) return c;
  for (std::size_t i = 0; i < records[0].size(); ++i) c.col[records[0][i]] = i;
  c.rows.assign(records.begin() + 1, records.end());
  return c;
}

// PNG: the 8-byte signature, and the IEND chunk (type + CRC) as the last 8 bytes of a complete file.
::testing::AssertionResult valid_png(const std::string& bytes) {
  static const std::string kSignature = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 8 + 25 + 12) return ::testing::AssertionFailure() << "too short: " << bytes.size() << " bytes";
  if (bytes.compare(0, 8, kSignature) != 0) return ::testing::AssertionFailure() << "no PNG signature";
  if (bytes.compare(12, 4, "IHDR") != 0) return ::testing::AssertionFailure() << "first chunk is not IHDR";
  if (bytes.compare(bytes.size() - 8, 4, "IEND") != 0) return ::testing::AssertionFailure() << "no IEND chunk at the end";
  return ::testing::AssertionSuccess();
}

// Well-formedness at the level of element nesting: XML declaration / comments / DOCTYPE / CDATA
// skipped, every start tag closed by the matching end tag (or self-closed), one <svg> root element,
// nothing but whitespace after </svg>. Attribute values may contain '>' (quotes are honoured).
::testing::AssertionResult well_formed_svg(const std::string& s) {
  std::vector<std::string> stack;
  bool root_seen = false;
  std::size_t i = 0, root_end = std::string::npos;
  while ((i = s.find('<', i)) != std::string::npos) {
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t e = s.find("-->", i);
      if (e == std::string::npos) return ::testing::AssertionFailure() << "unterminated comment";
      i = e + 3;
      continue;
    }
    if (s.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t e = s.find("]]>", i);
      if (e == std::string::npos) return ::testing::AssertionFailure() << "unterminated CDATA";
      i = e + 3;
      continue;
    }
    if (s.compare(i, 2, "<?") == 0 || s.compare(i, 2, "<!") == 0) {
      const std::size_t e = s.find('>', i);
      if (e == std::string::npos) return ::testing::AssertionFailure() << "unterminated declaration";
      i = e + 1;
      continue;
    }
    std::size_t e = i + 1;
    char quote = 0;
    for (; e < s.size(); ++e) {
      if (quote) {
        if (s[e] == quote) quote = 0;
      } else if (s[e] == '"' || s[e] == '\'') {
        quote = s[e];
      } else if (s[e] == '>') {
        break;
      }
    }
    if (e >= s.size()) return ::testing::AssertionFailure() << "unterminated tag at byte " << i;
    const bool closing = s[i + 1] == '/';
    const bool self_closing = s[e - 1] == '/';
    const std::size_t name_begin = i + (closing ? 2 : 1);
    const std::size_t name_end = s.find_first_of(" \t\r\n/>", name_begin);
    const std::string name = s.substr(name_begin, name_end - name_begin);
    if (name.empty()) return ::testing::AssertionFailure() << "empty tag name at byte " << i;
    if (closing) {
      if (stack.empty() || stack.back() != name) {
        return ::testing::AssertionFailure() << "</" << name << "> at byte " << i << " closes "
                                             << (stack.empty() ? std::string("nothing") : "<" + stack.back() + ">");
      }
      stack.pop_back();
      if (stack.empty()) root_end = e + 1;
    } else if (!self_closing) {
      if (stack.empty()) {
        if (root_seen || name != "svg") return ::testing::AssertionFailure() << "root element <" << name << ">";
        root_seen = true;
      }
      stack.push_back(name);
    }
    i = e + 1;
  }
  if (!root_seen) return ::testing::AssertionFailure() << "no <svg> root";
  if (!stack.empty()) return ::testing::AssertionFailure() << "<" << stack.back() << "> never closed";
  if (s.find_first_not_of(" \t\r\n", root_end) != std::string::npos) {
    return ::testing::AssertionFailure() << "content after </svg>";
  }
  return ::testing::AssertionSuccess();
}

// The example scene with 30 particles, 0.05 s settling and 0.2 s of vibration (21 samples at 10 ms).
// Unsafe time steps are allowed so that dt = 1.5 t_c can be run (and blow up, see build_study).
nlohmann::json tiny_scene() {
  nlohmann::json s = jobs::example_scene_json();
  s["name"] = "chart-study";
  s["particles"]["classes"] = {{{"name", "fines"}, {"diameter_m", 0.003}, {"count", 20}},
                               {{"name", "near"}, {"diameter_m", 0.0045}, {"count", 6}},
                               {{"name", "over"}, {"diameter_m", 0.007}, {"count", 4}}};
  s["run"]["settle_time_s"] = 0.05;
  s["run"]["simulated_time_s"] = 0.2;
  s["run"]["allow_unsafe_time_step"] = true;
  return s;
}

std::string display(const std::string& json_text) { return jobs::display_value(json_text); }

class ChartCommand : public ::testing::Test {
 protected:
  void SetUp() override { gnuplot_ = jobs::find_gnuplot().path.has_value(); }

  // dt/t_c in {0.02, 0.05, 0.2, 1.5} x f in {20, 30} Hz x 2 seeds = 16 jobs. dt = 1.5 t_c is past the
  // explicit (Verlet) stability limit of a contact spring, omega dt < 2 with omega = pi / t_c
  // (1.5 pi = 4.7), so those runs end as `unstable` failures; the others complete.
  void build_study() {
    const nlohmann::json sweep = {
        {"name", "charts"},
        {"base", tiny_scene()},
        {"axes",
         {{{"path", "/run/time_step/fraction_of_contact_time"}, {"values", {0.02, 0.05, 0.2, 1.5}}},
          {{"path", "/motion/frequency_hz"}, {"values", {20, 30}}}}},
        {"replicates", 2}};
    box_.write("sweep.json", sweep.dump());
    const auto s = box_.run({"submit", "sweep.json"});
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const auto w = box_.run({"work", "-j", "2", "--quiet"}, {}, 120);
    ASSERT_EQ(w.exit_code, 0) << w.err;
    ASSERT_EQ(box_.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 12);
    ASSERT_EQ(box_.scalar("SELECT count(*) FROM jobs WHERE state = 'failed' AND failure_class = 'unstable'"), 4);
    ASSERT_GT(box_.scalar("SELECT count(*) FROM fits"), 0);
  }

  // Files of one chart: all four non-empty where gnuplot exists; CSV + script always.
  void expect_files(const std::string& stem, const std::string& dir = "out") {
    SCOPED_TRACE(stem);
    EXPECT_FALSE(box_.read(dir + "/" + stem + ".csv").empty());
    EXPECT_FALSE(box_.read(dir + "/" + stem + ".gp").empty());
    if (!gnuplot_) return;
    EXPECT_TRUE(valid_png(box_.read(dir + "/" + stem + ".png")));
    EXPECT_TRUE(well_formed_svg(box_.read(dir + "/" + stem + ".svg")));
    // PDF where gnuplot has pdfcairo (bootstrap's gnuplot-nox has it): a PDF file, complete.
    if (jobs::probe_pdf_terminal(*jobs::find_gnuplot().path)) {
      const std::string pdf = box_.read(dir + "/" + stem + ".pdf");
      EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
      EXPECT_NE(pdf.find("%%EOF", pdf.size() > 64 ? pdf.size() - 64 : 0), std::string::npos);
    }
  }

  Sandbox box_;
  bool gnuplot_ = false;
};

TEST_F(ChartCommand, EveryKindFromASmallStoredStudy) {
  build_study();
  if (HasFatalFailure()) return;
  const std::int64_t job = box_.scalar("SELECT job_id FROM runs ORDER BY job_id LIMIT 1");
  const std::int64_t run = box_.scalar("SELECT id FROM runs WHERE job_id = " + std::to_string(job));

  // residual: one row group per (scope, model) with finite stored parameters; joint models on every panel.
  {
    const auto r = box_.run({"chart", "residual", "--job", std::to_string(job), "--out", "out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string stem = "residual_" + std::to_string(job);
    expect_files(stem);
    const Csv csv = read_csv(box_.read("out/" + stem + ".csv"));
    std::set<int> scopes;
    std::set<std::pair<int, std::string>> drawn;
    for (std::size_t i = 0; i < csv.rows.size(); ++i) {
      const int scope = std::stoi(csv.at(i, "scope"));
      if (csv.at(i, "series") == "data") scopes.insert(scope);
      if (csv.at(i, "series") == "model") drawn.insert({scope, csv.at(i, "model")});
    }
    // Passing classes 0 (3 mm) and 1 (4.5 mm) under the 5 mm aperture, and the whole undersize.
    EXPECT_EQ(scopes, (std::set<int>{-1, 0, 1}));
    std::set<std::pair<int, std::string>> expected;
    db::Connection c = box_.connect();
    db::FitFilter ff;
    ff.run_id = db::RunId{run};
    for (const db::FitRecord& f : db::list_fits(c, ff)) {
      const fitting::ModelInfo& m = fitting::find_model(f.model);
      if (!jobs::stored_params(m, f.params_json)) continue;
      if (m.joint) {
        for (int s : scopes) expected.insert({s, f.model});
      } else {
        expected.insert({f.scope, f.model});
      }
    }
    EXPECT_FALSE(expected.empty());
    EXPECT_EQ(drawn, expected);
    const std::string gp = box_.read("out/" + stem + ".gp");
    EXPECT_TRUE(contains(gp, "sweep charts, job " + std::to_string(job))) << gp.substr(0, 400);
    // The setting in words and units (setting_text), not raw keys: "frequency = 20 Hz".
    EXPECT_TRUE(contains(gp, "fraction of contact time = ")) << gp.substr(0, 400);
    EXPECT_TRUE(contains(gp, "frequency = ")) << gp.substr(0, 400);
    EXPECT_FALSE(contains(gp, "frequency_hz=")) << gp.substr(0, 400);
    for (const auto& [scope, model] : expected) EXPECT_TRUE(contains(gp, "eq '" + model + "'")) << model;
  }

  // ranking: every ranked model x both frequencies, mean ranks as jobs::rank_database computes them.
  {
    const auto r = box_.run({"chart", "ranking", "--sweep", "charts", "--by", "frequency_hz", "--out", "out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_files("ranking_charts");
    const Csv csv = read_csv(box_.read("out/ranking_charts.csv"));
    jobs::RankingOptions ro;
    ro.by = "/motion/frequency_hz";
    const jobs::Ranking ranking = jobs::rank_database(box_.db(), "charts", ro);
    ASSERT_EQ(ranking.by_parameter.size(), 1u);
    std::map<std::pair<std::string, std::string>, std::string> expected;
    for (const auto& g : ranking.by_parameter[0].groups) {
      for (const auto& m : g.models) {
        expected[{m.model, g.group}] = m.n_ranked > 0 ? jobs::csv_number(m.mean_rank) : std::string();
      }
    }
    std::map<std::pair<std::string, std::string>, std::string> got;
    for (std::size_t i = 0; i < csv.rows.size(); ++i) got[{csv.at(i, "model"), csv.at(i, "value")}] = csv.at(i, "mean_rank");
    EXPECT_EQ(got, expected);
    std::set<std::string> values;
    for (const auto& [k, v] : got) values.insert(k.second);
    EXPECT_EQ(values, (std::set<std::string>{"20", "30"}));
    EXPECT_TRUE(contains(box_.read("out/ranking_charts.gp"), "model ranking: sweep charts by /motion/frequency_hz"));
  }

  const jobs::Study study = jobs::load_study(box_.db(), "charts", jobs::StudyOptions{});
  ASSERT_EQ(study.settings.size(), 8u);

  // pareto: one row per setting, Pareto flags and errors as the study decided.
  {
    const auto r = box_.run({"chart", "pareto", "--sweep", "charts", "--out", "out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_files("pareto_charts");
    const Csv csv = read_csv(box_.read("out/pareto_charts.csv"));
    ASSERT_EQ(csv.rows.size(), study.settings.size());
    std::map<std::string, std::pair<std::string, std::string>> got;  // label -> (pareto, error)
    for (std::size_t i = 0; i < csv.rows.size(); ++i) got[csv.at(i, "label")] = {csv.at(i, "pareto"), csv.at(i, "max_abs_delta_r")};
    int n_front = 0;
    for (const jobs::SettingSummary& s : study.settings) {
      const std::string label = jobs::setting_label(s.setting);
      ASSERT_TRUE(got.count(label)) << label;
      EXPECT_EQ(got[label].first, s.pareto ? "1" : "0") << label;
      EXPECT_EQ(got[label].second, jobs::csv_number(s.max_abs_delta_r)) << label;
      n_front += s.pareto;
    }
    EXPECT_GE(n_front, 1);  // the reference (error 0) is never dominated
    const std::string gp = box_.read("out/pareto_charts.gp");
    EXPECT_TRUE(contains(gp, "title 'Pareto front'"));
    EXPECT_TRUE(contains(gp, "title 'tolerance 0.02'"));
  }

  // stability: fraction x frequency, each cell's verdict as the study's, a key entry per verdict used.
  {
    const auto r = box_.run({"chart", "stability", "--sweep", "charts", "--x", "fraction_of_contact_time", "--y",
                             "frequency_hz", "--out", "out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_files("stability_charts");
    const Csv csv = read_csv(box_.read("out/stability_charts.csv"));
    ASSERT_EQ(csv.rows.size(), 8u);
    std::map<std::pair<std::string, std::string>, std::string> got;
    for (std::size_t i = 0; i < csv.rows.size(); ++i) got[{csv.at(i, "x_value"), csv.at(i, "y_value")}] = csv.at(i, "verdict");
    const std::string gp = box_.read("out/stability_charts.gp");
    std::set<std::string> used;
    for (const jobs::SettingSummary& s : study.settings) {
      std::string x, y;
      for (const auto& [p, v] : s.setting) (p == "/motion/frequency_hz" ? y : x) = display(v);
      EXPECT_EQ(got[std::make_pair(x, y)], jobs::to_string(s.verdict)) << x << " " << y;
      used.insert(jobs::to_string(s.verdict));
    }
    EXPECT_TRUE(used.count("reference"));
    EXPECT_TRUE(used.count("unstable"));
    for (const jobs::VerdictCategory& k : jobs::verdict_categories()) {
      EXPECT_EQ(contains(gp, "title " + jobs::gnuplot_string(std::string(k.label))), used.count(std::string(k.keyword)) > 0)
          << k.keyword;
    }
  }

  // Without gnuplot: data and script, a message, exit 0, no images.
  {
    const auto r = box_.run({"chart", "residual", "--job", std::to_string(job), "--out", "nognu"},
                            {{"SIEVEBENCH_GNUPLOT", "/nonexistent"}});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.err, "gnuplot not found (SIEVEBENCH_GNUPLOT=/nonexistent")) << r.err;
    const std::string stem = "nognu/residual_" + std::to_string(job);
    EXPECT_EQ(box_.read(stem + ".csv"), box_.read("out/residual_" + std::to_string(job) + ".csv"));
    EXPECT_FALSE(box_.read(stem + ".gp").empty());
    EXPECT_FALSE(std::filesystem::exists(box_.path(stem + ".png")));
    EXPECT_FALSE(std::filesystem::exists(box_.path(stem + ".svg")));
  }

  // Clear errors: unknown job, sweep, axis (exit 1); usage errors (exit 2).
  {
    auto r = box_.run({"chart", "residual", "--job", "999", "--out", "err"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "no job 999")) << r.err;
    r = box_.run({"chart", "pareto", "--sweep", "nope", "--out", "err"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "nope")) << r.err;
    r = box_.run({"chart", "stability", "--sweep", "charts", "--x", "integrator", "--out", "err"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "--x: 'integrator' is not a swept axis")) << r.err;
    r = box_.run({"chart", "ranking", "--sweep", "charts", "--by", "amplitude_m", "--out", "err"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "amplitude_m")) << r.err;
    EXPECT_FALSE(std::filesystem::exists(box_.path("err")));  // nothing written on error
  }
  if (!gnuplot_) GTEST_SKIP() << "gnuplot not installed: PNG/SVG checks skipped (CSV checks ran)";
}

TEST_F(ChartCommand, ParetoFromAUserCsvAndUsageErrors) {
  box_.write("restitution.csv",
             "label,cost_cpu_s,error,group\n"
             "euler t_c/20,0.010,0.120,euler\n"
             "verlet t_c/20,0.011,0.039,verlet\n"
             "gear5 t_c/20,0.020,0.004,gear5\n"
             "gear5 t_c/10,0.025,0.020,gear5\n");
  const auto r = box_.run({"chart", "pareto", "--csv", "restitution.csv", "--tolerance", "0.005", "--error-label",
                           "pair restitution error [-]", "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_files("pareto_restitution");
  const Csv csv = read_csv(box_.read("out/pareto_restitution.csv"));
  ASSERT_EQ(csv.rows.size(), 4u);
  std::map<std::string, std::string> front;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) front[csv.at(i, "label")] = csv.at(i, "pareto");
  // By hand: gear5 t_c/10 costs more than gear5 t_c/20 and is less accurate; the others trade off.
  EXPECT_EQ(front, (std::map<std::string, std::string>{
                       {"euler t_c/20", "1"}, {"verlet t_c/20", "1"}, {"gear5 t_c/20", "1"}, {"gear5 t_c/10", "0"}}));
  const std::string gp = box_.read("out/pareto_restitution.gp");
  EXPECT_TRUE(contains(gp, "pair restitution error [-]"));
  EXPECT_TRUE(contains(gp, "title 'tolerance 0.005'"));
  for (const std::string g : {"euler", "verlet", "gear5"}) EXPECT_TRUE(contains(gp, "title '" + g + "'")) << g;

  EXPECT_EQ(box_.run({"chart", "residual"}).exit_code, 2);  // --job required
  EXPECT_EQ(box_.run({"chart", "pareto", "--out", "x"}).exit_code, 2);
  // --size sets the image size; a malformed size is refused naming the option.
  const auto sized = box_.run({"chart", "pareto", "--csv", "restitution.csv", "--size", "1600x900", "--out", "sized"});
  ASSERT_EQ(sized.exit_code, 0) << sized.err;
  EXPECT_TRUE(contains(box_.read("sized/pareto_restitution.gp"), "size 1600,900"));
  const auto badsize = box_.run({"chart", "pareto", "--csv", "restitution.csv", "--size", "big", "--out", "sized2"});
  EXPECT_EQ(badsize.exit_code, 1);
  EXPECT_TRUE(contains(badsize.err, "--size 'big'")) << badsize.err;
  EXPECT_EQ(box_.run({"chart", "pareto", "--sweep", "a", "--csv", "b.csv"}).exit_code, 2);
  EXPECT_EQ(box_.run({"chart", "bogus"}).exit_code, 2);
  EXPECT_EQ(box_.run({"chart", "pareto", "--csv", "restitution.csv", "--tolerance", "-1"}).exit_code, 2);
  const auto bad = box_.run({"chart", "pareto", "--csv", "missing.csv", "--out", "x"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_TRUE(contains(bad.err, "cannot open pareto CSV 'missing.csv'")) << bad.err;
  const auto help = box_.run({"chart", "stability", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(contains(help.out, "--x")) << help.out;
  if (!gnuplot_) GTEST_SKIP() << "gnuplot not installed: PNG/SVG checks skipped (CSV checks ran)";
}

}  // namespace
}  // namespace sievebench::testing
