// Files named by a hostile or careless user, through the real binary: input paths that are FIFOs or
// directories end at once with a clear error (never a hang), errors never quote a file that is not
// ours, outputs never follow a planted link and never leave a temporary behind, run-task writes only
// inside its shared directory, and chart labels never run as gnuplot code. Every target is a file,
// link, FIFO or directory the test made in its sandbox (never a device: tests may run as root).
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <set>

#include "jobs/charts/chart.h"
#include "jobs/charts/gnuplot.h"
#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::set<std::string> names(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

// A small stored sweep (fake solver): 2 runs to export.
void stored_sweep(Sandbox& box) {
  const nlohmann::json s = {{"name", "files"},
                            {"base", short_scene("base")},
                            {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {20, 25}}}}}};
  box.write("sweep.json", s.dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const auto w = box.run({"work", "--quiet"}, kFakeEnv, 120);
  ASSERT_EQ(w.exit_code, 0) << w.err;
}

TEST(FileSafety, ExportNeverFollowsAPlantedLinkAndLeavesNothingOnADirectory) {
  Sandbox box;
  stored_sweep(box);
  box.write("victim", "precious");
  fs::create_symlink(box.path("victim"), box.path("res.csv.tmp"));  // the fixed temporary name of old
  fs::create_symlink(box.path("victim"), box.path("res.csv"));
  auto r = box.run({"export", "--out", "res.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(box.read("victim"), "precious");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(box.path("res.csv"))));
  EXPECT_EQ(box.read("res.csv").rfind("run_id,job_id,sweep,", 0), 0u);

  fs::create_directory(box.path("outdir"));
  const std::set<std::string> before = names(box.dir());
  r = box.run({"export", "--out", "outdir"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "refusing to write 'outdir': it is a directory")) << r.err;
  EXPECT_EQ(names(box.dir()), before);  // no temporary left beside it
  EXPECT_TRUE(fs::is_empty(box.path("outdir")));

  ASSERT_EQ(::mkfifo(box.path("pipe").c_str(), 0600), 0);
  const pid_t reader = box.start({"export", "--out", "pipe"}, {}, "export");
  const std::string through_fifo = box.read("pipe");  // opens the FIFO for reading, reads to EOF
  const ExitStatus e = box.wait(reader, 60, "export");
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(through_fifo, box.read("res.csv"));
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(box.path("pipe"))));
}

// submit with a FIFO or a directory as packing path or base_file: exits 1 at once naming the file and
// what it is (before the fix the FIFO hung submit forever and the directory was "JSON syntax error
// at byte 1"); no database is created.
TEST(FileSafety, SubmitRefusesFifoAndDirectoryInputsAtOnce) {
  Sandbox box;
  ASSERT_EQ(::mkfifo(box.path("pipe").c_str(), 0600), 0);
  fs::create_directory(box.path("adir"));
  nlohmann::json packed = short_scene("p");
  for (const char* input : {"pipe", "adir"}) {
    SCOPED_TRACE(input);
    packed["particles"]["packing"] = {{"type", "csv"}, {"path", input}};
    const nlohmann::json with_packing = {{"name", "p"}, {"base", packed}};
    box.write("packing.json", with_packing.dump());
    const nlohmann::json with_base_file = {{"name", "b"}, {"base_file", input}};
    box.write("base_file.json", with_base_file.dump());
    const std::string what = std::string(input) == "pipe" ? "a FIFO" : "a directory";
    auto r = box.run({"submit", "packing.json"}, {}, 30);
    EXPECT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "/base/particles/packing/path")) << r.err;
    EXPECT_TRUE(contains(r.err, "packing CSV '" + std::string(input) + "' is " + what + ", not a regular file")) << r.err;
    r = box.run({"submit", "base_file.json"}, {}, 30);
    EXPECT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "/base_file")) << r.err;
    EXPECT_TRUE(contains(r.err, "base_file scene '" + std::string(input) + "' is " + what + ", not a regular file"))
        << r.err;
    EXPECT_FALSE(contains(r.err, "syntax error")) << r.err;
  }
  EXPECT_FALSE(fs::exists(box.db()));
}

// Pointing a packing path or a base_file at a file that is not ours (here a password-file look-alike
// the test wrote) never shows its content.
TEST(FileSafety, ErrorsNeverQuoteAForeignFile) {
  Sandbox box;
  box.write("shadow", "root:$6$s3cr3tHash:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n");
  nlohmann::json packed = short_scene("p");
  packed["particles"]["packing"] = {{"type", "csv"}, {"path", "shadow"}};
  box.write("packing.json", nlohmann::json({{"name", "p"}, {"base", packed}}).dump());
  box.write("base_file.json", nlohmann::json({{"name", "b"}, {"base_file", "shadow"}}).dump());
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"submit", "packing.json"}, {"submit", "base_file.json"}, {"simulate", "shadow"},
        {"fit-csv", "shadow"}, {"chart", "pareto", "--csv", "shadow", "--out", "c"}}) {
    const auto r = box.run(args, {}, 30);
    EXPECT_EQ(r.exit_code, 1) << args[0];
    EXPECT_TRUE(contains(r.err, "shadow")) << r.err;  // names the file
    EXPECT_FALSE(contains(r.err, "s3cr3t")) << r.err;
    EXPECT_FALSE(contains(r.err, "root")) << r.err;
    EXPECT_FALSE(contains(r.err, "daemon")) << r.err;
  }
}

TEST(FileSafety, SimulateOutAndVtkFramesNeverFollowPlantedLinks) {
  Sandbox box;
  box.write("scene.json", short_scene("s").dump());
  box.write("victim", "precious");
  fs::create_symlink(box.path("victim"), box.path("curve.csv"));
  // Default binary XML frames: every kind of file the writer makes is planted.
  fs::create_directory(box.path("vtk"));
  for (const char* name : {"frame_000000.vtp", "deck_000000.vtp", "frames.pvd", "passages.vtp"}) {
    fs::create_symlink(box.path("victim"), box.path(std::string("vtk/") + name));
  }
  const auto r = box.run({"simulate", "scene.json", "--out", "curve.csv", "--vtk", "vtk", "--quiet"}, {}, 120);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(box.read("victim"), "precious");
  EXPECT_EQ(box.read("curve.csv").rfind("t_s,", 0), 0u);
  for (const char* name : {"frame_000000.vtp", "deck_000000.vtp", "frames.pvd", "passages.vtp"}) {
    EXPECT_FALSE(fs::is_symlink(box.path(std::string("vtk/") + name))) << name;
    EXPECT_EQ(box.read(std::string("vtk/") + name).rfind("<?xml", 0), 0u) << name;
  }
  EXPECT_TRUE(contains(box.read("vtk/frames.pvd"), "frame_000000.vtp"));
  // The legacy ASCII frames, asked for by --vtk-format legacy.
  fs::create_directory(box.path("vtk_legacy"));
  fs::create_symlink(box.path("victim"), box.path("vtk_legacy/frame_000000.vtk"));
  fs::create_symlink(box.path("victim"), box.path("vtk_legacy/frames.vtk.series"));
  const auto l = box.run(
      {"simulate", "scene.json", "--vtk", "vtk_legacy", "--vtk-format", "legacy", "--quiet"}, {}, 120);
  ASSERT_EQ(l.exit_code, 0) << l.err;
  EXPECT_EQ(box.read("victim"), "precious");
  EXPECT_EQ(box.read("vtk_legacy/frame_000000.vtk").rfind("# vtk DataFile", 0), 0u);
  EXPECT_TRUE(contains(box.read("vtk_legacy/frames.vtk.series"), "file-series-version"));
}

// run-task given a manifest whose result_dir is outside --shared-dir (absolute, or with ..) exits 1
// and creates nothing.
TEST(FileSafety, RunTaskRefusesResultPathsOutsideTheSharedDirectory) {
  Sandbox box;
  fs::create_directory(box.path("shared"));
  const std::string outside = (fs::temp_directory_path() / ("sb_outside_" + std::to_string(::getpid()))).string();
  fs::remove_all(outside);
  for (const std::string& result_dir : {outside + "/results", std::string("../escaped")}) {
    SCOPED_TRACE(result_dir);
    const nlohmann::json manifest = {
        {"format_version", 2},
        {"batch_id", "b"},
        {"task_index", 0},
        {"result_dir", result_dir},
        {"cases",
         {{{"job_id", 1}, {"attempt", 1}, {"case_key", "k1"}, {"time_limit_s", 60.0}, {"scene", short_scene("s")}}}}};
    box.write("shared/task_0.json", manifest.dump());
    const auto r = box.run({"run-task", "--shared-dir", "shared", "shared/task_0.json"}, kFakeEnv, 60);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(contains(r.err, "/result_dir")) << r.err;
    EXPECT_FALSE(fs::exists(outside));
    EXPECT_FALSE(fs::exists(box.path("escaped")));
    EXPECT_EQ(names(box.path("shared")), std::set<std::string>{"task_0.json"});
  }
}

// `chart pareto --csv` with group and point labels holding gnuplot and shell metacharacters: the
// real gnuplot runs none of them (no marker file appears) and draws the group labels as text.
TEST(FileSafety, ChartLabelsFromAUserCsvNeverRunAsCode) {
  if (!jobs::find_gnuplot().path) GTEST_SKIP() << "gnuplot not installed (bootstrap.sh installs gnuplot-nox)";
  Sandbox box;
  const std::string m = box.dir() + "/marker";
  const std::vector<std::string> groups = {"grpA `touch " + m + "1`", "grpB $(touch " + m + "2)",
                                           "grpC system(\"touch " + m + "3\")", "grpD '.system('touch " + m + "4').'",
                                           "grpE @x; !touch " + m + "5"};
  std::string csv = "label,cost_cpu_s,error,group\n";
  for (std::size_t i = 0; i < groups.size(); ++i) {
    std::string quoted = "\"";
    for (char ch : groups[i]) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    quoted += "\"";
    csv += quoted + "," + std::to_string(0.01 * (i + 1)) + "," + std::to_string(0.1 / (i + 1)) + "," + quoted + "\n";
  }
  box.write("points.csv", csv);
  const auto r = box.run({"chart", "pareto", "--csv", "points.csv", "--error-label", "err `touch " + m + "6`",
                          "--out", "out"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& e : fs::directory_iterator(box.dir())) {
    EXPECT_FALSE(contains(e.path().filename().string(), "marker")) << e.path();
  }
  const std::string svg = box.read("out/pareto_points.svg");
  for (const char* tag : {"grpA", "grpB", "grpC", "grpD", "grpE"}) EXPECT_TRUE(contains(svg, tag)) << tag;
  std::set<std::string> expected{"pareto_points.csv", "pareto_points.gp", "pareto_points.png", "pareto_points.svg"};
  // The PDF (default where gnuplot has pdfcairo) comes from the same script: the markers above cover it.
  if (jobs::probe_pdf_terminal(*jobs::find_gnuplot().path)) {
    expected.insert("pareto_points.pdf");
    EXPECT_EQ(box.read("out/pareto_points.pdf").rfind("%PDF-", 0), 0u);
  }
  EXPECT_EQ(names(box.path("out")), expected);
}

}  // namespace
}  // namespace sievebench::testing
