#include "jobs/charts/chart_response.h"
#include "jobs/charts/palette.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sievebench::jobs {
namespace {

// Series filter on the long table: column `col` where strcol("series") is `series`, NaN elsewhere.
std::string where(const std::string& series, const std::string& col) {
  return "(strcol(" + gnuplot_string("series") + ") eq " + gnuplot_string(series) + " ? column(" + gnuplot_string(col) +
         ") : NaN)";
}

std::string where_scope(const std::string& scope, const std::string& series, const std::string& col) {
  return "(strcol(" + gnuplot_string("scope") + ") eq " + gnuplot_string(scope) + " && strcol(" +
         gnuplot_string("series") + ") eq " + gnuplot_string(series) + " ? column(" + gnuplot_string(col) + ") : NaN)";
}

std::vector<double> centre_point(const std::vector<PredictionAxis>& axes) {
  std::vector<double> x;
  for (const PredictionAxis& a : axes) x.push_back(design_value({a.range.min, a.range.max, a.range.log, false}, 0.5));
  return x;
}

std::vector<double> line_through(const PredictionAxis& a, int n) {
  std::vector<double> v;
  for (int k = 0; k < n; ++k) {
    v.push_back(design_value({a.range.min, a.range.max, a.range.log, false}, static_cast<double>(k) / (n - 1)));
  }
  return v;
}

const ParameterEstimate* find_estimate(const std::vector<ParameterEstimate>& est, const std::string& name) {
  for (const auto& e : est) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

}  // namespace

Chart response_chart(const PredictionData& data, const ResponseModel& model, const std::string& param,
                     const std::string& scope, const std::string& x_axis, const std::string& y_axis) {
  const std::size_t xi = axis_index(data.axes, x_axis);
  const bool map = !y_axis.empty();
  const std::size_t y_index = map ? axis_index(data.axes, y_axis) : xi;
  if (map && y_index == xi) throw std::invalid_argument("--x and --y name the same axis");
  const std::vector<double> centre = centre_point(data.axes);
  const std::vector<ParameterEstimate> probe = model.parameters(scope, centre);
  if (probe.empty()) {
    throw std::invalid_argument("no surface for scope '" + scope + "' (scopes: the passing class names and undersize)");
  }
  if (!find_estimate(probe, param)) {
    std::string names;
    for (const auto& e : probe) names += (names.empty() ? "" : ", ") + e.name;
    throw std::invalid_argument("model " + data.model + " has no parameter '" + param + "' (parameters: " + names + ")");
  }
  Chart c;
  c.kind = "response";
  c.stem = "response_" + file_stem_token(data.sweep_name) + "_" + file_stem_token(param) + (map ? "_map" : "");
  c.title = "response surface: sweep " + data.sweep_name + ", model " + data.model + ", " + param + " (" + scope + ")";
  c.data.columns = {"series", "x", "y", "mean", "sd", "lower", "upper"};
  for (std::size_t a = 0; a < data.axes.size(); ++a) {
    if (a == xi || (map && a == y_index)) continue;
    c.notes.push_back(data.axes[a].path + " held at the centre of its range, " + number_text(centre[a]));
  }
  const bool others = data.axes.size() > (map ? 2u : 1u);
  // Design rows after the surrogate rows: drawn on top.
  std::vector<std::vector<std::string>> design_rows;
  for (const DesignPoint& p : model.design_points()) {
    for (const auto& [s, est] : p.parameters) {
      if (s != scope) continue;
      const ParameterEstimate* e = find_estimate(est, param);
      design_rows.push_back({"design", csv_number(p.x[xi]), map ? csv_number(p.x[y_index]) : "", csv_number(e->mean),
                             csv_number(std::isfinite(e->sd) ? e->sd : 0.0), "", ""});
    }
  }
  std::ostringstream g;
  const std::string xlabel = gnuplot_string(axis_label(data.axes[xi].path));
  g << title_commands(c.title, c.width_px)
    << "set xlabel " << xlabel << "\n"
    << "set grid\n";
  if (data.axes[xi].range.log) g << "set logscale x\n";
  if (!map) {
    for (double v : line_through(data.axes[xi], kResponseLinePoints)) {
      std::vector<double> x = centre;
      x[xi] = v;
      const ParameterEstimate* e = find_estimate(model.parameters(scope, x), param);
      c.data.add_row({"surrogate", csv_number(v), "", csv_number(e->mean), csv_number(e->sd),
                      csv_number(e->mean - 2.0 * e->sd), csv_number(e->mean + 2.0 * e->sd)});
    }
    if (others) c.notes.push_back("design points at other values of the remaining axes are shown too");
    g << "set ylabel " << gnuplot_string(param) << "\n"
      << "set key top left box opaque\n"
      << "plot " << data_file(c) << " using " << gnuplot_string("x") << ":" << where("surrogate", "lower") << ":"
      << where("surrogate", "upper") << " with filledcurves fc rgb '#9ecae1' fs transparent solid 0.5 title "
      << gnuplot_string("surrogate mean ± 2σ") << ", \\\n"
      << "     '' using " << gnuplot_string("x") << ":" << where("surrogate", "mean")
      << " with lines lw 2 lc rgb '" << series_style(0).color << "' title " << gnuplot_string("surrogate mean") << ", \\\n"
      << "     '' using " << gnuplot_string("x") << ":" << where("design", "mean") << ":" << where("design", "sd")
      << " with yerrorbars pt 7 ps 0.9 lc rgb '#000000' title " << gnuplot_string("design points: seed mean ± sd")
      << "\n";
  } else {
    const std::vector<double> xs = line_through(data.axes[xi], kResponseGridPoints);
    const std::vector<double> ys = line_through(data.axes[y_index], kResponseGridPoints);
    for (double yv : ys) {
      for (double xv : xs) {
        std::vector<double> x = centre;
        x[xi] = xv, x[y_index] = yv;
        const ParameterEstimate* e = find_estimate(model.parameters(scope, x), param);
        c.data.add_row({"surrogate", csv_number(xv), csv_number(yv), csv_number(e->mean), csv_number(e->sd),
                        csv_number(e->mean - 2.0 * e->sd), csv_number(e->mean + 2.0 * e->sd)});
      }
    }
    c.width_px = 900, c.height_px = 720;
    if (data.axes[y_index].range.log) g << "set logscale y\n";
    g << "set ylabel " << gnuplot_string(axis_label(data.axes[y_index].path)) << "\n"
      << "set cblabel " << gnuplot_string(param + " (surrogate mean)") << "\n"
      << viridis_palette() << "\n"
      << "set key outside bottom center box opaque\n"
      // Square markers on the grid (regular in the scaled axes, so also on log axes; `with image` needs
      // a grid regular in the data values).
      << "plot " << data_file(c) << " using " << gnuplot_string("x") << ":" << gnuplot_string("y") << ":"
      << where("surrogate", "mean") << " with points pt 5 ps 2.6 palette notitle, \\\n"
      << "     '' using " << gnuplot_string("x") << ":" << where("design", "y")
      << " with points pt 7 ps 1.2 lc rgb '" << series_style(3).color << "' title " << gnuplot_string("design points") << "\n";
  }
  for (auto& row : design_rows) c.data.add_row(std::move(row));
  c.plot = g.str();
  return c;
}

Chart predict_chart(const PredictionData& data, const Prediction& p) {
  Chart c;
  c.kind = "predict";
  c.stem = "predict_" + file_stem_token(data.sweep_name);
  std::string at;
  std::vector<double> x;
  for (const auto& [pointer, v] : p.at) {
    at += (at.empty() ? "" : ", ") + pointer.substr(pointer.rfind('/') + 1) + "=" + number_text(v);
    x.push_back(v);
    c.stem += '_';
    c.stem += file_stem_token(number_text(v));
  }
  c.title = "predicted residual curves: sweep " + data.sweep_name + ", model " + p.model + " at " + at +
            (p.extrapolation ? " (EXTRAPOLATION)" : "") + "\nband: 95 % for one new DEM run; surrogate " +
            to_string(p.surrogate.kind);
  if (p.extrapolation) c.notes.push_back("the point lies outside the convex hull of the design (extrapolation)");
  c.data.columns = {"scope", "series", "seed", "t_s", "remaining_fraction", "lower", "upper"};
  bool dem = false;
  for (const PredictedCurve& pc : p.curves) {
    for (std::size_t i = 0; i < pc.t_s.size(); ++i) {
      c.data.add_row({pc.label, "prediction", "", csv_number(pc.t_s[i]), csv_number(pc.remaining_fraction[i]),
                      csv_number(pc.lower[i]), csv_number(pc.upper[i])});
    }
    for (const PredictionRun& r : data.runs) {
      if (r.x != x) continue;
      for (const ScopeCurve& sc : r.curves) {
        if (sc.scope != pc.scope) continue;
        dem = true;
        for (std::size_t i = 0; i < sc.t_s.size(); ++i) {
          c.data.add_row({pc.label, "dem", std::to_string(r.seed), csv_number(sc.t_s[i]),
                          csv_number(sc.remaining_fraction[i]), "", ""});
        }
      }
    }
  }
  if (!dem) c.notes.push_back("no DEM run at this point: prediction only");
  const std::size_t n = std::max<std::size_t>(p.curves.size(), 1);
  const std::size_t cols = std::min<std::size_t>(n, 2), rows = (n + cols - 1) / cols;
  c.width_px = static_cast<int>(720 * cols);
  c.height_px = static_cast<int>(520 * rows + 80);
  std::ostringstream g;
  g << "set multiplot layout " << rows << "," << cols << " title " << gnuplot_string(c.title) << " font ',12'\n";
  for (const PredictedCurve& pc : p.curves) {
    g << "set title " << gnuplot_string(pc.label) << "\n"
      << "set xlabel \"time since vibration start t [s]\"\n"
      << "set ylabel \"remaining mass fraction R [-]\"\n"
      << "set xrange [0:*]\n"
      << "set yrange [0:1.05]\n"
      << "set grid\n"
      << "set key top right box opaque\n"
      << "plot " << data_file(c) << " using " << gnuplot_string("t_s") << ":" << where_scope(pc.label, "prediction", "lower")
      << ":" << where_scope(pc.label, "prediction", "upper")
      << " with filledcurves fc rgb '#9ecae1' fs transparent solid 0.5 title " << gnuplot_string("95 % band") << ", \\\n"
      << "     '' using " << gnuplot_string("t_s") << ":" << where_scope(pc.label, "prediction", "remaining_fraction")
      << " with lines lw 2 lc rgb '" << series_style(0).color << "' title " << gnuplot_string("predicted R(t)");
    if (dem) {
      g << ", \\\n     '' using " << gnuplot_string("t_s") << ":" << where_scope(pc.label, "dem", "remaining_fraction")
        << " with points pt 7 ps 0.4 lc rgb '#000000' title " << gnuplot_string("DEM runs");
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  c.plot = g.str();
  return c;
}

}  // namespace sievebench::jobs
