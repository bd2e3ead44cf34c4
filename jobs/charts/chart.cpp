#include "jobs/charts/chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "fitting/model_registry.h"
#include "jobs/io/json_reader.h"

namespace sievebench::jobs {
namespace {

// Colour-blind-safe qualitative colours (Okabe-Ito, then Tableau), cycled by index.
constexpr std::string_view kColors[] = {"#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7",
                                        "#56B4E9", "#8C564B", "#F0C000", "#7F7F7F", "#17BECF"};

std::string color(std::size_t i) { return std::string(kColors[i % std::size(kColors)]); }

// Model colours follow the registry order, so a model has the same colour in every chart.
std::string model_color(const std::string& model) {
  const auto& reg = fitting::registry();
  for (std::size_t i = 0; i < reg.size(); ++i) {
    if (reg[i].name == model) return color(i);
  }
  return color(reg.size() + std::hash<std::string>{}(model));
}

std::string num(double v) { return number_text(v); }

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string general(double v, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

// `set xtics ("a" 0, "b" 1, ...)` for categorical axes.
std::string category_tics(const char* axis, const std::vector<std::string>& labels) {
  std::string out = std::string("set ") + axis + "tics (";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i) out += ", ";
    out += gnuplot_string(labels[i]) + " " + std::to_string(i);
  }
  return out + ")\n";
}

// gnuplot's strcol() cuts a quoted CSV field at an embedded comma, so text that a series filter
// compares must not contain one.
std::string filter_safe(std::string text) {
  std::replace(text.begin(), text.end(), ',', ';');
  return text;
}

std::string data_file(const Chart& c) { return gnuplot_string(c.stem + ".csv"); }

// y value of column `col` where `condition` holds, NaN elsewhere (one series out of the long table).
std::string filtered(const std::string& condition, const std::string& col) {
  return "(" + condition + " ? column(" + gnuplot_string(col) + ") : NaN)";
}

std::string eq(const std::string& col, const std::string& text) { return "strcol(" + gnuplot_string(col) + ") eq " + gnuplot_string(text); }

std::size_t index_of(const std::vector<std::string>& v, const std::string& x, const char* what) {
  const auto it = std::find(v.begin(), v.end(), x);
  if (it == v.end()) throw std::invalid_argument(std::string("stability chart: ") + what + " '" + x + "' is not an axis value");
  return static_cast<std::size_t>(it - v.begin());
}

// Text as one comment line: control characters (a newline would end the comment and run the rest
// as a command) become spaces, and a final backslash (which would continue the comment onto the
// next, real command line) gets a '.' after it. gnuplot substitutes nothing in comments.
std::string comment_text(std::string text) {
  for (char& ch : text) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = ' ';
  }
  if (!text.empty() && text.back() == '\\') text += '.';
  return text;
}

}  // namespace

std::string gnuplot_string(std::string_view text) {
  // gnuplot performs backquote (`cmd`) substitution inside double-quoted strings, but none of its
  // substitutions (backquotes, @macros) inside single-quoted ones, where only '' is special. A
  // single-quoted string cannot hold a line end, so control bytes are double-quoted octal escapes
  // (digits only: nothing to substitute), joined with the `.` string concatenation operator.
  std::string out;
  bool in_quote = false;
  const auto piece = [&](bool single) {
    if (in_quote == single) return;
    if (in_quote) out += '\'';
    if (single) out += out.empty() ? "'" : ".'";
    in_quote = single;
  };
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    if (byte >= 0x20 && byte != 0x7f) {
      piece(true);
      out += ch == '\'' ? std::string("''") : std::string(1, ch);
      continue;
    }
    piece(false);
    if (!out.empty()) out += '.';
    std::string escape;
    if (byte == 0) {
      escape = "\\357\\277\\275";  // NUL would end gnuplot's C string: U+FFFD (replacement character)
    } else {
      char octal[8];
      std::snprintf(octal, sizeof octal, "\\%03o", static_cast<unsigned>(byte));
      escape = octal;
    }
    out += '"' + escape + '"';
  }
  piece(false);
  return out.empty() ? std::string("''") : out;
}

std::string file_stem_token(std::string_view text) {
  std::string out;
  for (char c : text.substr(0, kMaxStemTokenChars)) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                      c == '-' || c == '_';
    out += keep ? c : '_';
  }
  return out.empty() ? std::string("_") : out;
}

std::string display_value(std::string_view value_json) {
  const nlohmann::json v = nlohmann::json::parse(value_json, nullptr, false);
  if (!v.is_discarded() && v.is_string()) return v.get<std::string>();
  return std::string(value_json);
}

std::string setting_label(const std::vector<AxisValue>& setting) {
  std::string out;
  for (const auto& [pointer, value] : setting) {
    if (!out.empty()) out += ", ";
    out += pointer.substr(pointer.rfind('/') + 1) + "=" + display_value(value);
  }
  return out;
}

std::string axis_label(std::string_view pointer) {
  std::string token(pointer.substr(pointer.rfind('/') == std::string_view::npos ? 0 : pointer.rfind('/') + 1));
  // Unit suffixes of the scene keys (README "Scenes"), longest first.
  static const std::vector<std::pair<std::string, std::string>> kUnits = {
      {"_n_per_m", "N/m"}, {"_kg_m3", "kg/m³"}, {"_m_s2", "m/s²"}, {"_per_s", "1/s"}, {"_hz", "Hz"},
      {"_deg", "deg"},     {"_kg", "kg"},        {"_m", "m"},        {"_s", "s"}};
  std::string unit;
  for (const auto& [suffix, u] : kUnits) {
    if (token.size() > suffix.size() && token.compare(token.size() - suffix.size(), suffix.size(), suffix) == 0) {
      token.resize(token.size() - suffix.size());
      unit = u;
      break;
    }
  }
  std::replace(token.begin(), token.end(), '_', ' ');
  std::string out = token;
  if (!unit.empty()) out += " [" + unit + "]";
  return out + "\n(" + std::string(pointer) + ")";
}

std::string gnuplot_script(const Chart& chart, PngTerminal png) {
  std::ostringstream s;
  s << "# sievebench chart " << chart.kind << ": " << comment_text(chart.title) << "\n"
    << "# Data: " << comment_text(chart.stem + ".csv (same directory). Re-run after editing: gnuplot " + chart.stem + ".gp")
    << "\n";
  for (const auto& n : chart.notes) s << "# note: " << comment_text(n) << "\n";
  const std::string size = std::to_string(chart.width_px) + "," + std::to_string(chart.height_px);
  const std::string png_terminal = png == PngTerminal::pngcairo
                                       ? "pngcairo noenhanced size " + size + " font 'Sans,10'"
                                       : "png noenhanced size " + size;
  s << "do for [ext in 'png svg'] {\n"
    << "  if (ext eq 'png') {\n"
    << "    set terminal " << png_terminal << "\n"
    << "  } else {\n"
    << "    set terminal svg noenhanced size " << size << " font 'Sans,10' background '#ffffff'\n"
    << "  }\n"
    << "  set output " << gnuplot_string(chart.stem) << ".'.'.ext\n"
    << "  reset\n"
    << "  set encoding utf8\n"
    << "  set datafile separator comma\n"
    << "  set datafile columnheaders\n";
  std::istringstream body(chart.plot);
  for (std::string line; std::getline(body, line);) s << "  " << line << "\n";
  s << "  unset output\n"
    << "}\n";
  return s.str();
}

// ---- residual -------------------------------------------------------------------------------------

Chart residual_chart(const ResidualChartInput& in) {
  Chart c;
  c.kind = "residual";
  c.stem = "residual_" + std::to_string(in.job_id);
  c.notes = in.notes;
  const std::string setting = in.setting.empty() ? "no swept parameter" : setting_label(in.setting);
  c.title = "residual curves: sweep " + in.sweep_name + ", job " + std::to_string(in.job_id) + " (run " +
            std::to_string(in.run_id) + ", seed " + std::to_string(in.seed) + "): " + setting;
  c.data.columns = {"scope", "curve", "series", "model", "fit_status", "t_s", "remaining_fraction"};
  for (const ResidualPanel& p : in.panels) {
    const std::string scope = std::to_string(p.scope);
    for (std::size_t i = 0; i < p.t_s.size(); ++i) {
      c.data.add_row({scope, p.label, "data", "", "", csv_number(p.t_s[i]), csv_number(p.remaining_fraction[i])});
    }
    for (const ModelCurve& m : p.models) {
      for (std::size_t i = 0; i < m.t_s.size(); ++i) {
        c.data.add_row(
            {scope, p.label, "model", m.model, m.status, csv_number(m.t_s[i]), csv_number(m.remaining_fraction[i])});
      }
    }
  }

  const std::size_t n = std::max<std::size_t>(in.panels.size(), 1);
  const std::size_t cols = std::min<std::size_t>(n, 2), rows = (n + cols - 1) / cols;
  c.width_px = static_cast<int>(720 * cols);
  c.height_px = static_cast<int>(520 * rows + 60);
  std::ostringstream p;
  p << "set multiplot layout " << rows << "," << cols << " title " << gnuplot_string(c.title) << " font ',12'\n";
  if (in.panels.empty()) {
    p << "set label 1 'no fitted curve in this run' at graph 0.5,0.5 center\n"
      << "plot [0:1] [0:1] NaN notitle\n";
  }
  for (const ResidualPanel& panel : in.panels) {
    const std::string in_scope = "column('scope') == " + std::to_string(panel.scope);
    p << "set title " << gnuplot_string(panel.label) << "\n"
      << "set xlabel 'time since vibration start t [s]'\n"
      << "set ylabel 'remaining mass fraction R [-]'\n"
      << "set xrange [0:*]\n"
      << "set yrange [0:1.05]\n"
      << "set grid\n"
      << "set key top right font ',9' samplen 2 spacing 0.9 box opaque\n"
      << "plot " << data_file(c) << " using 't_s':" << filtered(in_scope + " && " + eq("series", "data"), "remaining_fraction")
      << " with points pt 7 ps 0.6 lc rgb '#000000' title 'DEM run'";
    for (const ModelCurve& m : panel.models) {
      const std::string key = m.usable ? m.model : m.model + " (" + m.status + ")";
      p << ", \\\n     '' using 't_s':"
        << filtered(in_scope + " && " + eq("series", "model") + " && " + eq("model", m.model), "remaining_fraction")
        << " with lines lw 1.6 " << (m.usable ? "dt 1" : "dt 2") << " lc rgb " << gnuplot_string(model_color(m.model))
        << " title " << gnuplot_string(key);
    }
    p << "\n";
  }
  p << "unset multiplot\n";
  c.plot = p.str();
  return c;
}

// ---- ranking --------------------------------------------------------------------------------------

Chart ranking_chart(const std::string& sweep_name, const ParameterRanking& by, int n_runs, int n_comparisons) {
  Chart c;
  c.kind = "ranking";
  c.stem = "ranking_" + file_stem_token(sweep_name);
  c.title = "model ranking: sweep " + sweep_name + " by " + by.parameter + " (" + std::to_string(n_runs) + " runs, " +
            std::to_string(n_comparisons) + " curves compared)\ncell = mean AICc rank within each curve, 1 = best; grey = not ranked";
  std::vector<std::string> models, values;
  std::vector<std::pair<double, int>> rank_sum;  // per model: sum of mean ranks over values, count
  for (const auto& g : by.groups) {
    values.push_back(display_value(g.group));
    for (const auto& m : g.models) {
      auto it = std::find(models.begin(), models.end(), m.model);
      if (it == models.end()) {
        models.push_back(m.model);
        rank_sum.emplace_back(0.0, 0);
        it = models.end() - 1;
      }
      if (m.n_ranked > 0 && std::isfinite(m.mean_rank)) {
        auto& rs = rank_sum[static_cast<std::size_t>(it - models.begin())];
        rs.first += m.mean_rank;
        ++rs.second;
      }
    }
  }
  {
    // Rows by rank: best average of the per-value mean ranks on top, never-ranked models last.
    std::vector<std::size_t> idx(models.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    const auto avg = [&](std::size_t i) {
      return rank_sum[i].second > 0 ? rank_sum[i].first / rank_sum[i].second : std::numeric_limits<double>::infinity();
    };
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return avg(a) < avg(b); });
    std::vector<std::string> sorted;
    for (std::size_t i : idx) sorted.push_back(models[i]);
    models = std::move(sorted);
  }
  c.data.columns = {"model",   "value",    "x_index",    "y_index",  "mean_rank", "win_rate", "mean_akaike_weight",
                    "n_runs", "n_ranked", "n_failures", "label"};
  double max_rank = 1.0;
  for (std::size_t x = 0; x < by.groups.size(); ++x) {
    for (std::size_t y = 0; y < models.size(); ++y) {
      const auto& ms = by.groups[x].models;
      const auto it = std::find_if(ms.begin(), ms.end(), [&](const auto& m) { return m.model == models[y]; });
      if (it == ms.end()) {
        c.data.add_row({models[y], values[x], std::to_string(x), std::to_string(y), "", "", "", "0", "0", "0", "n/a"});
        continue;
      }
      const bool ranked = it->n_ranked > 0 && std::isfinite(it->mean_rank);
      if (ranked) max_rank = std::max(max_rank, it->mean_rank);
      c.data.add_row({models[y], values[x], std::to_string(x), std::to_string(y),
                      ranked ? csv_number(it->mean_rank) : "", ranked ? csv_number(it->win_rate) : "",
                      ranked ? csv_number(it->mean_akaike_weight) : "", std::to_string(it->n_runs),
                      std::to_string(it->n_ranked), std::to_string(it->n_failures),
                      ranked ? fixed(it->mean_rank, 2) : "n/a"});
    }
  }
  c.width_px = std::max(760, static_cast<int>(260 + 110 * values.size()));
  c.height_px = std::max(480, static_cast<int>(200 + 44 * models.size()));
  std::ostringstream p;
  p << "set title " << gnuplot_string(c.title) << " font ',12'\n"
    << "set xlabel " << gnuplot_string(axis_label(by.parameter)) << "\n"
    << "set ylabel 'screening model'\n"
    << "set xrange [-0.5:" << num(static_cast<double>(values.size()) - 0.5) << "]\n"
    << "set yrange [" << num(static_cast<double>(models.size()) - 0.5) << ":-0.5]\n"
    << category_tics("x", values) << category_tics("y", models) << "set tics scale 0\n"
    << "set cbrange [1:" << num(std::max(2.0, std::ceil(max_rank))) << "]\n"  // [1:1] is an empty range: gnuplot refuses it
    // Colour-blind-safe sequential palette (viridis stops, yellow = best, cut before the darkest
    // purples so that the black cell labels stay readable); red/green is avoided.
    << "set palette defined (0 '#fde725', 0.33 '#5ec962', 0.67 '#21918c', 1 '#3b528b')\n"
    << "set cblabel 'mean rank by AICc (1 = best)'\n"
    << "set object 1 rectangle from graph 0,0 to graph 1,1 behind fillcolor rgb '#d9d9d9' fillstyle solid 1.0 noborder\n"
    << "unset key\n"
    << "plot " << data_file(c)
    << " using 'x_index':'y_index':(0.5):(0.5):'mean_rank' with boxxyerror fillstyle solid 1.0 noborder fillcolor palette notitle, \\\n"
    << "     '' using 'x_index':'y_index':" << c.data.column("label") + 1 << " with labels font ',10' notitle\n";
  c.plot = p.str();
  return c;
}

// ---- pareto ---------------------------------------------------------------------------------------

std::vector<bool> pareto_front(const std::vector<ParetoPoint>& points) {
  const auto placeable = [](const ParetoPoint& q) {
    return std::isfinite(q.cost_cpu_s) && q.cost_cpu_s > 0.0 && std::isfinite(q.error);
  };
  std::vector<bool> front(points.size(), false);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!placeable(points[i])) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < points.size() && !dominated; ++j) {
      if (j == i || !placeable(points[j])) continue;
      const ParetoPoint &a = points[j], &b = points[i];
      dominated = a.cost_cpu_s <= b.cost_cpu_s && a.error <= b.error &&
                  (a.cost_cpu_s < b.cost_cpu_s || a.error < b.error);
    }
    front[i] = !dominated;
  }
  return front;
}

Chart pareto_chart(const ParetoChartInput& in) {
  Chart c;
  c.kind = "pareto";
  c.stem = in.stem;
  c.title = in.title;
  c.data.columns = {"label", "group", "verdict", "cost_cpu_s", in.error_column, "pareto"};
  std::vector<std::size_t> order(in.points.size());
  std::iota(order.begin(), order.end(), 0);
  const auto cost_key = [](double v) { return std::isfinite(v) ? v : std::numeric_limits<double>::infinity(); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const ParetoPoint &x = in.points[a], &y = in.points[b];
    if (x.pareto != y.pareto) return x.pareto;
    return cost_key(x.cost_cpu_s) < cost_key(y.cost_cpu_s);
  });
  std::vector<std::string> groups;
  for (std::size_t i : order) {
    const ParetoPoint& q = in.points[i];
    const std::string group = filter_safe(q.group);
    c.data.add_row({q.label, group, q.verdict, csv_number(q.cost_cpu_s), csv_number(q.error), q.pareto ? "1" : "0"});
    if (std::find(groups.begin(), groups.end(), group) == groups.end()) groups.push_back(group);
    if (!(std::isfinite(q.cost_cpu_s) && q.cost_cpu_s > 0.0 && std::isfinite(q.error))) {
      c.notes.push_back("not plotted: " + q.label + (q.verdict.empty() ? "" : " (" + q.verdict + ")") +
                        ": no finite cost > 0 and error");
    } else if (in.log_error && !(q.error > 0.0)) {
      c.notes.push_back("not plotted: " + q.label + ": error " + general(q.error, 6) + " <= 0 on the log error axis");
    }
  }
  c.width_px = 1000;
  c.height_px = 680;
  // y from 0 (or the lowest error) to above the largest error and the tolerance line.
  double y_lo = 0.0, y_hi = in.tolerance ? *in.tolerance : 0.0;
  for (const ParetoPoint& q : in.points) {
    if (!std::isfinite(q.error)) continue;
    y_lo = std::min(y_lo, q.error);
    y_hi = std::max(y_hi, q.error);
  }
  if (!(y_hi > y_lo)) y_hi = y_lo + 1.0;
  const double pad = 0.08 * (y_hi - y_lo);
  // Log axis: the positive errors (and tolerance) span [lo_pos, hi_pos].
  double lo_pos = in.tolerance && *in.tolerance > 0.0 ? *in.tolerance : std::numeric_limits<double>::infinity();
  double hi_pos = in.tolerance && *in.tolerance > 0.0 ? *in.tolerance : 0.0;
  for (const ParetoPoint& q : in.points) {
    if (!(std::isfinite(q.error) && q.error > 0.0)) continue;
    lo_pos = std::min(lo_pos, q.error);
    hi_pos = std::max(hi_pos, q.error);
  }
  if (!(hi_pos > 0.0)) lo_pos = 0.1, hi_pos = 1.0;
  const std::string err = in.error_column;
  const std::string placeable =
      in.log_error ? "column('cost_cpu_s') > 0 && column(" + gnuplot_string(err) + ") > 0" : "column('cost_cpu_s') > 0";
  std::ostringstream p;
  p << "set title " << gnuplot_string(c.title) << " font ',12'\n"
    << "set xlabel 'cost: median CPU time per run [s] (log scale)'\n"
    << "set ylabel " << gnuplot_string(in.error_label) << "\n"
    << "set logscale x\n"
    << "set grid\n"
    << "set key outside right top box\n"
    << "set offsets graph 0.05, graph 0.3, 0, 0\n";
  if (in.log_error) {
    p << "set logscale y\n"
      << "set yrange [" << general(0.5 * lo_pos, 6) << ":" << general(2.0 * hi_pos, 6) << "]\n";
  } else {
    p << "set yrange [" << general(y_lo < 0.0 ? y_lo - pad : 0.0, 6) << ":" << general(y_hi + pad, 6) << "]\n";
  }
  if (in.tolerance) {
    p << "set arrow 1 from graph 0, first " << num(*in.tolerance) << " to graph 1, first " << num(*in.tolerance)
      << " nohead dt 2 lw 1.5 lc rgb '#CC0000' front\n";
  }
  p << "plot ";
  // Every series after the first re-reads the same file ('').
  bool first = true;
  const std::string file = data_file(c);
  const auto next = [&]() -> std::ostream& {
    p << (first ? file : ", \\\n     ''");
    first = false;
    return p;
  };
  for (std::size_t g = 0; g < groups.size(); ++g) {
    next() << " using 'cost_cpu_s':" << filtered(placeable + " && " + eq("group", groups[g]), err)
           << " with points pt 7 ps 1.3 lc rgb " << gnuplot_string(color(g)) << " title "
           << gnuplot_string(groups[g].empty() ? "settings" : groups[g]);
  }
  next() << " using 'cost_cpu_s':" << filtered(placeable + " && column('pareto') == 1", err)
         << " with linespoints lw 2 lc rgb '#000000' pt 6 ps 2.2 title 'Pareto front'";
  // The label by column number: a column name would go through strcol(), which cuts at a quoted comma.
  next() << " using 'cost_cpu_s':" << filtered(placeable, err) << ":" << c.data.column("label") + 1
         << " with labels left offset char 0.8,0.6 font ',8' notitle";
  if (in.tolerance) {
    p << ", \\\n     NaN with lines dt 2 lw 1.5 lc rgb '#CC0000' title "
      << gnuplot_string("tolerance " + general(*in.tolerance, 6));
  }
  p << "\n";
  c.plot = p.str();
  return c;
}

// ---- stability ------------------------------------------------------------------------------------

const std::vector<VerdictCategory>& verdict_categories() {
  static const std::vector<VerdictCategory> k = {
      {"reference", "reference setting", "#2166AC"},
      {"ok", "ok (within tolerance)", "#1A9850"},
      {"wrong", "stable but wrong (beyond tolerance)", "#FDAE61"},
      {"unstable", "unstable", "#D73027"},
      {"failed", "failed (other cause)", "#762A83"},
      {"no_data", "no data", "#BDBDBD"},
  };
  return k;
}

Chart stability_chart(const StabilityChartInput& in) {
  Chart c;
  c.kind = "stability";
  c.stem = "stability_" + file_stem_token(in.sweep_name);
  c.title = "stability map: sweep " + in.sweep_name + ", " + in.x_axis.substr(in.x_axis.rfind('/') + 1) +
            (in.y_axis.empty() ? "" : " x " + in.y_axis.substr(in.y_axis.rfind('/') + 1)) +
            "\nverdict per setting, tolerance max |ΔR| = " + general(in.tolerance_max_abs_delta_r, 6) +
            "; label = max |ΔR| against the reference";
  const std::vector<std::string> ys = in.y_values.empty() ? std::vector<std::string>{""} : in.y_values;
  const auto& cats = verdict_categories();
  std::map<std::pair<std::size_t, std::size_t>, const StabilityCell*> at;
  for (const StabilityCell& cell : in.cells) {
    if (std::none_of(cats.begin(), cats.end(), [&](const auto& k) { return k.keyword == cell.verdict; })) {
      throw std::invalid_argument("stability chart: unknown verdict '" + cell.verdict + "'");
    }
    at[{index_of(in.x_values, cell.x_value, "x value"), index_of(ys, cell.y_value, "y value")}] = &cell;
  }
  c.data.columns = {"x_value", "y_value", "x_index", "y_index", "verdict", "max_abs_delta_r", "n_settings", "label"};
  std::set<std::string> used;
  for (std::size_t y = 0; y < ys.size(); ++y) {
    for (std::size_t x = 0; x < in.x_values.size(); ++x) {
      const auto it = at.find({x, y});
      const StabilityCell* cell = it == at.end() ? nullptr : it->second;
      const std::string verdict = cell ? cell->verdict : "no_data";
      const double d = cell ? cell->max_abs_delta_r : kChartNaN;
      used.insert(verdict);
      c.data.add_row({display_value(in.x_values[x]), display_value(ys[y]), std::to_string(x), std::to_string(y), verdict,
                      csv_number(d), std::to_string(cell ? cell->n_settings : 0),
                      std::isfinite(d) ? general(d, 2) : std::string()});
    }
  }
  std::vector<std::string> x_labels, y_labels;
  for (const auto& v : in.x_values) x_labels.push_back(display_value(v));
  for (const auto& v : ys) y_labels.push_back(display_value(v));
  c.width_px = std::max(1000, static_cast<int>(520 + 110 * in.x_values.size()));
  c.height_px = std::max(480, static_cast<int>(220 + 60 * ys.size()));
  std::ostringstream p;
  p << "set title " << gnuplot_string(c.title) << " font ',12'\n"
    << "set xlabel " << gnuplot_string(axis_label(in.x_axis)) << "\n"
    << "set ylabel " << gnuplot_string(in.y_axis.empty() ? std::string() : axis_label(in.y_axis)) << "\n"
    << "set xrange [-0.5:" << num(static_cast<double>(in.x_values.size()) - 0.5) << "]\n"
    << "set yrange [-0.5:" << num(static_cast<double>(ys.size()) - 0.5) << "]\n"
    << category_tics("x", x_labels) << category_tics("y", y_labels) << "set tics scale 0\n"
    << "set key outside right top box title 'verdict'\n"
    << "plot ";
  bool first = true;
  for (const VerdictCategory& k : cats) {
    if (!used.count(std::string(k.keyword))) continue;
    p << (first ? data_file(c) : ", \\\n     ''") << " using 'x_index':"
      << filtered(eq("verdict", std::string(k.keyword)), "y_index") << ":(0.48):(0.48) with boxxyerror fillstyle solid 1.0 "
      << "border lc rgb '#ffffff' fillcolor rgb " << gnuplot_string(k.color) << " title " << gnuplot_string(k.label);
    first = false;
  }
  p << ", \\\n     '' using 'x_index':'y_index':" << c.data.column("label") + 1 << " with labels font ',9' notitle\n";
  c.plot = p.str();
  return c;
}

}  // namespace sievebench::jobs
