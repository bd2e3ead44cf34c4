// `sievebench show JOB`: the job, its attempt history, its run summary and the seed-to-seed spread of
// the fitted parameters at its operating point (jobs::point_parameter_spread). table: sections job,
// attempts, run, parameter_spread with ISO 8601 UTC times; csv: the attempts (Unix seconds); json:
// everything (Unix seconds).
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/table.h"
#include "jobs/analysis/ranking.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {
namespace {

template <class T>
nlohmann::json opt_json(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json detail_json(const db::JobDetail& d) {
  const db::JobRow& j = d.job;
  nlohmann::json out = {{"job", j.id.value},
                        {"sweep", j.sweep_name},
                        {"sweep_id", j.sweep_id.value},
                        {"state", std::string(db::to_string(j.state))},
                        {"case_key", j.case_key},
                        {"seed", j.seed},
                        {"axes", nlohmann::json::parse(j.axes_json)},
                        {"priority", j.priority},
                        {"attempt", j.attempt},
                        {"max_attempts", j.max_attempts},
                        {"time_limit_s", opt_json(j.time_limit_s)},
                        {"leased_by", opt_json(j.leased_by)},
                        {"leased_until", opt_json(j.leased_until)},
                        {"progress", opt_json(j.progress)},
                        {"failure_class", opt_json(j.failure_class)},
                        {"last_error", opt_json(j.last_error)},
                        {"created_at", j.created_at},
                        {"finished_at", opt_json(j.finished_at)}};
  nlohmann::json attempts = nlohmann::json::array();
  for (const db::AttemptRow& a : d.attempts) {
    attempts.push_back({{"n", a.n},
                        {"outcome", std::string(db::to_string(a.outcome))},
                        {"backend", a.backend},
                        {"worker_id", a.worker_id},
                        {"pid", opt_json(a.pid)},
                        {"started_at", a.started_at},
                        {"ended_at", opt_json(a.ended_at)},
                        {"failure_class", opt_json(a.failure_class)},
                        {"message", opt_json(a.message)},
                        {"exit_code", opt_json(a.exit_code)},
                        {"signal", opt_json(a.signal)}});
  }
  out["attempts"] = attempts;
  if (d.run) {
    out["run"] = {{"run_id", d.run->id.value},      {"attempt", d.run->attempt},
                  {"stop_reason", d.run->stop_reason}, {"git_hash", d.run->git_hash},
                  {"wall_time_s", d.run->wall_time_s}, {"n_steps", d.run->n_steps},
                  {"n_fits", d.run->n_fits}};
    if (!d.run->resolution_json.empty()) out["run"]["resolution"] = nlohmann::json::parse(d.run->resolution_json);
  } else {
    out["run"] = nullptr;
  }
  return out;
}

}  // namespace

Action setup_show(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db";
    std::int64_t job = 0;
    Format format = Format::table;
  };
  auto o = std::make_shared<Options>();
  app.add_option("JOB", o->job, "job id")->required()->check(CLI::PositiveNumber);
  add_db_option(app, o->db);
  add_format_option(app, o->format);
  return [o]() {
    jobs::Service s = jobs::Service::open(o->db, jobs::DbAccess::read_only);
    const auto d = s.job(db::JobId{o->job});
    if (!d) throw std::runtime_error("no job " + std::to_string(o->job) + " in " + o->db);
    nlohmann::json j = detail_json(*d);
    const std::vector<jobs::PointParameterSpread> spread = jobs::point_parameter_spread(o->db, db::JobId{o->job});
    const auto jnum = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json js = nlohmann::json::array();
    Table spread_table{{"scope", "model", "parameter", "seeds", "this_run", "mean", "seed_sd", "median_wald_se"}, {}};
    for (const auto& p : spread) {
      js.push_back({{"scope", p.scope}, {"model", p.model}, {"parameter", p.parameter}, {"seeds", p.n_seeds},
                    {"this_run", jnum(p.this_run)}, {"mean", jnum(p.mean)}, {"seed_sd", jnum(p.seed_sd)},
                    {"median_wald_se", jnum(p.median_wald_se)}});
      const auto g4 = rounded_cell;
      spread_table.rows.push_back({static_cast<std::int64_t>(p.scope), p.model, p.parameter,
                                   static_cast<std::int64_t>(p.n_seeds), g4(p.this_run), g4(p.mean), g4(p.seed_sd),
                                   g4(p.median_wald_se)});
    }
    j["parameter_spread"] = js;
    if (o->format == Format::json) {
      std::cout << j.dump(2) << "\n";
      return kExitOk;
    }
    const auto when = [](std::optional<double> t) { return t ? Cell(iso_utc(*t)) : Cell(); };
    Table attempts{{"attempt", "outcome", "worker", "started_at", "ended_at", "reason", "exit_code", "signal", "message"}, {}};
    for (const db::AttemptRow& a : d->attempts) {
      attempts.rows.push_back({static_cast<std::int64_t>(a.n), std::string(db::to_string(a.outcome)), a.worker_id,
                               o->format == Format::csv ? Cell(a.started_at) : when(a.started_at),
                               o->format == Format::csv ? (a.ended_at ? Cell(*a.ended_at) : Cell()) : when(a.ended_at),
                               a.failure_class ? Cell(*a.failure_class) : Cell(),
                               a.exit_code ? Cell(static_cast<std::int64_t>(*a.exit_code)) : Cell(),
                               a.signal ? Cell(static_cast<std::int64_t>(*a.signal)) : Cell(),
                               a.message ? Cell(*a.message) : Cell()});
    }
    if (o->format == Format::csv) {
      print_table(attempts, Format::csv, std::cout);
      return kExitOk;
    }
    // Sections for people: times in ISO 8601 UTC, numbers to 4 significant digits.
    const db::JobRow& jr = d->job;
    const auto field = [](const std::string& key, const std::string& value) {
      std::cout << "  " << key << ": " << display_text(value) << "\n";
    };
    const auto opt_text = [](const auto& v) -> std::string {
      if (!v) return "-";
      if constexpr (std::is_same_v<std::decay_t<decltype(*v)>, std::string>) return *v;
      else return people_number(static_cast<double>(*v));
    };
    std::cout << "job " << jr.id.value << "\n";
    field("sweep", jr.sweep_name + " (id " + std::to_string(jr.sweep_id.value) + ")");
    field("state", std::string(db::to_string(jr.state)));
    field("case_key", jr.case_key);
    field("seed", std::to_string(jr.seed));
    field("axes", j["axes"].dump());
    field("priority", std::to_string(jr.priority));
    field("attempt", std::to_string(jr.attempt) + " of " + std::to_string(jr.max_attempts));
    field("time_limit_s", opt_text(jr.time_limit_s));
    if (jr.leased_by) field("leased_by", *jr.leased_by + " until " + iso_utc(jr.leased_until.value_or(NAN)));
    if (jr.progress) field("progress", people_number(100.0 * *jr.progress) + " %");
    if (jr.failure_class) field("failure_class", *jr.failure_class);
    if (jr.last_error) field("last_error", *jr.last_error);
    field("created_at", iso_utc(jr.created_at));
    field("finished_at", jr.finished_at ? iso_utc(*jr.finished_at) : "-");
    std::cout << "  scene: sievebench scene --job " << jr.id.value << " --db " << display_text(o->db) << "\n";
    std::cout << "\nattempts:\n";
    print_table(attempts, Format::table, std::cout);
    std::cout << "\nrun:";
    if (!d->run) {
      std::cout << " none\n";
    } else {
      const db::RunSummary& r = *d->run;
      std::cout << "\n";
      field("run_id", std::to_string(r.id.value));
      field("attempt", std::to_string(r.attempt));
      field("stop_reason", r.stop_reason);
      field("git_hash", r.git_hash);
      field("wall_time_s", people_number(r.wall_time_s));
      field("n_steps", std::to_string(r.n_steps));
      field("n_fits", std::to_string(r.n_fits));
    }
    nlohmann::json run = j["run"];
    const nlohmann::json resolution = run.is_object() && run.contains("resolution") ? run["resolution"] : nlohmann::json();
    if (resolution.is_object()) {
      // The automatic resolution (jobs/analysis/auto_resolution.h): the chosen setting and why.
      std::cout << "  resolution: auto (" << resolution.value("source", "?") << ") setting "
                << resolution.value("setting", nlohmann::json::object()).dump() << "\n    "
                << resolution.value("reason", "") << "\n";
    }
    if (!spread_table.rows.empty()) {
      std::cout << "\nparameter_spread (usable fits of every seed at this operating point; seed_sd >> median_wald_se "
                   "means the Wald SE understates the real uncertainty):\n";
      print_table(spread_table, Format::table, std::cout);
    }
    return kExitOk;
  };
}

}  // namespace sievebench::cli
