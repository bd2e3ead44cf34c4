// `sievebench report`: one self-contained HTML page (DIR/report.html) per database, or per sweep with
// --sweep: every chart inline as SVG (rendered by gnuplot, ids namespaced per chart), no script, no
// style sheet, font or image from anywhere else, so the page can be opened offline or sent as one
// file. Sections per sweep: the sweep spec and its base scene; job status and every failure with its
// reason; the model benchmark (table and critical-difference chart) and the ranking heatmap of each
// swept axis; parameter trends of the best model against each swept axis; the speed-versus-accuracy
// study (pareto and stability charts) where the sweep is one (else why not); the residual chart of
// each run with its fits (anchors #run-<job>, up to max_runs, listed in a table of the jobs);
// provenance (sievebench version and git hash of this binary and of each run, case keys).
// All text from the database (names, labels, errors, JSON) is HTML-escaped. The chart files stay in
// DIR/charts/s<sweep id>/ (CSV + gnuplot script + PNG/SVG/PDF, see jobs/charts/chart_output.h); every file is
// written by jobs::write_file_atomic / write_chart (no planted link is followed).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "jobs/charts/chart.h"
#include "jobs/charts/gnuplot.h"

namespace sievebench::jobs {

// Text for HTML element content and attribute values: & < > " ' escaped.
std::string html_escape(std::string_view text);

// An SVG file from gnuplot as an inline element: the XML declaration and DOCTYPE dropped, every id
// and local reference (id='x', href='#x', url(#x)) prefixed with `prefix` so that several charts on
// one page do not share ids (an id gnuplot repeats within one file gets "-2", "-3", ...); a '>' in
// text content is written &gt;. std::invalid_argument if there is
// no <svg element.
std::string inline_svg(std::string_view svg, std::string_view prefix);

struct ReportOptions {
  std::string db_path;
  std::string sweep;  // name or id; empty = every sweep of the database
  std::filesystem::path out_dir;
  int max_runs = 60;  // residual charts per sweep (the job table lists every job)
  GnuplotLocation gnuplot;
  std::string version, git_hash;  // of the binary writing the report (provenance)
};

struct ReportResult {
  std::filesystem::path page;
  int n_charts = 0;           // inline SVGs on the page
  std::vector<std::string> notes;  // what is missing and why (also on the page)
};

// std::runtime_error when the database or the sweep does not exist, or a file cannot be written.
ReportResult write_report(const ReportOptions& options);

}  // namespace sievebench::jobs
