#include "jobs/charts/chart.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "fitting/model_registry.h"
#include "jobs/charts/palette.h"
#include "jobs/io/json_reader.h"

namespace sievebench::jobs {
namespace {

std::string color(std::size_t i) { return series_style(i).color; }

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

std::string data_file(const Chart& c) { return gnuplot_string(c.stem + ".csv"); }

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

std::string display_number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "NaN" : (v > 0 ? "inf" : "-inf");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string display_value(std::string_view value_json) {
  const nlohmann::json v = nlohmann::json::parse(value_json, nullptr, false);
  if (!v.is_discarded() && v.is_string()) return v.get<std::string>();
  if (!v.is_discarded() && v.is_number_float()) return display_number(v.get<double>());
  return std::string(value_json);
}

std::string setting_caption(const std::vector<AxisValue>& setting) {
  std::string out;
  for (const auto& [pointer, value] : setting) {
    if (!out.empty()) out += ", ";
    const std::string label = axis_label(pointer);
    std::string words = label.substr(0, label.find('\n'));  // "frequency [Hz]"
    std::string unit;
    if (const auto b = words.rfind(" ["); b != std::string::npos && words.back() == ']') {
      unit = words.substr(b + 2, words.size() - b - 3);
      words.resize(b);
    }
    out += words + " = " + display_value(value) + (unit.empty() ? "" : " " + unit);
  }
  return out;
}

std::size_t text_width(std::string_view text) {
  std::size_t n = 0;
  for (const char ch : text) n += (static_cast<unsigned char>(ch) & 0xC0) != 0x80;  // UTF-8 code points
  return n;
}

std::string wrap_text(std::string_view text, std::size_t max_chars) {
  std::string out, line;
  const auto flush_line = [&] {
    if (!out.empty()) out += '\n';
    out += line;
    line.clear();
  };
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::string_view para = text.substr(start, end - start);
    std::size_t p = 0;
    while (p < para.size()) {
      std::size_t q = para.find(' ', p);
      if (q == std::string_view::npos) q = para.size();
      const std::string_view word = para.substr(p, q - p);
      if (!line.empty() && text_width(line) + 1 + text_width(word) > max_chars) flush_line();
      if (!line.empty()) line += ' ';
      line.append(word);
      p = q + 1;
    }
    flush_line();
    start = end + 1;
  }
  return out;
}

std::string title_commands(const std::string& title, int width_px, std::string_view font) {
  // Sans 12 pt averages ~9 px per character; the title spans the whole canvas less ~40 px.
  const std::size_t max_chars = static_cast<std::size_t>(std::max(40, (width_px - 40) / 9));
  const std::string wrapped = wrap_text(title, max_chars);
  const long lines = 1 + std::count(wrapped.begin(), wrapped.end(), '\n');
  // tmargin in character heights of the 10 pt base font: 1.35 per 12 pt title line plus 1.5 spare.
  return "set title " + gnuplot_string(wrapped) + " font " + gnuplot_string(std::string(font)) + "\n" +
         "set tmargin " + std::to_string(static_cast<int>(std::ceil(1.35 * static_cast<double>(lines) + 1.5))) + "\n";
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

std::string gnuplot_script(const Chart& chart, PngTerminal png, bool pdf) {
  std::ostringstream s;
  s << "# sievebench chart " << chart.kind << ": " << comment_text(chart.title) << "\n"
    << "# Data: " << comment_text(chart.stem + ".csv (same directory). Re-run after editing: gnuplot " + chart.stem + ".gp")
    << "\n";
  for (const auto& n : chart.notes) s << "# note: " << comment_text(n) << "\n";
  const std::string size = std::to_string(chart.width_px) + "," + std::to_string(chart.height_px);
  const std::string png_terminal = png == PngTerminal::pngcairo
                                       ? "pngcairo noenhanced size " + size + " font 'Sans,10'"
                                       : "png noenhanced size " + size;
  // PDF: the same layout at 96 px per inch (fonts in pt scale with it as on the PNG).
  char inches[64];
  std::snprintf(inches, sizeof inches, "%.3fin,%.3fin", chart.width_px / 96.0, chart.height_px / 96.0);
  s << "do for [ext in " << (pdf ? "'png svg pdf'" : "'png svg'") << "] {\n"
    << "  if (ext eq 'png') {\n"
    << "    set terminal " << png_terminal << "\n"
    << "  } else {\n"
    << "    if (ext eq 'svg') {\n"
    << "      set terminal svg noenhanced size " << size << " font 'Sans,10' background '#ffffff'\n"
    << "    } else {\n"
    << "      set terminal pdfcairo noenhanced size " << inches << " font 'Sans,7.5'\n"
    << "    }\n"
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

namespace {

std::string model_key(const ModelCurve& m) {
  if (!m.usable) return m.model + " (" + m.status + ")";
  if (m.note.size()) return m.model + ": " + m.note;
  if (m.best) return m.model + ": best, ΔAICc 0";
  if (std::isfinite(m.delta_aicc)) return m.model + ": ΔAICc " + display_number(m.delta_aicc);
  return m.model;
}

}  // namespace

Chart residual_chart(const ResidualChartInput& in) {
  Chart c;
  c.kind = "residual";
  c.stem = in.stem.empty() ? "residual_" + std::to_string(in.job_id) : in.stem;
  c.notes = in.notes;
  if (!in.title.empty()) {
    c.title = in.title;
  } else {
    const std::string setting = in.setting.empty() ? "no swept parameter" : setting_caption(in.setting);
    c.title = "residual curves: sweep " + in.sweep_name + ", job " + std::to_string(in.job_id) + " (run " +
              std::to_string(in.run_id) + ", seed " + std::to_string(in.seed) + ")\n" + setting;
  }
  c.data.columns = {"scope", "curve", "series", "model", "fit_status", "t_s", "remaining_fraction"};
  // Panels without samples would be empty frames: left out, with a note.
  std::vector<const ResidualPanel*> panels;
  for (const ResidualPanel& p : in.panels) {
    if (p.t_s.empty()) {
      c.notes.push_back("curve " + p.label + " has no samples: no panel");
      continue;
    }
    panels.push_back(&p);
  }
  const bool bars = std::any_of(panels.begin(), panels.end(), [](const ResidualPanel* p) { return !p->sigma_fraction.empty(); });
  if (bars) c.data.columns.push_back("sigma_fraction");
  for (const ResidualPanel* p : panels) {
    const std::string scope = std::to_string(p->scope);
    for (std::size_t i = 0; i < p->t_s.size(); ++i) {
      std::vector<std::string> row{scope, p->label, "data", "", "", csv_number(p->t_s[i]), csv_number(p->remaining_fraction[i])};
      if (bars) row.push_back(i < p->sigma_fraction.size() ? csv_number(p->sigma_fraction[i]) : "");
      c.data.add_row(std::move(row));
    }
    for (const ModelCurve& m : p->models) {
      for (std::size_t i = 0; i < m.t_s.size(); ++i) {
        std::vector<std::string> row{scope, p->label, "model", m.model, m.status, csv_number(m.t_s[i]),
                                     csv_number(m.remaining_fraction[i])};
        if (bars) row.emplace_back();
        c.data.add_row(std::move(row));
      }
    }
  }

  // An odd number of panels leaves one cell of the 2-column layout free: it holds the shared key
  // (no empty panel); otherwise every panel has its own key.
  const std::size_t n = std::max<std::size_t>(panels.size(), 1);
  const std::size_t cols = std::min<std::size_t>(n + (n % 2 == 1 && n > 1 ? 1 : 0), 2);
  const bool shared_key = n > 1 && n % 2 == 1;
  const std::size_t rows = (n + (shared_key ? 1 : 0) + cols - 1) / cols;
  if (c.width_px == 960) c.width_px = static_cast<int>(720 * cols);
  if (c.height_px == 640) c.height_px = static_cast<int>(520 * rows + 80);
  const std::size_t title_chars = static_cast<std::size_t>(std::max(40, (c.width_px - 40) / 9));
  std::ostringstream p;
  p << "set multiplot layout " << rows << "," << cols << " title " << gnuplot_string(wrap_text(c.title, title_chars))
    << " font ',12'\n";
  if (panels.empty()) {
    p << "set label 1 'no fitted curve in this run' at graph 0.5,0.5 center\n"
      << "plot [0:1] [0:1] NaN notitle\n";
  }
  // Markers every ~1/12 of a model curve (model styles differ in colour, dash and marker:
  // jobs/charts/palette.h), so coinciding curves stay distinguishable.
  const auto model_line = [](const ModelCurve& m) {
    const SeriesStyle st = model_style(m.model);
    const std::size_t every = std::max<std::size_t>(m.t_s.size() / 12, 1);
    return "with linespoints lw 1.6 " + std::string("lc rgb '") + st.color + "' dt " +
           std::to_string(m.usable ? st.dash_type : 2) + " pt " + std::to_string(st.point_type) + " ps 0.7 pi " +
           std::to_string(every);
  };
  for (const ResidualPanel* panel : panels) {
    const std::string in_scope = "column('scope') == " + std::to_string(panel->scope);
    p << "set title " << gnuplot_string(panel->label) << "\n"
      << "set xlabel 'time since vibration start t [s]'\n"
      << "set ylabel 'remaining mass fraction R [-]'\n"
      << "set xrange [0:*]\n"
      << "set yrange [0:1.05]\n"
      << "set grid\n"
      << (shared_key ? "unset key\n" : "set key top right font ',9' samplen 3 spacing 0.9 box opaque\n")
      << "plot " << data_file(c) << " using 't_s':" << filtered(in_scope + " && " + eq("series", "data"), "remaining_fraction")
      << (panel->sigma_fraction.empty() ? std::string(" with points") : std::string(":'sigma_fraction' with yerrorbars"))
      << " pt 7 ps 0.6 lc rgb '" << kDataColor << "' title "
      << gnuplot_string(in.data_title + (panel->sigma_fraction.empty() ? "" : " ± 1σ"));
    for (const ModelCurve& m : panel->models) {
      p << ", \\\n     '' using 't_s':"
        << filtered(in_scope + " && " + eq("series", "model") + " && " + eq("model", m.model), "remaining_fraction")
        << " " << model_line(m) << " title " << gnuplot_string(model_key(m));
    }
    p << "\n";
  }
  if (shared_key) {
    // The free cell: only the key (every model once, keyed as in the first panel that has it).
    std::vector<const ModelCurve*> seen;
    for (const ResidualPanel* panel : panels) {
      for (const ModelCurve& m : panel->models) {
        if (std::none_of(seen.begin(), seen.end(), [&](const ModelCurve* x) { return x->model == m.model; })) seen.push_back(&m);
      }
    }
    p << "unset title\nunset xlabel\nunset ylabel\nunset border\nunset tics\nunset grid\n"
      << "set key center center font ',10' samplen 3 box title 'key (ΔAICc within each curve; first panel shown)'\n"
      << "set xrange [0:1]\nset yrange [0:1]\n"
      << "plot NaN with points pt 7 ps 0.6 lc rgb '" << kDataColor << "' title " << gnuplot_string(in.data_title);
    for (const ModelCurve* m : seen) p << ", \\\n     NaN " << model_line(*m) << " title " << gnuplot_string(model_key(*m));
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
    if (!models.empty() && rank_sum[idx.front()].second > 0) {
      c.title += "; best overall: " + models.front() + " (average mean rank " + fixed(avg(idx.front()), 2) + ")";
    }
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
  p << title_commands(c.title, c.width_px)
    << "set xlabel " << gnuplot_string(axis_label(by.parameter)) << "\n"
    << "set ylabel 'screening model'\n"
    << "set xrange [-0.5:" << num(static_cast<double>(values.size()) - 0.5) << "]\n"
    << "set yrange [" << num(static_cast<double>(models.size()) - 0.5) << ":-0.5]\n"
    << category_tics("x", values) << category_tics("y", models) << "set tics scale 0\n"
    << "set cbrange [1:" << num(std::max(2.0, std::ceil(max_rank))) << "]\n"  // [1:1] is an empty range: gnuplot refuses it
    // Colour-blind-safe sequential palette (jobs/charts/palette.h: viridis, yellow = best).
    << viridis_palette(true) << "\n"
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

namespace {

// Greedy label placement in graph coordinates (u, v in [0, 1]): each label tries positions around
// its point and takes the first whose box overlaps no earlier label and no point marker, else the
// one with the least overlap. Boxes from the label length at ~6 px per character, 13 px high.
struct LabelBox {
  double u0, v0, u1, v1;
};

double overlap(const LabelBox& a, const LabelBox& b) {
  const double w = std::min(a.u1, b.u1) - std::max(a.u0, b.u0), h = std::min(a.v1, b.v1) - std::max(a.v0, b.v0);
  return w > 0 && h > 0 ? w * h : 0.0;
}

struct PlacedLabel {
  double u = 0, v = 0;  // anchor in graph coordinates
  bool left = true;     // text starts at the anchor (else ends there)
};

std::vector<PlacedLabel> place_labels(const std::vector<std::pair<double, double>>& pts, const std::vector<std::size_t>& chars,
                                      double plot_w_px, double plot_h_px) {
  const double cw = 6.0 / plot_w_px, lh = 13.0 / plot_h_px, mu = 7.0 / plot_w_px, mv = 7.0 / plot_h_px;
  std::vector<LabelBox> taken;
  for (const auto& [u, v] : pts) taken.push_back({u - mu, v - mv, u + mu, v + mv});
  // (du, dv) offsets of the anchor in px and the side the text extends to.
  struct Cand {
    double du, dv;
    bool left;
  };
  // Right of the point first, then left, in rows 16 px apart above and below (13 px text height).
  std::vector<Cand> kCands;
  for (int k = 0; k < 4; ++k) {
    for (const double dv : {6.0 + 32.0 * k, -10.0 - 32.0 * k, 22.0 + 32.0 * k, -26.0 - 32.0 * k}) {
      kCands.push_back({9, dv, true});
      kCands.push_back({-9, dv, false});
    }
  }
  std::vector<PlacedLabel> out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double w = cw * static_cast<double>(chars[i]);
    double best_cost = std::numeric_limits<double>::infinity();
    PlacedLabel best;
    LabelBox best_box{};
    for (const Cand& k : kCands) {
      const double au = pts[i].first + k.du / plot_w_px, av = pts[i].second + k.dv / plot_h_px;
      const LabelBox box{k.left ? au : au - w, av - lh / 2, k.left ? au + w : au, av + lh / 2};
      double cost = 0.0;
      for (const LabelBox& t : taken) cost += overlap(box, t);
      // Outside the plot area counts as overlap too (the label would be cut).
      cost += std::max(0.0, box.u1 - 1.0) * lh + std::max(0.0, -box.u0) * lh + std::max(0.0, box.v1 - 1.0) * w +
              std::max(0.0, -box.v0) * w;
      if (cost < best_cost) {
        best_cost = cost;
        best = {au, av, k.left};
        best_box = box;
      }
      if (cost == 0.0) break;
    }
    taken.push_back(best_box);
    out.push_back(best);
  }
  return out;
}

}  // namespace

Chart pareto_chart(const ParetoChartInput& in) {
  Chart c;
  c.kind = "pareto";
  c.stem = in.stem;
  c.title = in.title;
  c.data.columns = {"label", "group", "verdict", "cost_cpu_s", in.error_column, "pareto", "plot_y", "label_x", "label_y", "label_align"};
  std::vector<std::size_t> order(in.points.size());
  std::iota(order.begin(), order.end(), 0);
  const auto cost_key = [](double v) { return std::isfinite(v) ? v : std::numeric_limits<double>::infinity(); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const ParetoPoint &x = in.points[a], &y = in.points[b];
    if (x.pareto != y.pareto) return x.pareto;
    return cost_key(x.cost_cpu_s) < cost_key(y.cost_cpu_s);
  });
  const auto has_cost = [](const ParetoPoint& q) { return std::isfinite(q.cost_cpu_s) && q.cost_cpu_s > 0.0; };
  const auto has_error = [&](const ParetoPoint& q) { return std::isfinite(q.error) && (!in.log_error || q.error > 0.0); };
  // Ranges from the data (gnuplot's log autoscale extends to whole decades: 30 s for data <= 1.2 s).
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = 0.0;
  double y_lo = 0.0, y_hi = in.tolerance ? *in.tolerance : 0.0;
  double lo_pos = in.tolerance && *in.tolerance > 0.0 ? *in.tolerance : std::numeric_limits<double>::infinity();
  double hi_pos = in.tolerance && *in.tolerance > 0.0 ? *in.tolerance : 0.0;
  bool any_marked = false;  // a point with a cost but no error: drawn in the band at the top
  for (const ParetoPoint& q : in.points) {
    if (has_cost(q)) {
      x_lo = std::min(x_lo, q.cost_cpu_s);
      x_hi = std::max(x_hi, q.cost_cpu_s);
      any_marked = any_marked || !has_error(q);
    }
    if (std::isfinite(q.error)) {
      y_lo = std::min(y_lo, q.error);
      y_hi = std::max(y_hi, q.error);
    }
    if (std::isfinite(q.error) && q.error > 0.0) {
      lo_pos = std::min(lo_pos, q.error);
      hi_pos = std::max(hi_pos, q.error);
    }
  }
  if (!(x_hi > 0.0)) x_lo = 0.1, x_hi = 1.0;
  // A factor 1.5 below and 2 above (room for the labels right of the last point).
  x_lo /= 1.5, x_hi *= 2.0;
  if (!(y_hi > y_lo)) y_hi = y_lo + 1.0;
  if (!(hi_pos > 0.0)) lo_pos = 0.1, hi_pos = 1.0;
  const double pad = 0.08 * (y_hi - y_lo);
  // Linear: [0 or below the lowest error, top]; the band for points without an error above the data.
  double yr_lo = y_lo < 0.0 ? y_lo - pad : 0.0, yr_top = y_hi + pad, band_y = kChartNaN;
  if (in.log_error) yr_lo = 0.5 * lo_pos, yr_top = 2.0 * hi_pos;
  if (any_marked) {
    band_y = in.log_error ? yr_top * 1.6 : yr_top + 1.5 * pad;
    yr_top = in.log_error ? band_y * 1.8 : band_y + 1.5 * pad;
  }
  c.width_px = 1000;
  c.height_px = 680;
  const auto gu = [&](double x) { return std::log(x / x_lo) / std::log(x_hi / x_lo); };
  const auto gv = [&](double y) {
    return in.log_error ? std::log(y / yr_lo) / std::log(yr_top / yr_lo) : (y - yr_lo) / (yr_top - yr_lo);
  };
  const auto from_u = [&](double u) { return x_lo * std::pow(x_hi / x_lo, u); };
  const auto from_v = [&](double v) {
    return in.log_error ? yr_lo * std::pow(yr_top / yr_lo, v) : yr_lo + v * (yr_top - yr_lo);
  };
  std::vector<std::pair<double, double>> pts;
  std::vector<std::size_t> chars, placed_index(in.points.size(), SIZE_MAX);
  for (std::size_t i : order) {
    const ParetoPoint& q = in.points[i];
    if (!has_cost(q)) continue;
    placed_index[i] = pts.size();
    pts.emplace_back(gu(q.cost_cpu_s), gv(has_error(q) ? q.error : band_y));
    chars.push_back(text_width(q.label));
  }
  // Plot area of the 1000 x 680 canvas less the outside key (~230 px) and margins.
  const std::vector<PlacedLabel> labels =
      place_labels(pts, chars, static_cast<double>(c.width_px) - 330.0, static_cast<double>(c.height_px) - 190.0);
  std::vector<std::string> groups;
  for (std::size_t i : order) {
    const ParetoPoint& q = in.points[i];
    const std::string group = filter_safe(q.group);
    std::string plot_y, lx, ly, la;
    if (placed_index[i] != SIZE_MAX) {
      const PlacedLabel& l = labels[placed_index[i]];
      plot_y = csv_number(has_error(q) ? q.error : band_y);
      lx = csv_number(from_u(l.u));
      ly = csv_number(from_v(l.v));
      la = l.left ? "left" : "right";
    }
    c.data.add_row({q.label, group, q.verdict, csv_number(q.cost_cpu_s), csv_number(q.error), q.pareto ? "1" : "0",
                    plot_y, lx, ly, la});
    if (std::find(groups.begin(), groups.end(), group) == groups.end()) groups.push_back(group);
    if (!has_cost(q)) {
      c.notes.push_back("not plotted: " + q.label + (q.verdict.empty() ? "" : " (" + q.verdict + ")") +
                        ": no finite cost > 0");
    } else if (!has_error(q)) {
      c.notes.push_back("drawn in the top band: " + q.label + (q.verdict.empty() ? "" : " (" + q.verdict + ")") +
                        (std::isfinite(q.error) ? ": error " + general(q.error, 4) + " <= 0 on the log error axis"
                                                : ": no error"));
    }
  }
  const std::string err = in.error_column;
  const std::string placed = "column('cost_cpu_s') > 0 && column(" + gnuplot_string(err) + ") == column('plot_y')";
  std::ostringstream p;
  p << title_commands(c.title, c.width_px)
    << "set xlabel 'cost: median CPU time per run [s] (log scale)'\n"
    << "set ylabel " << gnuplot_string(in.error_label) << "\n"
    << "set logscale x\n"
    << "set xrange [" << general(x_lo, 6) << ":" << general(x_hi, 6) << "]\n"
    << "set grid\n"
    << "set key outside right top box\n";
  if (in.log_error) p << "set logscale y\n";
  p << "set yrange [" << general(yr_lo, 6) << ":" << general(yr_top, 6) << "]\n";
  if (in.tolerance) {
    p << "set arrow 1 from graph 0, first " << num(*in.tolerance) << " to graph 1, first " << num(*in.tolerance)
      << " nohead dt 2 lw 1.5 lc rgb '" << kToleranceColor << "' front\n";
  }
  if (any_marked) {
    const double sep = in.log_error ? std::sqrt(band_y * 2.0 * hi_pos) : band_y - 0.75 * pad;  // between data and band
    p << "set arrow 2 from graph 0, first " << general(sep, 6) << " to graph 1, first " << general(sep, 6)
      << " nohead dt 3 lw 1 lc rgb '#7F7F7F' back\n"
      << "set label 2 'no error (unstable / failed / <= 0): cost only' at graph 0.01, first " << general(band_y, 6)
      << " left offset 0,1 font ',8' tc rgb '#555555'\n";
  }
  p << "plot ";
  bool first = true;
  const std::string file = data_file(c);
  const auto next = [&]() -> std::ostream& {
    p << (first ? file : ", \\\n     ''");
    first = false;
    return p;
  };
  for (std::size_t g = 0; g < groups.size(); ++g) {
    next() << " using 'cost_cpu_s':" << filtered(placed + " && " + eq("group", groups[g]), "plot_y")
           << " with points pt 7 ps 1.3 lc rgb " << gnuplot_string(color(g)) << " title "
           << gnuplot_string(groups[g].empty() ? "settings" : groups[g]);
  }
  next() << " using 'cost_cpu_s':" << filtered(placed + " && column('pareto') == 1", "plot_y")
         << " with linespoints lw 2 lc rgb '" << kDataColor << "' pt 6 ps 2.2 title 'Pareto front'";
  if (any_marked) {
    next() << " using 'cost_cpu_s':" << filtered("column('cost_cpu_s') > 0 && column('plot_y') != column(" + gnuplot_string(err) + ")", "plot_y")
           << " with points pt 2 ps 1.6 lw 2 lc rgb '" << kToleranceColor << "' title 'no error (unstable / failed)'";
  }
  // Labels at their placed anchors, by column number: a column name would go through strcol(), which
  // cuts at a quoted comma.
  for (const char* align : {"left", "right"}) {
    next() << " using 'label_x':" << filtered(eq("label_align", align), "label_y") << ":" << c.data.column("label") + 1
           << " with labels " << align << " font ',8' notitle";
  }
  if (in.tolerance) {
    p << ", \\\n     NaN with lines dt 2 lw 1.5 lc rgb '" << kToleranceColor << "' title "
      << gnuplot_string("tolerance " + display_number(*in.tolerance));
  }
  p << "\n";
  c.plot = p.str();
  return c;
}

// ---- stability ------------------------------------------------------------------------------------

const std::vector<VerdictCategory>& verdict_categories() {
  static const std::vector<VerdictCategory> k = {
      // Okabe-Ito hues (jobs/charts/palette.h): good = blues/green, bad = orange/vermillion/purple.
      {"reference", "reference setting", kSeriesColors[0]},
      {"ok", "ok (within tolerance)", kSeriesColors[2]},
      {"wrong", "stable but wrong (beyond tolerance)", kSeriesColors[1]},
      {"unstable", "unstable", kSeriesColors[3]},
      {"failed", "failed (other cause)", kSeriesColors[4]},
      {"no_data", "no data", kMissingColor},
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
  p << title_commands(c.title, c.width_px)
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
