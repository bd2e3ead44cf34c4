// Running gnuplot: locating the executable and starting it as a child process with an argv
// (jobs/io/child_process.h: no shell, no PATH lookup at exec time), stdin from /dev/null, stdout and
// stderr captured together.
//
// Location: the environment variable SIEVEBENCH_GNUPLOT, when set, is the path of the gnuplot
// executable to use; a value that is not an executable file means "gnuplot is missing" (tests force
// the missing path with SIEVEBENCH_GNUPLOT=/nonexistent). Otherwise the first executable `gnuplot` in
// the directories of PATH.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jobs/charts/chart.h"

namespace sievebench::jobs {

inline constexpr const char* kGnuplotEnv = "SIEVEBENCH_GNUPLOT";

struct GnuplotLocation {
  std::optional<std::string> path;  // executable to run; nullopt = missing
  std::string looked_at;            // where it was searched (for the message when missing)
};

GnuplotLocation find_gnuplot();

struct ProcessOutcome {
  int exit_code = -1;  // -1 when killed by a signal or not started
  int signal = 0;
  bool timed_out = false;
  std::string output;  // stdout and stderr, interleaved
};

// Runs argv (argv[0] a path) in work_dir through jobs/io/child_process.h; killed with SIGKILL after
// timeout_s. std::runtime_error if the process cannot be created; exit code 127 if the program cannot
// be executed, 126 if work_dir cannot be entered (the reason in `output`).
ProcessOutcome run_process(const std::vector<std::string>& argv, const std::string& work_dir, double timeout_s);

// pngcairo if `gnuplot -e "set terminal pngcairo"` succeeds, else the libgd png terminal.
PngTerminal probe_png_terminal(const std::string& gnuplot);

// Whether `gnuplot -e "set terminal pdfcairo"` succeeds (PDF output beside PNG and SVG).
bool probe_pdf_terminal(const std::string& gnuplot);

}  // namespace sievebench::jobs
