#include "jobs/charts/chart_study.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "jobs/charts/chart_table.h"
#include "jobs/io/csv.h"
#include "jobs/io/json_reader.h"

namespace sievebench::jobs {
namespace {

std::string last_token(const std::string& pointer) { return pointer.substr(pointer.rfind('/') + 1); }

std::string value_of(const SettingSummary& s, const std::string& axis) {
  for (const auto& [pointer, value] : s.setting) {
    if (pointer == axis) return value;
  }
  return {};
}

// Larger = worse; a merged cell shows the worst of its settings.
int severity(Verdict v) {
  switch (v) {
    case Verdict::reference: return 0;
    case Verdict::ok: return 1;
    case Verdict::no_data: return 2;
    case Verdict::wrong: return 3;
    case Verdict::failed: return 4;
    case Verdict::unstable: return 5;
  }
  return 2;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : sep) + x;
  return out;
}

double parse_number(const std::string& text, int line, const std::string& column) {
  double v = 0.0;
  const char* b = text.data();
  const char* e = b + text.size();
  while (b < e && *b == ' ') ++b;
  while (e > b && e[-1] == ' ') --e;
  const auto r = std::from_chars(b, e, v);
  if (b == e || r.ec != std::errc() || r.ptr != e) {
    throw std::invalid_argument("line " + std::to_string(line) + ", column " + column + ": expected a number");
  }
  return v;
}

}  // namespace

std::string resolve_axis(const std::vector<std::string>& axes, const std::string& name, const std::string& option) {
  std::vector<std::string> hits;
  for (const auto& a : axes) {
    if (a == name) return a;
    if (name.find('/') == std::string::npos && last_token(a) == name) hits.push_back(a);
  }
  if (hits.size() == 1) return hits.front();
  const std::string known = axes.empty() ? std::string("none") : join(axes, ", ");
  if (hits.empty()) throw std::runtime_error(option + ": '" + name + "' is not a swept axis (swept: " + known + ")");
  throw std::runtime_error(option + ": '" + name + "' names several axes (" + join(hits, ", ") + "): give the pointer");
}

ParetoChartInput pareto_input(const Study& study) {
  ParetoChartInput in;
  in.stem = "pareto_" + file_stem_token(study.sweep_name);
  in.error_column = "max_abs_delta_r";
  in.error_label = "error: max |ΔR(t)| against the reference [-] (lower = more accurate)";
  in.tolerance = study.options.tolerance_max_abs_delta_r;
  std::vector<std::string> axes;
  for (const auto& a : study.axes) axes.push_back(last_token(a));
  std::string ref = study.reference_index >= 0
                        ? setting_label(study.settings[static_cast<std::size_t>(study.reference_index)].setting)
                        : std::string("none");
  in.title = "error vs cost: sweep " + study.sweep_name + " over " + join(axes, " x ") + "\nreference " + ref +
             (std::isfinite(study.reference_noise)
                  ? ", its seed noise max |ΔR| = " + display_number(study.reference_noise)
                  : std::string());
  for (const SettingSummary& s : study.settings) {
    ParetoPoint q;
    q.label = setting_label(s.setting);
    q.group = study.axes.size() >= 2 ? last_token(study.axes.front()) + "=" + display_value(value_of(s, study.axes.front()))
                                     : std::string("settings");
    q.verdict = to_string(s.verdict);
    q.cost_cpu_s = s.median_cpu_s;
    q.error = s.max_abs_delta_r;
    q.pareto = s.pareto;
    in.points.push_back(std::move(q));
  }
  return in;
}

StabilityChartInput stability_input(const Study& study, const std::string& x_axis, const std::string& y_axis) {
  if (study.axes.empty()) throw std::runtime_error("sweep " + study.sweep_name + " has no swept axis to map");
  StabilityChartInput in;
  in.sweep_name = study.sweep_name;
  in.tolerance_max_abs_delta_r = study.options.tolerance_max_abs_delta_r;
  in.x_axis = x_axis.empty() ? study.axes[0] : resolve_axis(study.axes, x_axis, "--x");
  if (!y_axis.empty()) {
    in.y_axis = resolve_axis(study.axes, y_axis, "--y");
  } else {
    for (const auto& a : study.axes) {
      if (a != in.x_axis) {
        in.y_axis = a;
        break;
      }
    }
  }
  if (in.y_axis == in.x_axis) throw std::runtime_error("--x and --y name the same axis " + in.x_axis);
  const auto add_value = [](std::vector<std::string>& values, const std::string& v) {
    if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
  };
  std::map<std::pair<std::string, std::string>, std::pair<StabilityCell, int>> cells;  // cell, its severity
  std::vector<std::pair<std::string, std::string>> order;
  for (const SettingSummary& s : study.settings) {
    const std::string x = value_of(s, in.x_axis);
    const std::string y = in.y_axis.empty() ? std::string() : value_of(s, in.y_axis);
    add_value(in.x_values, x);
    add_value(in.y_values, y);
    const auto key = std::make_pair(x, y);
    auto it = cells.find(key);
    if (it == cells.end()) {
      StabilityCell c{x, y, to_string(s.verdict), s.max_abs_delta_r, 1};
      cells.emplace(key, std::make_pair(c, severity(s.verdict)));
      order.push_back(key);
      continue;
    }
    StabilityCell& c = it->second.first;
    ++c.n_settings;
    if (std::isfinite(s.max_abs_delta_r) && !(c.max_abs_delta_r >= s.max_abs_delta_r)) c.max_abs_delta_r = s.max_abs_delta_r;
    if (severity(s.verdict) > it->second.second) {
      it->second.second = severity(s.verdict);
      c.verdict = to_string(s.verdict);
    }
  }
  for (const auto& key : order) in.cells.push_back(cells.at(key).first);
  return in;
}

ParetoChartInput pareto_input_from_csv(std::string_view csv_text, const std::string& source) {
  std::vector<CsvRecord> records;
  try {
    records = read_csv(csv_text, source);
  } catch (const CsvError& e) {
    throw std::invalid_argument(e.what());
  }
  if (records.empty()) throw std::invalid_argument(source + ": empty CSV (need a header label,cost_cpu_s,error)");
  const std::vector<std::string>& header = records.front().fields;
  const auto find = [&](const std::string& name, bool required) -> int {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    if (required) {
      throw std::invalid_argument(source + ": line 1: no column '" + name + "' (need label,cost_cpu_s,error[,group])");
    }
    return -1;
  };
  const int label = find("label", true), cost = find("cost_cpu_s", true), error = find("error", true),
            group = find("group", false);
  ParetoChartInput in;
  const std::string stem = std::filesystem::path(source).stem().string();
  in.stem = "pareto_" + file_stem_token(stem.empty() ? source : stem);
  in.title = "error vs cost: " + source;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto& rec = records[r].fields;
    const int line = records[r].line;
    const auto cell = [&](int col) -> std::string {
      if (col < 0) return {};
      if (static_cast<std::size_t>(col) >= rec.size()) {
        throw std::invalid_argument(source + ": line " + std::to_string(line) + ": only " + std::to_string(rec.size()) +
                                    " fields, column " + header[static_cast<std::size_t>(col)] + " missing");
      }
      return rec[static_cast<std::size_t>(col)];
    };
    ParetoPoint q;
    q.label = cell(label);
    try {
      q.cost_cpu_s = parse_number(cell(cost), line, "cost_cpu_s");
      q.error = parse_number(cell(error), line, "error");
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(source + ": " + e.what());
    }
    q.group = group >= 0 ? cell(group) : std::string("points");
    in.points.push_back(std::move(q));
  }
  if (in.points.empty()) throw std::invalid_argument(source + ": no data row after the header");
  const std::vector<bool> front = pareto_front(in.points);
  for (std::size_t i = 0; i < front.size(); ++i) in.points[i].pareto = front[i];
  return in;
}

}  // namespace sievebench::jobs
