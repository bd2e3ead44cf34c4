// Writing a chart (jobs/charts/chart.h) into an output directory and rendering it with gnuplot
// (jobs/charts/gnuplot.h). Files: DIR/<stem>.csv (the plotted data), DIR/<stem>.gp (the script; edit and
// re-run with `gnuplot <stem>.gp` in DIR), DIR/<stem>.png, DIR/<stem>.svg and, where gnuplot has
// pdfcairo, DIR/<stem>.pdf (rendered).
#pragma once

#include <filesystem>
#include <string>

#include "jobs/charts/chart.h"
#include "jobs/charts/gnuplot.h"

namespace sievebench::jobs {

struct ChartFiles {
  std::filesystem::path csv, script, png, svg, pdf;
  bool rendered = false;       // png and svg written, non-empty
  bool has_pdf = false;        // gnuplot has pdfcairo: pdf written too (same size, 96 px per inch)
  std::string message;         // when not rendered: why (gnuplot missing, where it was looked for)
  std::string gnuplot_output;  // what gnuplot printed (warnings), when it ran
};

// Creates `dir` if needed. With gnuplot (PNG terminal probed: pngcairo, else png): the CSV and the
// script are written into a private staging directory inside `dir`, gnuplot renders both images
// there, and the four files are then renamed into `dir` (jobs/io/atomic_file.h: a planted link is
// replaced, never followed; a directory or device in their place is refused). Without gnuplot: CSV
// and script only (written atomically), stale images of the stem removed, rendered = false,
// `message` says so (not an error). std::runtime_error when a file cannot be written, or gnuplot
// fails, times out or leaves an image missing or empty (the message carries gnuplot's output); then
// nothing in `dir` has changed.
ChartFiles write_chart(const Chart& chart, const std::filesystem::path& dir, const GnuplotLocation& gnuplot,
                       double timeout_s = 120.0);

}  // namespace sievebench::jobs
