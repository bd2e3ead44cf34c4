// `sievebench study SWEEP [--tolerance X] [--reference AXIS=VALUE ...] [--format] [--db]`: speed
// versus accuracy of every setting of a sweep against its reference setting (jobs/analysis/study.h has the
// formulas and the verdict rules). table: a header naming the reference, its seed noise and the
// tolerance, then one row per setting; csv: the rows only (the header goes to stderr); json: one
// object {sweep, sweep_id, axes, reference, reference_noise, tolerance_max_abs_delta_r, settings}.
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/table.h"
#include "jobs/analysis/study.h"

namespace sievebench::cli {
namespace {

// Numbers as numbers, JSON strings unquoted, anything else (objects) as its JSON text.
Cell axis_cell(const std::string& value_json) {
  const nlohmann::json v = nlohmann::json::parse(value_json, nullptr, false);
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return v.get<std::string>();
  return value_json;
}

Table study_table(const jobs::Study& s) {
  Table t;
  t.columns = s.axes;
  for (const char* c : {"n_runs", "n_done", "n_unstable", "n_failed", "dt_s", "median_cpu_s", "median_wall_s",
                        "median_particle_steps", "median_particle_steps_per_s", "median_sphere_steps",
                        "max_abs_delta_r", "t50_rel_err",
                        "t90_rel_err", "verdict", "pareto"}) {
    t.columns.emplace_back(c);
  }
  for (const jobs::SettingSummary& x : s.settings) {
    std::vector<Cell> row;
    for (const std::string& axis : s.axes) {
      Cell c;
      for (const auto& [p, v] : x.setting) {
        if (p == axis) c = axis_cell(v);
      }
      row.push_back(c);
    }
    for (int n : {x.n_runs, x.n_done, x.n_unstable, x.n_failed}) row.emplace_back(static_cast<std::int64_t>(n));
    for (double v : {x.dt_s, x.median_cpu_s, x.median_wall_s, x.median_particle_steps, x.median_particle_steps_per_s,
                     x.median_sphere_steps, x.max_abs_delta_r, x.t50_rel_err, x.t90_rel_err}) {
      row.push_back(number_cell(v));
    }
    row.emplace_back(jobs::to_string(x.verdict));
    row.emplace_back(std::string(x.pareto ? "yes" : "no"));
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string header_text(const jobs::Study& s) {
  std::string h = "study " + s.sweep_name + " (sweep " + std::to_string(s.sweep_id) + ")\n";
  if (!s.physical_axes.empty()) {
    std::string listed;
    for (const std::string& a : s.physical_axes) listed += (listed.empty() ? "" : ", ") + a;
    h += "operating points (physical axes, each compared with its own reference): " + listed + "\n";
  }
  h += "reference: ";
  if (s.reference_index < 0) {
    h += "none (no setting has a done run without an unstable one)";
  } else {
    std::string refs;
    for (int r : s.references) {
      if (r < 0) continue;
      std::vector<jobs::AxisValue> numerical;
      for (const auto& av : s.settings[static_cast<std::size_t>(r)].setting)
        if (jobs::is_numerical_setting(av.first)) numerical.push_back(av);
      const std::string t = jobs::setting_text(numerical, "(base scene)");
      if (refs.find(t) == std::string::npos) refs += (refs.empty() ? "" : "; ") + t;
    }
    h += refs + " (" + s.reference_rule + ")";
    h += "\nreference noise (max |R_seed - R_mean| over its seeds): ";
    h += std::isnan(s.reference_noise) ? std::string("n/a (fewer than 2 seeds)") : cell_text(s.reference_noise);
  }
  h += "\ntolerance: max_abs_delta_r <= " + cell_text(s.options.tolerance_max_abs_delta_r) + "\n";
  if (s.reference_noise > s.options.tolerance_max_abs_delta_r) {
    h += "note: the tolerance is below the reference's seed noise: ok/wrong partly reflect seed scatter "
         "(more replicates or more particles per class narrow it)\n";
  }
  return h;
}

nlohmann::json study_json(const jobs::Study& s, const Table& t) {
  nlohmann::json out;
  out["sweep"] = s.sweep_name;
  out["sweep_id"] = s.sweep_id;
  out["axes"] = s.axes;
  nlohmann::json ref = nullptr;
  if (s.reference_index >= 0) {
    ref = nlohmann::json::object();
    for (const auto& [p, v] : s.options.reference) ref[p] = nlohmann::json::parse(v, nullptr, false);
  }
  out["reference"] = ref;
  out["reference_rule"] = s.reference_rule;
  out["physical_axes"] = s.physical_axes;
  out["reference_noise"] = std::isnan(s.reference_noise) ? nlohmann::json(nullptr) : nlohmann::json(s.reference_noise);
  out["tolerance_max_abs_delta_r"] = s.options.tolerance_max_abs_delta_r;
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    nlohmann::json row = nlohmann::json::object();
    for (const auto& [p, v] : s.settings[i].setting) row[p] = nlohmann::json::parse(v, nullptr, false);
    for (std::size_t c = s.axes.size(); c < t.columns.size(); ++c) {
      std::visit(
          [&](const auto& v) {
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, std::monostate>) {
              row[t.columns[c]] = nullptr;
            } else {
              row[t.columns[c]] = v;
            }
          },
          t.rows[i][c]);
    }
    row["pareto"] = s.settings[i].pareto;
    row["failure_message"] = s.settings[i].failure_message;
    row["reference_setting"] = nullptr;
    if (s.settings[i].reference >= 0) {
      nlohmann::json r = nlohmann::json::object();
      for (const auto& [p, v] : s.settings[static_cast<std::size_t>(s.settings[i].reference)].setting)
        r[p] = nlohmann::json::parse(v, nullptr, false);
      row["reference_setting"] = std::move(r);
    }
    rows.push_back(std::move(row));
  }
  out["settings"] = std::move(rows);
  return out;
}

}  // namespace

Action setup_study(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep;
    std::vector<std::string> reference;
    jobs::StudyOptions study;
    Format format = Format::table;
  };
  auto o = std::make_shared<Options>();
  app.add_option("sweep", o->sweep, "sweep name or id")->required();
  app.add_option("--tolerance", o->study.tolerance_max_abs_delta_r,
                 "verdict threshold on max |Delta R(t)| against the reference (fraction of initial mass)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--reference", o->reference,
                 "reference setting, AXIS=VALUE per numerical-setting axis (JSON Pointer or its last token), applied "
                 "at every operating point; default: the most accurate scheme (integrator order) at its finest "
                 "time step, among settings with a done run and no unstable one")
      ->check([](const std::string& s) {
        const auto eq = s.find('=');
        return eq == std::string::npos || eq == 0 || eq + 1 == s.size() ? std::string("expected AXIS=VALUE, got '" + s + "'")
                                                                         : std::string();
      });
  add_format_option(app, o->format);
  add_db_option(app, o->db);
  return [o]() {
    for (const std::string& r : o->reference) {
      const auto eq = r.find('=');
      o->study.reference.emplace_back(r.substr(0, eq), r.substr(eq + 1));
    }
    const jobs::Study s = jobs::load_study(o->db, o->sweep, o->study);
    if (s.settings.empty()) throw std::runtime_error("sweep '" + s.sweep_name + "' has no jobs");
    const Table t = study_table(s);
    switch (o->format) {
      case Format::table:
        std::cout << header_text(s) << "\n";
        print_table(t, Format::table, std::cout);
        for (const jobs::SettingSummary& x : s.settings) {
          if (!x.failure_message.empty()) {
            std::cout << jobs::to_string(x.verdict) << " " << jobs::setting_text(x.setting, "(base scene)") << ": " << x.failure_message << "\n";
          }
        }
        break;
      case Format::csv:
        std::cerr << header_text(s);
        print_table(t, Format::csv, std::cout);
        break;
      case Format::json: std::cout << study_json(s, t).dump(2) << "\n"; break;
    }
    return kExitOk;
  };
}

}  // namespace sievebench::cli
