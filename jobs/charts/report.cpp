#include "jobs/charts/report.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_listing.h"
#include "db/job_queue.h"
#include "db/report_queries.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "fitting/model_registry.h"
#include "jobs/analysis/ranking.h"
#include "jobs/analysis/study.h"
#include "jobs/charts/chart_cd.h"
#include "jobs/charts/chart_output.h"
#include "jobs/charts/chart_residual.h"
#include "jobs/charts/chart_study.h"
#include "jobs/io/clock.h"
#include "jobs/charts/palette.h"
#include "jobs/io/atomic_file.h"

namespace sievebench::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string esc(std::string_view t) { return html_escape(t); }

std::string iso_time(double unix_s) { return unix_s > 0 ? iso_utc(unix_s) : std::string("-"); }

std::string pretty_json(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  return j.is_discarded() ? text : j.dump(2);
}

std::string last_token(const std::string& pointer) { return pointer.substr(pointer.rfind('/') + 1); }

// The page under construction: body HTML, table of contents, charts rendered into DIR/charts.
struct Page {
  std::ostringstream body;
  std::vector<std::pair<std::string, std::string>> toc;  // anchor id, text (level-2 sections)
  std::vector<std::string> notes;
  fs::path chart_dir;
  const GnuplotLocation* gnuplot = nullptr;
  int n_charts = 0, seq = 0;

  void note(const std::string& n) {
    notes.push_back(n);
    body << "<p class=\"note\">" << esc(n) << "</p>\n";
  }

  // Renders the chart into chart_dir/<sweep_dir>/ and puts it inline as a figure (or says why it is
  // missing). The stem stays the chart's own: its gnuplot commands read <stem>.csv (Chart::plot), so
  // the charts of several sweeps are kept apart by directory, not by renaming.
  void figure(const Chart& chart, const std::string& sweep_dir, const std::string& caption) {
    const int id = ++seq;
    const std::string file = sweep_dir + "/" + chart.stem;
    body << "<figure id=\"fig-" << id << "\">\n";
    try {
      const ChartFiles f = write_chart(chart, chart_dir / sweep_dir, *gnuplot);
      if (f.rendered) {
        std::ifstream in(f.svg, std::ios::binary);
        std::stringstream s;
        s << in.rdbuf();
        body << inline_svg(s.str(), "c" + std::to_string(id) + "-") << "\n";
        ++n_charts;
      } else {
        body << "<p class=\"note\">chart not rendered: " << esc(f.message) << "</p>\n";
        notes.push_back("chart " + file + " not rendered: " + f.message);
      }
    } catch (const std::exception& e) {
      body << "<p class=\"note\">chart not rendered: " << esc(e.what()) << "</p>\n";
      notes.push_back("chart " + file + " failed: " + e.what());
    }
    body << "<figcaption>" << esc(caption) << " <span class=\"file\">(data and gnuplot script: charts/"
         << esc(file) << ".csv, .gp)</span>";
    for (const auto& n : chart.notes) body << "<br><span class=\"file\">note: " << esc(n) << "</span>";
    body << "</figcaption>\n</figure>\n";
  }

  void section(const std::string& id, const std::string& title, int level = 2) {
    if (level == 2) toc.emplace_back(id, title);
    body << "<h" << level << " id=\"" << esc(id) << "\">" << esc(title) << "</h" << level << ">\n";
  }
};

void table(Page& pg, const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
           const std::vector<bool>& raw_html = {}) {
  pg.body << "<table>\n<tr>";
  for (const auto& h : header) pg.body << "<th>" << esc(h) << "</th>";
  pg.body << "</tr>\n";
  for (const auto& r : rows) {
    pg.body << "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) {
      pg.body << "<td>" << (i < raw_html.size() && raw_html[i] ? r[i] : esc(r[i])) << "</td>";
    }
    pg.body << "</tr>\n";
  }
  pg.body << "</table>\n";
}

std::string num(double v) { return std::isfinite(v) ? display_number(v) : std::string("-"); }

std::string axes_text(const std::string& axes_json) {
  const json a = json::parse(axes_json, nullptr, false);
  if (!a.is_object()) return axes_json;
  std::vector<AxisValue> s;
  for (const auto& [k, v] : a.items()) s.emplace_back(k, v.dump());
  return s.empty() ? std::string("-") : setting_label(s);
}

// Parameter of `model` (undersize fits, else the lowest class scope) against one axis: every run's
// value as a point, the mean per axis value as a line. Categorical axes by index.
Chart trend_chart(const std::string& sweep, const std::string& axis, const std::string& model, const std::string& param,
                  const std::vector<std::pair<std::string, double>>& points, int scope) {
  Chart c;
  c.kind = "trend";
  c.stem = "trend_" + file_stem_token(param) + "_" + file_stem_token(last_token(axis));
  c.title = "parameter trend: sweep " + sweep + ", " + model + " " + param + " (" +
            (scope < 0 ? std::string("whole undersize") : "class " + std::to_string(scope)) + ") against " +
            last_token(axis);
  bool numeric = true;
  std::vector<std::string> values;
  for (const auto& [v, y] : points) {
    const json j = json::parse(v, nullptr, false);
    numeric = numeric && j.is_number();
    if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
  }
  if (numeric) {
    std::sort(values.begin(), values.end(), [](const std::string& a, const std::string& b) {
      return json::parse(a).get<double>() < json::parse(b).get<double>();
    });
  }
  const auto x_of = [&](const std::string& v) {
    return numeric ? json::parse(v).get<double>()
                   : static_cast<double>(std::find(values.begin(), values.end(), v) - values.begin());
  };
  c.data.columns = {"series", "value", "x", param};
  for (const auto& [v, y] : points) c.data.add_row({"run", display_value(v), csv_number(x_of(v)), csv_number(y)});
  for (const auto& v : values) {
    double sum = 0;
    int n = 0;
    for (const auto& [w, y] : points) {
      if (w == v && std::isfinite(y)) sum += y, ++n;
    }
    if (n) c.data.add_row({"mean", display_value(v), csv_number(x_of(v)), csv_number(sum / n)});
  }
  c.width_px = 760, c.height_px = 480;
  const SeriesStyle st = model_style(model);
  std::ostringstream p;
  p << title_commands(c.title, c.width_px) << "set xlabel " << gnuplot_string(axis_label(axis)) << "\n"
    << "set ylabel " << gnuplot_string(param) << "\nset grid\nset key top left box opaque\n";
  if (!numeric) {
    p << "set xrange [-0.5:" << csv_number(values.size() - 0.5) << "]\nset xtics (";
    for (std::size_t i = 0; i < values.size(); ++i) p << (i ? ", " : "") << gnuplot_string(display_value(values[i])) << " " << i;
    p << ")\n";
  } else {
    p << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
  }
  p << "plot " << gnuplot_string(c.stem + ".csv") << " using 'x':(strcol('series') eq 'run' ? column("
    << gnuplot_string(param) << ") : NaN) with points pt 7 ps 0.8 lc rgb '" << kDataColor
    << "' title 'runs (fit per run)', \\\n     '' using 'x':(strcol('series') eq 'mean' ? column(" << gnuplot_string(param)
    << ") : NaN) with linespoints lw 2 " << style_options(st) << " title 'mean per value'\n";
  c.plot = p.str();
  return c;
}

void sweep_section(Page& pg, const ReportOptions& o, db::Connection& c, const db::SweepRow& sw) {
  const std::string sid = "sweep-" + std::to_string(sw.id.value);
  const std::string prefix = "s" + std::to_string(sw.id.value);  // this sweep's charts: DIR/charts/s<id>/
  const std::string ref = std::to_string(sw.id.value);  // analysis functions take the name or the id
  pg.section(sid, "Sweep " + sw.name + " (id " + ref + ")");
  const json spec = json::parse(sw.spec_json, nullptr, false);
  std::vector<std::string> axes;
  if (spec.is_object() && spec.contains("axes") && spec["axes"].is_array()) {
    for (const auto& a : spec["axes"]) {
      if (a.is_object() && a.contains("path") && a["path"].is_string()) axes.push_back(a["path"].get<std::string>());
    }
  }
  pg.body << "<p>created " << esc(iso_time(sw.created_at)) << "; spec sha256 <code>" << esc(sw.spec_sha)
          << "</code>; swept axes: " << esc(axes.empty() ? std::string("none") : [&] {
               std::string s;
               for (const auto& a : axes) s += (s.empty() ? "" : ", ") + a;
               return s;
             }()) << "</p>\n";
  if (spec.is_object() && spec.contains("base")) {
    pg.body << "<details><summary>base scene (JSON)</summary><pre>" << esc(spec["base"].dump(2)) << "</pre></details>\n";
  }
  pg.body << "<details><summary>sweep spec (JSON)</summary><pre>" << esc(pretty_json(sw.spec_json)) << "</pre></details>\n";

  // ---- status and failures
  pg.section(sid + "-status", "Status and failures", 3);
  const db::StateCounts counts = db::counts_by_state(c, sw.id);
  table(pg, {"queued", "running", "done", "failed", "cancelled", "total"},
        {{std::to_string(counts.queued), std::to_string(counts.running), std::to_string(counts.done),
          std::to_string(counts.failed), std::to_string(counts.cancelled), std::to_string(counts.total())}});
  const std::vector<db::FailedJob> failed = db::list_failed(c, sw.id);
  if (failed.empty()) {
    pg.body << "<p>No failed job.</p>\n";
  } else {
    std::vector<std::vector<std::string>> rows;
    for (const auto& f : failed) {
      rows.push_back({std::to_string(f.id.value), axes_text(f.axes_json), f.failure_class.value_or("-"),
                      std::to_string(f.attempt) + "/" + std::to_string(f.max_attempts), f.last_error.value_or("-"),
                      f.case_key});
    }
    table(pg, {"job", "setting", "failure class", "attempt", "reason", "case key"}, rows);
  }

  // ---- benchmark and rankings
  pg.section(sid + "-models", "Model benchmark", 3);
  std::string best;
  try {
    BenchmarkOptions bo;
    bo.breakdown = false;
    const BenchmarkReport br = benchmark_database(o.db_path, ref, bo);
    const Benchmark& b = br.overall;
    if (b.models.empty()) {
      pg.note("benchmark: nothing ranked: " + b.verdict);
    } else {
      pg.body << "<p>" << esc(b.verdict) << " (score " << esc(b.score) << ", " << b.n_points << " points, " << b.n_blocks
              << " blocks, Friedman p = " << esc(num(b.friedman_p)) << ")</p>\n";
      std::vector<std::vector<std::string>> rows;
      for (const auto& m : b.models) {
        rows.push_back({m.model, num(m.mean_rank), num(m.mean_rank_lo) + " - " + num(m.mean_rank_hi), num(m.win_rate),
                        num(m.cross_seed_error), num(m.in_sample_rmse), std::to_string(m.n_blocks),
                        std::to_string(m.n_failures), std::to_string(m.group)});
      }
      table(pg, {"model", "mean rank", "95 % interval", "win rate", "cross-seed error [R]", "in-sample RMSE [R]",
                 "blocks", "failures", "group"},
            rows);
      pg.figure(cd_chart(sw.name, b), prefix, "critical-difference diagram of the benchmark");
    }
  } catch (const std::exception& e) {
    pg.note(std::string("benchmark not available: ") + e.what());
  }
  Ranking ranking;
  try {
    RankingOptions ro;
    ranking = rank_database(o.db_path, ref, ro);
    best = best_model(ranking.models);
    for (const ParameterRanking& by : ranking.by_parameter) {
      // One heatmap per axis, each in a directory of its own (the stem names the sweep only).
      pg.figure(ranking_chart(sw.name, by, ranking.n_runs, ranking.n_comparisons),
                prefix + "/" + file_stem_token(last_token(by.parameter)),
                "mean AICc rank of each model per value of " + by.parameter);
    }
    if (ranking.n_comparisons == 0) pg.note("no stored fits to rank (run `sievebench fit`)");
  } catch (const std::exception& e) {
    pg.note(std::string("ranking not available: ") + e.what());
  }

  // ---- parameter trends of the best model
  pg.section(sid + "-trends", "Parameter trends", 3);
  if (best.empty()) {
    pg.note("no best model: no parameter trends");
  } else {
    pg.body << "<p>Best model by mean AICc rank: <b>" << esc(best) << "</b>.</p>\n";
    std::map<std::int64_t, std::string> run_axes;
    for (const auto& rp : db::list_run_points(c, sw.id)) run_axes[rp.run.value] = rp.axes_json;
    db::FitFilter ff;
    ff.sweep = sw.id;
    ff.model = best;
    const std::vector<db::FitRecord> fits = db::list_fits(c, ff);
    int scope = 1 << 30;
    for (const auto& f : fits) {
      if (f.scope == db::kScopeAllUndersize) scope = db::kScopeAllUndersize;
      else if (scope != db::kScopeAllUndersize) scope = std::min(scope, f.scope);
    }
    const fitting::ModelInfo* info = nullptr;
    try {
      info = &fitting::find_model(best);
    } catch (const std::invalid_argument&) {
    }
    for (const std::string& axis : axes) {
      if (!info) break;
      for (const std::string& param : info->param_names) {
        std::vector<std::pair<std::string, double>> pts;
        for (const auto& f : fits) {
          if (f.scope != scope) continue;
          const auto params = stored_params(*info, f.params_json);
          const json a = json::parse(run_axes[f.run_id.value], nullptr, false);
          if (!params || !a.is_object() || !a.contains(axis)) continue;
          const auto at = std::find(info->param_names.begin(), info->param_names.end(), param) - info->param_names.begin();
          pts.emplace_back(a[axis].dump(), (*params)[static_cast<std::size_t>(at)]);
        }
        if (pts.empty()) continue;
        pg.figure(trend_chart(sw.name, axis, best, param, pts, scope), prefix,
                  best + " " + param + " against " + axis + ": one point per run, line = mean per value");
      }
    }
  }

  // ---- study
  pg.section(sid + "-study", "Speed versus accuracy study", 3);
  try {
    const Study study = load_study(o.db_path, ref, StudyOptions{});
    if (study.settings.empty()) {
      pg.note("no settings to compare");
    } else {
      pg.figure(pareto_chart(pareto_input(study)), prefix, "error against cost per setting, Pareto front");
      pg.figure(stability_chart(stability_input(study)), prefix, "verdict per setting");
    }
  } catch (const std::exception& e) {
    pg.note(std::string("not shown as a study: ") + e.what());
  }

  // ---- jobs and runs
  pg.section(sid + "-runs", "Jobs, runs and residual charts", 3);
  db::JobListFilter jf;
  jf.sweep = sw.id;
  const std::vector<db::JobListRow> jobs = db::list_jobs(c, jf);
  std::vector<std::vector<std::string>> rows;
  std::vector<const db::JobListRow*> charted;
  std::set<std::string> hashes;
  for (const auto& j : jobs) {
    const bool chart = j.run_id && static_cast<int>(charted.size()) < o.max_runs;
    if (chart) charted.push_back(&j);
    std::string hash = "-";
    if (const auto d = db::job_detail(c, j.id); d && d->run) {
      hash = d->run->git_hash;
      hashes.insert(hash);
    }
    const std::string id = std::to_string(j.id.value);
    rows.push_back({chart ? "<a href=\"#run-" + id + "\">" + id + "</a>" : id, esc(axes_text(j.axes_json)),
                    esc(std::to_string(j.seed)), esc(std::string(db::to_string(j.state))),
                    esc(j.stop_reason.value_or("-")), esc(j.n_fits ? std::to_string(j.n_fits) : "-"), esc(hash),
                    "<code>" + esc(j.case_key) + "</code>"});
  }
  table(pg, {"job", "setting", "seed", "state", "stop", "fits", "git hash of the run", "case key"}, rows,
        {true, true, true, true, true, true, true, true});
  if (jobs.size() > charted.size()) {
    pg.note(std::to_string(jobs.size() - charted.size()) + " jobs have no residual chart here (no run yet, or beyond --max-runs " +
            std::to_string(o.max_runs) + ")");
  }
  for (const db::JobListRow* j : charted) {
    const std::string id = std::to_string(j->id.value);
    pg.body << "<section id=\"run-" << id << "\">\n";
    pg.section("run-" + id + "-h", "Job " + id + ": " + axes_text(j->axes_json) + ", seed " + std::to_string(j->seed), 4);
    try {
      pg.figure(residual_chart(load_residual_input(o.db_path, j->id.value)), prefix,
                "remaining mass fraction per curve with every stored fit");
    } catch (const std::exception& e) {
      pg.note("job " + id + ": " + e.what());
    }
    pg.body << "<p><a href=\"#" << esc(sid + "-runs") << "\">back to the job table</a></p>\n</section>\n";
  }
  if (!hashes.empty()) {
    std::string h;
    for (const auto& x : hashes) h += (h.empty() ? "" : ", ") + x;
    pg.body << "<p>Runs were computed by git revision(s): <code>" << esc(h) << "</code>.</p>\n";
  }
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0;font-size:0.9em}td,th{border:1px solid #ccc;padding:2px 6px;"
    "text-align:left;vertical-align:top}th{background:#f0f0f0}pre{background:#f7f7f7;padding:0.5em;overflow:auto;"
    "max-height:30em}figure{margin:1em 0}figure svg{max-width:100%;height:auto;display:block}"
    "figcaption{font-size:0.9em;color:#444}.note{color:#8a4b00}.file{color:#777;font-size:0.85em}"
    "code{font-size:0.85em;word-break:break-all}";

}  // namespace

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string inline_svg(std::string_view svg, std::string_view prefix) {
  const std::size_t start = svg.find("<svg");
  if (start == std::string_view::npos) throw std::invalid_argument("inline_svg: no <svg element");
  std::string s(svg.substr(start));
  // Prefix ids and local references; gnuplot quotes attribute values with ' or ". A '>' in text
  // content (gnuplot leaves it as is: valid XML) becomes &gt;, so that text from a user (a class
  // named "x<img src=y>") never reads as the end of a tag. Comments and CDATA are copied whole.
  std::string out;
  out.reserve(s.size() + 1024);
  bool in_tag = false;
  char quote = 0;  // the quote of the attribute value being read, inside a tag
  std::map<std::string, int> id_count;
  for (std::size_t i = 0; i < s.size();) {
    if (!in_tag) {
      bool copied = false;
      for (const auto& [open, close] : {std::pair<std::string_view, std::string_view>{"<!--", "-->"},
                                        std::pair<std::string_view, std::string_view>{"<![CDATA[", "]]>"}}) {
        if (s.compare(i, open.size(), open) == 0) {
          const std::size_t e = s.find(close, i + open.size());
          const std::size_t end = e == std::string::npos ? s.size() : e + close.size();
          out.append(s, i, end - i);
          i = end;
          copied = true;
          break;
        }
      }
      if (copied) continue;
      if (s[i] == '<') in_tag = true;
      if (s[i] == '>') {
        out += "&gt;";
        ++i;
        continue;
      }
    } else if (quote) {
      if (s[i] == quote) quote = 0;
    } else if (s[i] == '\'' || s[i] == '"') {
      quote = s[i];
    } else if (s[i] == '>') {
      in_tag = false;
    }
    bool done = false;
    for (const std::string_view pat : {" id='", " id=\"", "href='#", "href=\"#", "url(#"}) {
      // In tags only, outside attribute values but for url(#..): text stays as written.
      if (in_tag && (!quote || pat[0] == 'u') && s.compare(i, pat.size(), pat) == 0) {
        out.append(pat);
        out.append(prefix);
        i += pat.size();
        if (pat[1] == 'i') {
          // gnuplot writes some ids twice (the plot groups again for an opaque key): a repeat gets
          // "-2", "-3", ... so that ids stay unique on the page (references keep the first).
          const std::size_t e = s.find(pat.back(), i);
          if (e != std::string::npos) {
            const std::string id = s.substr(i, e - i);
            const int n = ++id_count[id];
            out.append(id);
            if (n > 1) out.append("-" + std::to_string(n));
            i = e;
          }
        }
        // The pattern's own opening quote starts an attribute value ("url(#" is inside one already).
        if (!quote) quote = pat.find('\'') != std::string_view::npos ? '\''
                                      : pat.find('"') != std::string_view::npos ? '"'
                                                                                 : 0;
        done = true;
        break;
      }
    }
    if (!done) out += s[i++];
  }
  return out;
}

ReportResult write_report(const ReportOptions& o) {
  if (!fs::exists(o.db_path)) throw std::runtime_error("no database at " + o.db_path);
  db::Connection c = db::Connection::open(o.db_path, db::OpenMode::read_only);
  std::vector<db::SweepRow> sweeps;
  if (o.sweep.empty()) {
    sweeps = db::list_sweeps(c);
  } else {
    std::optional<db::SweepRow> s = db::find_sweep(c, o.sweep);
    if (!s && !o.sweep.empty() && o.sweep.find_first_not_of("0123456789") == std::string::npos && o.sweep.size() < 18) {
      s = db::get_sweep(c, db::SweepId{std::stoll(o.sweep)});
    }
    if (!s) throw std::runtime_error("no sweep '" + o.sweep + "' in " + o.db_path);
    sweeps.push_back(*s);
  }
  std::error_code ec;
  fs::create_directories(o.out_dir / "charts", ec);
  if (ec) throw std::runtime_error("cannot create " + (o.out_dir / "charts").string() + ": " + ec.message());
  Page pg;
  pg.chart_dir = o.out_dir / "charts";
  pg.gnuplot = &o.gnuplot;
  if (!o.gnuplot.path) pg.note("gnuplot not found (" + o.gnuplot.looked_at + "): the page has no charts");
  if (sweeps.empty()) pg.note("the database holds no sweep");
  for (const auto& sw : sweeps) sweep_section(pg, o, c, sw);

  std::ostringstream html;
  const std::string title = "sievebench report: " + (o.sweep.empty() ? fs::path(o.db_path).filename().string() : "sweep " + sweeps.front().name);
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       // No network: nothing may be loaded from anywhere (the page is self-contained).
       << "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; "
          "img-src data:\">\n"
       << "<title>" << esc(title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n"
       << "<h1>" << esc(title) << "</h1>\n"
       << "<p>Database <code>" << esc(o.db_path) << "</code>; written " << esc(iso_time(static_cast<double>(std::time(nullptr))))
       << " by sievebench " << esc(o.version) << " (git " << esc(o.git_hash) << ").</p>\n"
       << "<nav><h2>Contents</h2><ul>\n";
  for (const auto& [id, text] : pg.toc) html << "<li><a href=\"#" << esc(id) << "\">" << esc(text) << "</a></li>\n";
  html << "<li><a href=\"#provenance\">Provenance</a></li>\n</ul></nav>\n"
       << pg.body.str()
       << "<h2 id=\"provenance\">Provenance</h2>\n<p>Report by sievebench " << esc(o.version) << ", git <code>"
       << esc(o.git_hash) << "</code>. Each job row above names the git revision of its run and its case key "
       << "(the identity of its scene). Chart data and gnuplot scripts: <code>charts/</code> beside this page.</p>\n"
       << "</body>\n</html>\n";
  ReportResult r;
  r.page = o.out_dir / "report.html";
  write_file_atomic(r.page, html.str());
  r.n_charts = pg.n_charts;
  r.notes = pg.notes;
  return r;
}

}  // namespace sievebench::jobs
