#include "jobs/charts/chart_cd.h"
#include "jobs/charts/palette.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sievebench::jobs {

Chart cd_chart(const std::string& sweep_name, const Benchmark& b) {
  if (b.models.empty()) throw std::invalid_argument("cd chart: the benchmark ranked no model");
  Chart c;
  c.kind = "cd";
  c.stem = "cd_" + file_stem_token(sweep_name);
  std::ostringstream title;
  title << "critical-difference diagram: sweep " << sweep_name << " (" << b.n_points << " points, " << b.n_blocks
        << " blocks, score " << b.score << ")\nbars: 95 % bootstrap interval of the mean rank\nthick lines: not "
        << "distinguishable (Holm-corrected Wilcoxon, alpha = 0.05)";
  if (b.too_few_points) title << " - too few points to conclude";
  c.title = title.str();
  c.data.columns = {"series", "model", "group", "mean_rank", "mean_rank_lo", "mean_rank_hi",
                    "y",      "x",     "dx",    "y_bar",     "y_cd",         "label"};
  const int k = static_cast<int>(b.models.size());
  // Model rows top (y = k, best) to bottom (y = 1).
  for (int i = 0; i < k; ++i) {
    const ModelBenchmark& m = b.models[static_cast<std::size_t>(i)];
    c.data.add_row({"model", m.model, std::to_string(m.group), csv_number(m.mean_rank), csv_number(m.mean_rank_lo),
                    csv_number(m.mean_rank_hi), std::to_string(k - i), "", "", "", "", m.model});
  }
  int bars = 0;
  for (std::size_t g = 0; g < b.groups.size(); ++g) {
    if (b.groups[g].models.size() < 2) continue;
    double lo = INFINITY, hi = -INFINITY;
    for (const ModelBenchmark& m : b.models) {
      if (m.group != static_cast<int>(g)) continue;
      lo = std::min(lo, m.mean_rank);
      hi = std::max(hi, m.mean_rank);
    }
    ++bars;
    const std::string p = std::isfinite(b.groups[g].p) ? ", p = " + csv_number(std::round(b.groups[g].p * 1e3) / 1e3) : "";
    c.data.add_row({"group", "", std::to_string(g), "", "", "", "", csv_number(lo), csv_number(hi - lo),
                    csv_number(0.6 - 0.45 * bars), "", "group " + std::to_string(g) + p});
  }
  if (std::isfinite(b.nemenyi_cd)) {
    c.data.add_row({"cd", "", "", "", "", "", "", "1", csv_number(b.nemenyi_cd), "", std::to_string(k + 1),
                    "Nemenyi CD = " + csv_number(std::round(b.nemenyi_cd * 1e3) / 1e3)});
  }
  c.width_px = 900;
  c.height_px = std::max(420, 160 + 40 * k + 30 * bars);
  const std::size_t label_col = c.data.column("label") + 1;
  std::ostringstream p;
  p << title_commands(c.title, c.width_px, ",11")
    << "set xlabel \"mean rank (1 = best)\"\n"
    << "set xrange [0.5:" << csv_number(k + 0.5) << "]\n"
    << "set yrange [" << csv_number(0.4 - 0.45 * (bars + 1)) << ":" << csv_number(k + 1.6) << "]\n"
    << "set xtics 1\n"
    << "unset ytics\n"
    << "set grid xtics lc rgb '#dddddd'\n"
    << "unset key\n"
    << "plot " << gnuplot_string(c.stem + ".csv")
    << " using 'mean_rank':'y':'mean_rank_lo':'mean_rank_hi' with xerrorbars pt 7 ps 1.3 lc rgb '" << series_style(0).color << "' notitle, \\\n"
    << "     '' using 'mean_rank':'y':" << label_col << " with labels offset char 0,0.9 font ',10' notitle, \\\n"
    << "     '' using 'x':'y_bar':'dx':(0) with vectors nohead lw 7 lc rgb '#000000' notitle, \\\n"
    << "     '' using 'x':'y_bar':" << label_col << " with labels offset char 0,-0.8 left font ',9' notitle, \\\n"
    << "     '' using 'x':'y_cd':'dx':(0) with vectors heads size screen 0.008,90 lw 2 lc rgb '" << kToleranceColor << "' notitle, \\\n"
    << "     '' using 'x':'y_cd':" << label_col << " with labels offset char 0,0.8 left font ',9' tc rgb '" << kToleranceColor << "' notitle\n";
  c.plot = p.str();
  if (b.too_few_points) c.notes.push_back(b.verdict);
  return c;
}

}  // namespace sievebench::jobs
