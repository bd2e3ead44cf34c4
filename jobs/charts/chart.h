// The chart model of `sievebench chart`: for each chart kind, a pure function from plain
// inputs to a Chart = its data table (written beside the image as CSV) + the gnuplot commands that
// draw it from that CSV. Nothing here touches the database, the file system or processes, so every
// chart is testable as text (jobs/charts/chart_output.h writes and renders it).
//
// Kinds and what they show:
//   residual   one run: remaining mass fraction R(t) of each fitted curve scope (each passing size
//              class, the whole undersize) as points, with every stored fit's model curve.
//   ranking    heatmap models x values of one swept parameter; cell = mean AICc rank (1 = best).
//   pareto     accuracy (error, linear or log y) against cost (CPU s, log x) per setting, Pareto front
//              connected, optional tolerance line.
//   stability  map over two swept axes, each cell coloured by its study verdict.
//
// Script contract: the plot commands read `<stem>.csv` from the current directory by column name
// (`set datafile columnheaders`), select a series by filtering rows (value NaN elsewhere); rows of a
// series are contiguous in the CSV so that lines are not broken. Text is drawn `noenhanced` (so
// `t_s` shows as typed) in UTF-8.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "jobs/charts/chart_table.h"
#include "jobs/analysis/ranking.h"
#include "jobs/analysis/study.h"

namespace sievebench::jobs {

struct Chart {
  std::string kind;   // residual | ranking | pareto | stability
  std::string stem;   // file stem in the output directory: <kind>[_<id>]
  std::string title;  // names the sweep and the parameters shown
  ChartTable data;    // written as <stem>.csv
  std::string plot;   // gnuplot commands drawing the chart on the current terminal from <stem>.csv
  int width_px = 960, height_px = 640;
  std::vector<std::string> notes;  // what was left out and why (script comments; the CLI prints them)
};

enum class PngTerminal { pngcairo, png };  // png = libgd fallback where cairo is not built in

// The complete script: header (how to re-run it), then for PNG, SVG (and PDF) in turn: terminal, output
// `<stem>.png` / `<stem>.svg`, chart.plot. Paths are relative: run it in the output directory.
// With pdf (gnuplot has pdfcairo) also `<stem>.pdf` at the same size (96 px per inch).
std::string gnuplot_script(const Chart& chart, PngTerminal png = PngTerminal::pngcairo, bool pdf = false);

// THE way any text (names, labels, titles, file names) enters a gnuplot script: a gnuplot string
// expression whose value is `text`, byte for byte, and in which gnuplot substitutes nothing. Printable
// bytes go in single-quoted literals (no backquote `cmd` substitution, no @macro expansion, no escape
// processing; ' written as ''), each control byte (newline included) as a double-quoted octal escape
// "\012" joined with `.`; NUL becomes U+FFFD. Example: "a'b\nc" -> 'a''b'."\012".'c'. Usable wherever
// gnuplot takes a string (titles, labels, tics, key entries, `set output`). Never write user text
// into a script between double quotes.
std::string gnuplot_string(std::string_view text);

// The chart's data file, `<stem>.csv` beside its script, as a gnuplot string (gnuplot_string).
std::string data_file(const Chart& c);

// File-name-safe token: ASCII letters, digits, '.', '-', '_' kept, everything else '_'; at most
// kMaxStemTokenChars characters (file names stay far below NAME_MAX = 255 bytes).
inline constexpr std::size_t kMaxStemTokenChars = 96;
std::string file_stem_token(std::string_view text);

// A number for people: at most 4 significant digits (%.4g: 0.06250000000000011 -> "0.0625").
std::string display_number(double v);

// Display text of an axis value given as JSON text: a JSON string without its quotes, a non-integer
// number by display_number, else as is.
std::string display_value(std::string_view value_json);

// "frequency = 25 Hz, amplitude = 0.002 m" of a setting: axis words and units as axis_label, values
// by display_value (titles; setting_label stays the compact key=value form for point labels).
std::string setting_caption(const std::vector<AxisValue>& setting);

// `text` with each line broken at spaces so that no line exceeds max_chars code points (longer words
// stay whole); existing line breaks kept.
std::string wrap_text(std::string_view text, std::size_t max_chars);

// "set title ... font F" with the title wrapped to the canvas width and a top margin that holds all
// its lines (titles were cut off otherwise).
std::string title_commands(const std::string& title, int width_px, std::string_view font = ",12");

// "last_token=value, ..." of a setting (axes named by the last JSON Pointer token).
std::string setting_label(const std::vector<AxisValue>& setting);

// Axis label from a JSON Pointer: words of the last token with its unit suffix as [unit], then the
// pointer, e.g. "/motion/frequency_hz" -> "frequency [Hz]  (/motion/frequency_hz)".
std::string axis_label(std::string_view pointer);

// ---- residual -------------------------------------------------------------------------------------

inline constexpr double kChartNaN = std::numeric_limits<double>::quiet_NaN();

struct ModelCurve {
  std::string model;   // registry keyword
  std::string status;  // stored fit status keyword
  bool usable = true;  // fitting::usable(status): drawn solid, else dashed with the status in the key
  std::vector<double> t_s, remaining_fraction;  // model evaluated from the stored parameters
  // Ranking within the curve (AICc of the usable, comparable fits of this scope): best = lowest.
  bool best = false;
  double delta_aicc = kChartNaN;
  std::string note{};  // replaces the ΔAICc in the key, e.g. "joint fit (not ranked per curve)"
};

struct ResidualPanel {
  int scope = -1;     // size class index, or -1 for the whole undersize (fits.scope)
  std::string label;  // e.g. "class 0 fines, d = 3 mm"
  std::vector<double> t_s, remaining_fraction;  // the run's stored samples
  std::vector<double> sigma_fraction;  // optional 1-sigma of each sample (error bars, CSV column sigma_fraction)
  std::vector<ModelCurve> models;
};

struct ResidualChartInput {
  std::string title, stem;  // empty: from the run ("residual curves: sweep ..." / residual_<job>)
  std::string data_title = "DEM run";  // key of the data points ("measured" for fit-csv)
  std::string sweep_name;
  std::int64_t job_id = 0, run_id = 0, seed = 0;
  std::vector<AxisValue> setting;  // the job's swept values
  std::vector<ResidualPanel> panels;
  std::vector<std::string> notes;
};

// One panel per scope with samples (multiplot, at most 2 columns; with an odd number of panels the
// free cell holds the shared key), data as black points, one line per model in its palette style
// (jobs/charts/palette.h: colour, dash and marker fixed by model name), keyed with the best model and
// ΔAICc or the fit status. The title names the setting in words with units. CSV columns:
// scope,curve,series,model,fit_status,t_s,remaining_fraction with series = data | model.
Chart residual_chart(const ResidualChartInput& input);

// ---- ranking --------------------------------------------------------------------------------------

// Heatmap of `by` (one swept parameter of a ranking): x = the parameter's values in the ranking's
// order, y = models ordered by rank (best average of the per-value mean ranks on top; never ranked last), colour-blind-safe palette, colour and label = mean rank; cells never ranked
// are grey with label "n/a". CSV columns: model,value,x_index,y_index,mean_rank,win_rate,
// mean_akaike_weight,n_runs,n_ranked,n_failures,label.
Chart ranking_chart(const std::string& sweep_name, const ParameterRanking& by, int n_runs, int n_comparisons);

// ---- pareto ---------------------------------------------------------------------------------------

struct ParetoPoint {
  std::string label;    // the setting, printed beside the point
  std::string group;    // one colour and key entry per group
  std::string verdict;  // study verdict keyword, or "" when not from a study
  double cost_cpu_s = kChartNaN;
  double error = kChartNaN;
  bool pareto = false;  // marked as given (the study decides); see pareto_front()
};

struct ParetoChartInput {
  std::string stem, title;
  std::string error_column = "error";  // CSV column name of the error (unit suffix if it has one)
  std::string error_label = "error";   // y axis label
  std::optional<double> tolerance;     // drawn as a horizontal line
  // Log error axis (errors spanning decades, e.g. restitution errors of schemes of different order):
  // errors <= 0 cannot be placed and are listed in the notes; y from a factor 2 below the smallest
  // positive error (or tolerance) to a factor 2 above the largest.
  bool log_error = false;
  std::vector<ParetoPoint> points;
};

// Non-dominated points when minimising (cost_cpu_s, error): no other point has cost <= and
// error <= with at least one strictly less. Points without a finite error or a finite cost > 0 are
// never on the front (they cannot be placed on a log cost axis).
std::vector<bool> pareto_front(const std::vector<ParetoPoint>& points);

// Points per group, the front (points with pareto = true, by ascending cost) as a connected black
// line with rings, labels beside the points, log x. CSV columns: label,group,verdict,cost_cpu_s,
// <error_column>,pareto (1/0); front rows first by ascending cost, then the others by cost.
Chart pareto_chart(const ParetoChartInput& input);

// ---- stability ------------------------------------------------------------------------------------

// Verdict categories in legend order: keyword (jobs::to_string(Verdict)), key text, colour.
struct VerdictCategory {
  std::string_view keyword, label, color;
};
const std::vector<VerdictCategory>& verdict_categories();

struct StabilityCell {
  std::string x_value, y_value;  // JSON text of the axis values
  std::string verdict;           // a verdict_categories() keyword
  double max_abs_delta_r = kChartNaN;
  int n_settings = 1;  // settings merged into this cell (other axes' values); the worst verdict shown
};

struct StabilityChartInput {
  std::string sweep_name;
  std::string x_axis, y_axis;  // JSON Pointers; y_axis empty: one row
  std::vector<std::string> x_values, y_values;  // JSON text, in display order (y_values {""} for one row)
  std::vector<StabilityCell> cells;  // at most one per (x, y); absent cells are no_data
  double tolerance_max_abs_delta_r = kChartNaN;
};

// One filled square per cell in its category's colour, a key entry per category present, cells
// annotated with max |dR| where finite. std::invalid_argument for an unknown verdict keyword or a cell
// value not among the axis values. CSV columns: x_value,y_value,x_index,y_index,verdict,
// max_abs_delta_r,n_settings,label.
Chart stability_chart(const StabilityChartInput& input);

}  // namespace sievebench::jobs
