#include "jobs/charts/gnuplot.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>

#include "jobs/io/child_process.h"

namespace sievebench::jobs {
namespace {

bool executable_file(const std::string& path) {
  struct stat st {};
  return !path.empty() && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

GnuplotLocation find_gnuplot() {
  GnuplotLocation loc;
  if (const char* forced = std::getenv(kGnuplotEnv)) {
    loc.looked_at = std::string(kGnuplotEnv) + "=" + forced;
    if (executable_file(forced)) loc.path = forced;
    return loc;
  }
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env ? path_env : "";
  loc.looked_at = "PATH=" + path;
  std::size_t begin = 0;
  while (begin <= path.size()) {
    const std::size_t end = std::min(path.find(':', begin), path.size());
    const std::string dir = path.substr(begin, end - begin);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/gnuplot";
    if (executable_file(candidate)) {
      loc.path = candidate;
      return loc;
    }
    begin = end + 1;
  }
  return loc;
}

ProcessOutcome run_process(const std::vector<std::string>& argv, const std::string& work_dir, double timeout_s) {
  ChildOptions o;
  o.work_dir = work_dir;
  o.output = ChildOptions::Output::merged;
  o.timeout_s = timeout_s;
  ProcessOutcome out;
  try {
    const ChildResult r = run_child(argv, o);
    out.exit_code = r.exit_code;
    out.signal = r.signal;
    out.timed_out = r.timed_out;
    out.output = r.stdout_text;
  } catch (const ChildProcessError& e) {
    if (e.stage() == ChildProcessError::Stage::setup) throw;
    out.exit_code = e.stage() == ChildProcessError::Stage::exec ? 127 : 126;  // as a shell reports them
    out.output = e.what();
  }
  return out;
}

PngTerminal probe_png_terminal(const std::string& gnuplot) {
  const ProcessOutcome r = run_process({gnuplot, "-e", "set terminal pngcairo"}, ".", 20.0);
  return r.exit_code == 0 ? PngTerminal::pngcairo : PngTerminal::png;
}

bool probe_pdf_terminal(const std::string& gnuplot) {
  return run_process({gnuplot, "-e", "set terminal pdfcairo"}, ".", 20.0).exit_code == 0;
}

}  // namespace sievebench::jobs
