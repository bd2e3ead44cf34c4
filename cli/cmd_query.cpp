// `sievebench query`: jobs with their swept parameters and run results; filters --sweep, --state,
// --where PARAM=VALUE (PARAM: an axis JSON Pointer such as /motion/frequency_hz, or its last
// token frequency_hz). `--sql "..."` runs one user statement on a read-only connection instead:
// its rows are written as they are read (the table format sizes its columns on the first
// kSqlTableBufferRows rows), at most --max-rows of them, within --timeout-s of wall time.
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {
namespace {

struct Where {
  std::string param;
  nlohmann::json value;
};

Where parse_where(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw CLI::ValidationError("--where", "expected PARAM=VALUE, got '" + text + "'");
  Where w{text.substr(0, eq), {}};
  const std::string v = text.substr(eq + 1);
  try {
    w.value = nlohmann::json::parse(v);
  } catch (const nlohmann::json::exception&) {
    w.value = v;
  }
  return w;
}

bool param_matches(const std::string& pointer, const std::string& param) {
  if (pointer == param) return true;
  return param.find('/') == std::string::npos && pointer.size() > param.size() &&
         pointer.compare(pointer.size() - param.size(), param.size(), param) == 0 &&
         pointer[pointer.size() - param.size() - 1] == '/';
}

bool value_matches(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::fabs(x - y) <= 1e-12 * std::max(std::fabs(x), std::fabs(y));  // text round-trip noise only
  }
  return a == b;
}

Cell json_cell(const nlohmann::json& v) {
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return {};
  return v.dump();
}

constexpr std::size_t kSqlTableBufferRows = 1000;

template <class T>
Cell opt(const std::optional<T>& v) {
  return v ? Cell(*v) : Cell();
}

}  // namespace

Action setup_query(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep, state, sql;
    std::vector<std::string> where;
    std::size_t max_rows = 100000;
    double timeout_s = 60.0;
    Format format = Format::table;
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_option("--sweep", o->sweep, "sweep name or id");
  app.add_option("--state", o->state, "job state")
      ->check(CLI::IsMember({"queued", "running", "done", "failed", "cancelled"}));
  app.add_option("--where", o->where, "PARAM=VALUE on a swept parameter (repeatable; all must hold)");
  auto* sql = app.add_option("--sql", o->sql,
                             "run one read-only SQL statement instead (views: v_runs, v_run_axes, v_residuals, "
                             "v_fits, v_fit_params, v_failures)");
  app.add_option("--max-rows", o->max_rows, "row limit of --sql")->capture_default_str();
  app.add_option("--timeout-s", o->timeout_s, "wall-time limit of --sql in seconds (exceeding it is an error)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_format_option(app, o->format);
  sql->excludes("--sweep")->excludes("--state")->excludes("--where");
  return [o]() {
    jobs::Service s = jobs::Service::open(o->db, jobs::DbAccess::read_only);
    if (!o->sql.empty()) {
      std::unique_ptr<TableWriter> writer;
      std::vector<Cell> cells;
      const bool truncated = s.query(
          o->sql, o->max_rows, o->timeout_s,
          [&](const std::vector<std::string>& columns) {
            writer = std::make_unique<TableWriter>(columns, o->format, std::cout, kSqlTableBufferRows);
          },
          [&](const std::vector<db::Value>& row) {
            cells.clear();
            for (const db::Value& v : row) std::visit([&cells](const auto& x) { cells.push_back(Cell(x)); }, v);
            writer->row(cells);
          });
      writer->finish();
      if (truncated) std::cerr << "query: output truncated at " << o->max_rows << " rows\n";
      return kExitOk;
    }
    std::vector<Where> where;
    for (const auto& w : o->where) where.push_back(parse_where(w));
    db::JobListFilter f;
    if (!o->sweep.empty()) f.sweep = s.resolve_sweep(o->sweep).id;
    if (!o->state.empty()) f.state = db::parse_job_state(o->state);
    const auto rows = s.jobs(f);
    std::vector<nlohmann::json> axes;
    std::set<std::string> axis_names;
    for (const auto& r : rows) {
      axes.push_back(nlohmann::json::parse(r.axes_json));
      for (const auto& [k, v] : axes.back().items()) axis_names.insert(k);
    }
    for (const Where& w : where) {
      bool known = false;
      for (const auto& n : axis_names) known = known || param_matches(n, w.param);
      if (!known && !rows.empty()) throw std::runtime_error("--where: '" + w.param + "' is not a swept parameter");
    }
    Table t{{"job", "sweep", "state", "seed"}, {}};
    for (const auto& n : axis_names) t.columns.push_back(n);
    for (const char* c : {"attempt", "reason", "stop_reason", "wall_time_s", "n_particles", "n_steps", "final_t_s",
                          "final_remaining_fraction", "n_fits"}) {
      t.columns.push_back(c);
    }
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      bool keep = true;
      for (const Where& w : where) {
        bool hit = false;
        for (const auto& [k, v] : axes[i].items()) hit = hit || (param_matches(k, w.param) && value_matches(v, w.value));
        keep = keep && hit;
      }
      if (!keep) continue;
      std::vector<Cell> cells{r.id.value, r.sweep_name, std::string(db::to_string(r.state)), r.seed};
      for (const auto& n : axis_names) cells.push_back(axes[i].contains(n) ? json_cell(axes[i][n]) : Cell());
      cells.push_back(static_cast<std::int64_t>(r.attempt));
      cells.push_back(opt(r.failure_class));
      cells.push_back(opt(r.stop_reason));
      cells.push_back(opt(r.wall_time_s));
      cells.push_back(opt(r.n_particles));
      cells.push_back(opt(r.n_steps));
      cells.push_back(opt(r.final_t_s));
      cells.push_back(opt(r.final_remaining_fraction));
      cells.push_back(r.n_fits);
      t.rows.push_back(std::move(cells));
    }
    print_table(t, o->format, std::cout);
    return kExitOk;
  };
}

}  // namespace sievebench::cli
