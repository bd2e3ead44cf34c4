// `sievebench report` end to end: a small real sweep (the example scene shrunk to 30 particles and
// 0.2 s; dt/t_c x 2 seeds, one setting past the stability limit so that failures are listed) whose
// sweep and class names are hostile HTML is submitted and worked, then the report is written and
// checked: self-contained (no script, no external reference), every user string escaped, every
// in-page link resolves, the expected sections and charts are there; and, where Debian's chromium is
// installed, opened in headless chromium (tests/integration/report_browser_check.py: no console
// error, no network request, links resolve, every chart visible and not blank in a screenshot).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <string_view>
#include <thread>

#include <nlohmann/json.hpp>

#include "jobs/charts/gnuplot.h"
#include "jobs/documents/example_scene.h"
#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const std::string kHostileSweep = "dt<script>alert(1)</script>&\"q\"'";
const std::string kHostileClass = "fines<img src=x onerror=alert(2)>";

nlohmann::json tiny_scene() {
  nlohmann::json s = jobs::example_scene_json();
  s["name"] = "report-scene</pre><b>";
  s["particles"]["classes"] = {{{"name", kHostileClass}, {"diameter_m", 0.003}, {"count", 20}},
                               {{"name", "near"}, {"diameter_m", 0.0045}, {"count", 6}},
                               {{"name", "over"}, {"diameter_m", 0.007}, {"count", 4}}};
  s["run"]["settle_time_s"] = 0.05;
  s["run"]["simulated_time_s"] = 0.2;
  s["run"]["allow_unsafe_time_step"] = true;
  return s;
}

// Finds an executable by name in PATH (no shell).
std::string find_in_path(const std::string& name) {
  const char* p = std::getenv("PATH");
  std::string path = p ? p : "";
  std::size_t b = 0;
  while (b <= path.size()) {
    const std::size_t e = std::min(path.find(':', b), path.size());
    const std::string cand = path.substr(b, e - b) + "/" + name;
    if (::access(cand.c_str(), X_OK) == 0) return cand;
    b = e + 1;
  }
  return {};
}

struct Child {
  int exit_code = -1;
  bool timed_out = false;
};

// Runs argv with stdout to out_file; killed (its process group) after timeout_s.
Child run_child(const std::vector<std::string>& argv_in, const std::string& out_file, double timeout_s) {
  std::vector<std::string> args = argv_in;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    if (!std::freopen(out_file.c_str(), "w", stdout)) _exit(126);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  Child c;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int st = 0;
  for (;;) {
    if (::waitpid(pid, &st, WNOHANG) == pid) break;
    if (std::chrono::steady_clock::now() > end) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
      c.timed_out = true;
      return c;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (WIFEXITED(st)) c.exit_code = WEXITSTATUS(st);
  return c;
}

class ReportCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    box_ = new Sandbox();
    const nlohmann::json sweep = {
        {"name", kHostileSweep},
        {"base", tiny_scene()},
        {"axes", {{{"path", "/run/time_step/fraction_of_contact_time"}, {"values", {0.02, 0.1, 1.5}}}}},
        {"replicates", 2}};
    box_->write("sweep.json", sweep.dump());
    submit_ = box_->run({"submit", "sweep.json"});
    work_ = box_->run({"work", "-j", "2", "--quiet"}, {}, 240);
    report_ = box_->run({"report", "--out", "rep"}, {}, 600);
    html_ = box_->read("rep/report.html");
  }
  static void TearDownTestSuite() {
    delete box_;
    box_ = nullptr;
  }
  static Sandbox* box_;
  static ExitStatus submit_, work_, report_;
  static std::string html_;
};
Sandbox* ReportCommand::box_ = nullptr;
ExitStatus ReportCommand::submit_, ReportCommand::work_, ReportCommand::report_;
std::string ReportCommand::html_;

TEST_F(ReportCommand, PageIsWrittenWithEverySection) {
  ASSERT_EQ(submit_.exit_code, 0) << submit_.err;
  ASSERT_EQ(work_.exit_code, 0) << work_.err;
  ASSERT_EQ(report_.exit_code, 0) << report_.err;
  ASSERT_FALSE(html_.empty());
  for (const char* part : {"Status and failures", "Model benchmark", "Parameter trends", "Speed versus accuracy study",
                           "Jobs, runs and residual charts", "Provenance", "base scene (JSON)"}) {
    EXPECT_TRUE(contains(html_, part)) << part;
  }
  // dt = 1.5 t_c is past the Verlet stability limit: its 2 jobs fail and are listed with the reason.
  EXPECT_EQ(box_->scalar("SELECT count(*) FROM jobs WHERE state = 'failed'"), 2);
  EXPECT_TRUE(contains(html_, "unstable"));
  // Provenance: every run's git hash and every case key is on the page.
  const std::string hash = box_->text("SELECT git_hash FROM runs LIMIT 1");
  EXPECT_TRUE(contains(html_, hash)) << hash;
  for (std::int64_t id = 1; id <= 6; ++id) {
    EXPECT_TRUE(contains(html_, box_->text("SELECT case_key FROM jobs WHERE id = " + std::to_string(id))));
  }
}

TEST_F(ReportCommand, SelfContainedAndEveryUserStringEscaped) {
  ASSERT_FALSE(html_.empty());
  EXPECT_FALSE(contains(html_, "<script"));
  EXPECT_FALSE(contains(html_, "<img"));
  EXPECT_FALSE(contains(html_, "onerror=alert(2)>"));  // only as &gt;-escaped text
  EXPECT_FALSE(contains(html_, "</pre><b>"));
  EXPECT_TRUE(contains(html_, "dt&lt;script&gt;alert(1)&lt;/script&gt;&amp;&quot;q&quot;&#39;"));
  // No reference to anything outside the page: no src= attribute, no http(s) URL other than the
  // XML namespace names of the inline SVG (identifiers, never fetched). Attributes only: the hostile
  // class name holds "src=" as (escaped) text, and every '<' and '>' of text is escaped, so a match
  // between '<' and the next '>' is inside a tag.
  const auto src_attribute = [](const std::string& page) {  // "<... src =" (no regex: tags can be long)
    for (std::size_t lt = page.find('<'); lt != std::string::npos; lt = page.find('<', lt + 1)) {
      const std::string_view tag(page.data() + lt, std::min(page.find('>', lt), page.size()) - lt);
      for (std::size_t p = tag.find("src"); p != std::string_view::npos; p = tag.find("src", p + 1)) {
        std::size_t q = p + 3;
        while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) ++q;
        if (std::isspace(static_cast<unsigned char>(tag[p - 1])) && q < tag.size() && tag[q] == '=') return true;
      }
    }
    return false;
  };
  EXPECT_FALSE(src_attribute(html_));
  EXPECT_TRUE(src_attribute("<p>x</p><img\n  src = 'y'>"));  // the check itself finds one
  EXPECT_TRUE(contains(html_, "fines&lt;img src=x onerror=alert(2)&gt;"));  // the class name, as text
  std::string stripped = std::regex_replace(html_, std::regex("xmlns(:[a-z]+)?=\"http://www\\.w3\\.org/[^\"]*\""), "");
  EXPECT_FALSE(contains(stripped, "http://")) << stripped.substr(stripped.find("http://"), 120);
  EXPECT_FALSE(contains(stripped, "https://"));
}

TEST_F(ReportCommand, EveryLinkTargetExistsAndChartsAreInline) {
  ASSERT_FALSE(html_.empty());
  std::set<std::string> ids;
  static const std::regex pattern_162("\\sid=[\"']([^\"']+)[\"']");
  for (std::sregex_iterator it(html_.begin(), html_.end(), pattern_162), e; it != e; ++it) {
    EXPECT_TRUE(ids.insert((*it)[1]).second) << "duplicate id " << (*it)[1];
  }
  int links = 0;
  static const std::regex pattern_167("href=[\"']([^\"']*)[\"']");
  for (std::sregex_iterator it(html_.begin(), html_.end(), pattern_167), e; it != e; ++it) {
    const std::string target = (*it)[1];
    ASSERT_FALSE(target.empty());
    ASSERT_EQ(target[0], '#') << "link leaves the page: " << target;
    EXPECT_TRUE(ids.count(target.substr(1))) << "no element with id " << target;
    ++links;
  }
  EXPECT_GT(links, 8);
  if (!jobs::find_gnuplot().path) GTEST_SKIP() << "gnuplot not installed: the page has no charts";
  std::size_t svgs = 0;
  for (std::size_t p = 0; (p = html_.find("<svg", p)) != std::string::npos; ++p) ++svgs;
  // cd + ranking + trends (>= 1) + pareto + stability + 4 residual charts (the 4 completed runs).
  EXPECT_GE(svgs, 9u);
  for (int job = 1; job <= 6; ++job) {
    const bool done = box_->scalar("SELECT count(*) FROM runs r JOIN jobs j ON j.id = r.job_id WHERE j.id = " +
                                   std::to_string(job)) > 0;
    EXPECT_EQ(contains(html_, "id=\"run-" + std::to_string(job) + "\""), done) << job;
  }
}

TEST_F(ReportCommand, OpensInHeadlessChromiumWithoutErrorsAndEveryChartVisible) {
  ASSERT_FALSE(html_.empty());
  if (!jobs::find_gnuplot().path) GTEST_SKIP() << "gnuplot not installed: no charts to look at";
  const std::string chromium = find_in_path("chromium");
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed (apt-get install chromium): browser check skipped";
  const std::string python = find_in_path("python3");
  if (python.empty()) GTEST_SKIP() << "python3 not installed: browser check skipped";
  const std::string out = box_->path("browser.json");
  const Child c = run_child({python, SIEVEBENCH_SOURCE_DIR "/tests/integration/report_browser_check.py", chromium,
                             box_->path("rep/report.html"), box_->dir()},
                            out, 300);
  const std::string summary = box_->read("browser.json");
  ASSERT_FALSE(c.timed_out) << "the browser check did not finish in 300 s";
  ASSERT_NE(c.exit_code, 2) << "chromium did not start: " << summary << box_->read("chromium.log");
  EXPECT_EQ(c.exit_code, 0) << summary;
  const nlohmann::json j = nlohmann::json::parse(summary, nullptr, false);
  ASSERT_TRUE(j.is_object()) << summary;
  std::size_t svgs = 0;
  for (std::size_t p = 0; (p = html_.find("<svg", p)) != std::string::npos; ++p) ++svgs;
  EXPECT_EQ(j["n_charts"].get<std::size_t>(), svgs);  // every inline chart was laid out and looked at
  EXPECT_EQ(j["charts"].size(), svgs);
}

}  // namespace
}  // namespace sievebench::testing
