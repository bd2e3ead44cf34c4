#include "jobs/charts/chart_output.h"

#include <stdlib.h>

#include <stdexcept>
#include <utility>
#include <vector>

#include "jobs/io/atomic_file.h"

namespace sievebench::jobs {
namespace {

namespace fs = std::filesystem;

bool non_empty_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(fs::symlink_status(p, ec)) && fs::file_size(p, ec) > 0 && !ec;
}

// A private directory (mode 0700, mkdtemp) inside `dir` where gnuplot renders; removed with its
// content when the chart is done, whatever happened.
class StagingDir {
 public:
  explicit StagingDir(const fs::path& dir) {
    std::string tmpl = (dir / ".chart-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
      throw std::runtime_error("cannot create a staging directory in " + dir.string());
    }
    path_ = tmpl;
  }
  ~StagingDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

ChartFiles write_chart(const Chart& chart, const fs::path& dir, const GnuplotLocation& gnuplot, double timeout_s) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory " + dir.string() + ": " + ec.message());
  ChartFiles f;
  f.csv = dir / (chart.stem + ".csv");
  f.script = dir / (chart.stem + ".gp");
  f.png = dir / (chart.stem + ".png");
  f.svg = dir / (chart.stem + ".svg");
  f.pdf = dir / (chart.stem + ".pdf");
  const std::string csv = to_csv(chart.data);
  if (!gnuplot.path) {
    write_file_atomic(f.csv, csv);
    write_file_atomic(f.script, gnuplot_script(chart, PngTerminal::pngcairo));
    fs::remove(f.png, ec);  // a stale image is never left as if it were current
    fs::remove(f.svg, ec);
    fs::remove(f.pdf, ec);
    f.message = "gnuplot not found (" + gnuplot.looked_at + "; set " + kGnuplotEnv +
                " to its path): wrote the data and the script only; render with `gnuplot " + f.script.filename().string() +
                "` in " + dir.string();
    return f;
  }
  // gnuplot opens its outputs itself (following links): it only ever writes into the private
  // staging directory; the finished files are then renamed into `dir` (jobs/io/atomic_file.h), so a
  // failed render changes nothing in `dir`.
  const StagingDir stage(dir);
  const fs::path staged = stage.path() / chart.stem;
  write_file_atomic(staged.string() + ".csv", csv);
  f.has_pdf = probe_pdf_terminal(*gnuplot.path);
  write_file_atomic(staged.string() + ".gp", gnuplot_script(chart, probe_png_terminal(*gnuplot.path), f.has_pdf));
  const ProcessOutcome r =
      run_process({*gnuplot.path, f.script.filename().string()}, stage.path().string(), timeout_s);
  f.gnuplot_output = r.output;
  if (r.timed_out || r.exit_code != 0) {
    const std::string how = r.timed_out ? "timed out after " + std::to_string(timeout_s) + " s"
                            : r.signal ? "was killed by signal " + std::to_string(r.signal)
                                       : "exited with " + std::to_string(r.exit_code);
    throw std::runtime_error("gnuplot (" + *gnuplot.path + ") " + how + " on " + f.script.string() + ":\n" + r.output);
  }
  std::vector<std::pair<const char*, fs::path>> images{{".png", f.png}, {".svg", f.svg}};
  if (f.has_pdf) images.emplace_back(".pdf", f.pdf);
  for (const auto& [ext, target] : images) {
    if (!non_empty_file(staged.string() + ext)) {
      throw std::runtime_error("gnuplot left " + (dir / (chart.stem + ext)).string() + " missing or empty:\n" + r.output);
    }
  }
  images.insert(images.begin(), {{".csv", f.csv}, {".gp", f.script}});
  for (const auto& [ext, target] : images) install_file_atomic(staged.string() + ext, target);
  if (!f.has_pdf) fs::remove(f.pdf, ec);  // no stale PDF beside a new PNG
  f.rendered = true;
  return f;
}

}  // namespace sievebench::jobs
