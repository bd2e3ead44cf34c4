// `sievebench show JOB`: the job, its attempt history, its run summary and the seed-to-seed spread of
// the fitted parameters at its operating point (jobs::point_parameter_spread).
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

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
    Table attempts{{"attempt", "outcome", "worker", "started_at", "ended_at", "reason", "exit_code", "signal", "message"}, {}};
    for (const db::AttemptRow& a : d->attempts) {
      attempts.rows.push_back({static_cast<std::int64_t>(a.n), std::string(db::to_string(a.outcome)), a.worker_id,
                               a.started_at, a.ended_at ? Cell(*a.ended_at) : Cell(),
                               a.failure_class ? Cell(*a.failure_class) : Cell(),
                               a.exit_code ? Cell(static_cast<std::int64_t>(*a.exit_code)) : Cell(),
                               a.signal ? Cell(static_cast<std::int64_t>(*a.signal)) : Cell(),
                               a.message ? Cell(*a.message) : Cell()});
    }
    if (o->format == Format::csv) {
      print_table(attempts, Format::csv, std::cout);
      return kExitOk;
    }
    for (const auto& [key, value] : j.items()) {
      if (key == "attempts" || key == "run" || key == "parameter_spread") continue;
      std::cout << key << ": " << (value.is_string() ? value.get<std::string>() : value.dump()) << "\n";
    }
    std::cout << "\nattempts:\n";
    print_table(attempts, Format::table, std::cout);
    nlohmann::json run = j["run"];
    const nlohmann::json resolution = run.is_object() && run.contains("resolution") ? run["resolution"] : nlohmann::json();
    if (run.is_object()) run.erase("resolution");
    std::cout << "\nrun: " << (d->run ? run.dump() : "none") << "\n";
    if (resolution.is_object()) {
      // The automatic resolution (jobs/analysis/auto_resolution.h): the chosen setting and why.
      std::cout << "resolution: auto (" << resolution.value("source", "?") << ") setting "
                << resolution.value("setting", nlohmann::json::object()).dump() << "\n  "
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
