#include "jobs/analysis/study.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string_view>

#include <nlohmann/json.hpp>

#include "db/result_store.h"
#include "db/sqlite.h"
#include "db/study_queries.h"
#include "db/sweep_store.h"
#include "fitting/benchmark_stats.h"
#include "fitting/curve.h"
#include "jobs/io/json_reader.h"
#include "solver/integrate/integrator.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

struct Series {
  std::vector<double> t, r;
};
using ClassSeries = std::map<int, Series>;  // by size class index

// Sample times are compared with a relative slack so that identical grids computed in different
// runs (i * output_interval_s) never lose an end point to rounding.
double time_slack(const std::vector<double>& t) {
  return 1e-9 * std::max(1.0, std::fabs(t.back()));
}

bool covers(const std::vector<double>& t, double x) {
  if (t.empty()) return false;
  const double eps = time_slack(t);
  return x >= t.front() - eps && x <= t.back() + eps;
}

std::optional<double> as_number(const std::string& text) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end) return std::nullopt;
  return v;
}

bool same_value(const std::string& setting_value, const std::string& wanted) {
  if (setting_value == wanted) return true;
  const auto a = as_number(setting_value), b = as_number(wanted);
  if (a && b) return *a == *b;
  // An unquoted word on the command line names a JSON string value (--reference /run/integrator=gear5).
  return setting_value.size() >= 2 && setting_value.front() == '"' && setting_value.back() == '"' &&
         json::parse(setting_value, nullptr, false) == json(wanted);
}

// Per class: the mean over the runs' curves on the first run's times inside the overlap of all runs.
ClassSeries seed_mean(const std::vector<const StudyRunData*>& runs) {
  std::map<int, std::vector<const StudyCurve*>> by_class;
  for (const StudyRunData* run : runs) {
    for (const StudyCurve& c : run->curves) {
      if (!c.t_s.empty() && c.t_s.size() == c.remaining_fraction.size()) by_class[c.size_class].push_back(&c);
    }
  }
  ClassSeries out;
  for (const auto& [k, curves] : by_class) {
    Series s;
    for (double t : curves.front()->t_s) {
      double sum = 0.0;
      bool inside = true;
      for (const StudyCurve* c : curves) {
        if (!covers(c->t_s, t)) {
          inside = false;
          break;
        }
        sum += interpolate_linear(c->t_s, c->remaining_fraction, t);
      }
      if (!inside) continue;
      s.t.push_back(t);
      s.r.push_back(sum / static_cast<double>(curves.size()));
    }
    if (!s.t.empty()) out[k] = std::move(s);
  }
  return out;
}

// max_{c,k} |a_c(t_k) - ref_c(t_k)| over the reference times t_k inside a's range; NaN without overlap.
double max_abs_difference(const ClassSeries& a, const ClassSeries& ref) {
  double worst = kStudyNaN;
  for (const auto& [k, rs] : ref) {
    const auto it = a.find(k);
    if (it == a.end()) continue;
    for (std::size_t i = 0; i < rs.t.size(); ++i) {
      if (!covers(it->second.t, rs.t[i])) continue;
      const double d = std::fabs(interpolate_linear(it->second.t, it->second.r, rs.t[i]) - rs.r[i]);
      worst = std::isnan(worst) ? d : std::max(worst, d);
    }
  }
  return worst;
}

// max_c |t_x(a_c) - t_x(ref_c)| / t_x(ref_c) over classes where both reach 1 - x.
double passage_time_error(const ClassSeries& a, const ClassSeries& ref, double x) {
  double worst = kStudyNaN;
  for (const auto& [k, rs] : ref) {
    const auto it = a.find(k);
    if (it == a.end()) continue;
    const double t_ref = fitting::observed_passage_time(rs.t, rs.r, x);
    const double t_a = fitting::observed_passage_time(it->second.t, it->second.r, x);
    if (!std::isfinite(t_ref) || !std::isfinite(t_a) || t_ref <= 0.0) continue;
    const double e = std::fabs(t_a - t_ref) / t_ref;
    worst = std::isnan(worst) ? e : std::max(worst, e);
  }
  return worst;
}

std::vector<AxisValue> resolve_reference(const std::vector<AxisValue>& wanted, const std::vector<std::string>& axes) {
  std::vector<AxisValue> out;
  for (const auto& [pointer, value] : wanted) {
    std::vector<std::string> hits;
    for (const std::string& a : axes) {
      const bool by_token = pointer.find('/') == std::string::npos && a.size() > pointer.size() &&
                            a.compare(a.size() - pointer.size(), pointer.size(), pointer) == 0 &&
                            a[a.size() - pointer.size() - 1] == '/';
      if (a == pointer || by_token) hits.push_back(a);
    }
    if (hits.size() != 1) {
      std::string known;
      for (const std::string& a : axes) known += (known.empty() ? "" : ", ") + a;
      throw std::invalid_argument("reference axis '" + pointer + "' " +
                                  (hits.empty() ? "is not an axis of the sweep" : "is ambiguous") +
                                  " (axes: " + (known.empty() ? "none" : known) + ")");
    }
    out.emplace_back(hits.front(), value);
  }
  return out;
}

bool matches(const std::vector<AxisValue>& setting, const std::vector<AxisValue>& wanted) {
  for (const auto& [pointer, value] : wanted) {
    const auto it = std::find_if(setting.begin(), setting.end(), [&](const AxisValue& a) { return a.first == pointer; });
    if (it == setting.end() || !same_value(it->second, value)) return false;
  }
  return true;
}

}  // namespace

std::string setting_text(const std::vector<AxisValue>& setting, const std::string& empty_text) {
  std::string out;
  for (const auto& [pointer, value] : setting) out += (out.empty() ? "" : ", ") + pointer + " = " + value;
  return out.empty() ? empty_text : out;
}

bool is_numerical_setting(const std::string& a) {
  const auto starts = [&](std::string_view p) { return a.compare(0, p.size(), p) == 0; };
  const auto ends = [&](std::string_view p) {
    return a.size() >= p.size() && a.compare(a.size() - p.size(), p.size(), p) == 0;
  };
  if (starts("/run/")) return true;
  if (starts("/material/")) return ends("/collision_time_s") || ends("/normal_stiffness_n_per_m");
  if (starts("/particles/classes/") && a.find("/shape/") != std::string::npos) {
    for (std::string_view key : {"/sphere_count", "/spheres_across", "/spheres_x", "/spheres_y", "/spheres_z"})
      if (ends(key)) return true;
  }
  return false;
}

std::string to_string(Verdict v) {
  switch (v) {
    case Verdict::reference: return "reference";
    case Verdict::ok: return "ok";
    case Verdict::wrong: return "wrong";
    case Verdict::unstable: return "unstable";
    case Verdict::failed: return "failed";
    case Verdict::no_data: return "no_data";
  }
  return "no_data";
}

double interpolate_linear(const std::vector<double>& t, const std::vector<double>& y, double x) {
  if (t.empty()) return kStudyNaN;
  if (x <= t.front()) return y.front();
  if (x >= t.back()) return y.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
  // t[i-1] <= x < t[i]: exact y[i-1] at the sample itself.
  const double f = (x - t[i - 1]) / (t[i] - t[i - 1]);
  return y[i - 1] + f * (y[i] - y[i - 1]);
}

Study analyse_study(std::string sweep_name, std::int64_t sweep_id, std::vector<std::string> axes,
                    const std::vector<StudyRunData>& runs, const StudyOptions& options) {
  if (!(options.tolerance_max_abs_delta_r >= 0.0)) {
    throw std::invalid_argument("tolerance_max_abs_delta_r must be >= 0");
  }
  Study study;
  study.sweep_name = std::move(sweep_name);
  study.sweep_id = sweep_id;
  study.axes = std::move(axes);
  study.options = options;

  std::vector<std::vector<const StudyRunData*>> members;
  for (const StudyRunData& r : runs) {
    auto it = std::find_if(study.settings.begin(), study.settings.end(),
                           [&](const SettingSummary& s) { return s.setting == r.setting; });
    if (it == study.settings.end()) {
      study.settings.push_back(SettingSummary{});
      study.settings.back().setting = r.setting;
      members.emplace_back();
      it = study.settings.end() - 1;
    }
    members[static_cast<std::size_t>(it - study.settings.begin())].push_back(&r);
  }

  std::vector<std::vector<const StudyRunData*>> done(study.settings.size());
  for (std::size_t i = 0; i < study.settings.size(); ++i) {
    SettingSummary& s = study.settings[i];
    std::vector<double> cpu, wall, steps, rate, dt, spheres;
    for (const StudyRunData* r : members[i]) {
      ++s.n_runs;
      if (r->state == "done") {
        ++s.n_done;
        done[i].push_back(r);
        cpu.push_back(r->cpu_time_s);
        wall.push_back(r->wall_time_s);
        steps.push_back(r->particle_steps);
        rate.push_back(r->particle_steps_per_s);
        dt.push_back(r->dt_s);
        spheres.push_back(r->sphere_steps);
      } else if (r->state == "failed") {
        if (r->failure_class == "unstable") {
          ++s.n_unstable;
        } else {
          ++s.n_failed;
        }
        if (s.failure_message.empty()) s.failure_message = r->failure_message;
      }
    }
    s.median_cpu_s = fitting::stats::median(cpu);
    s.median_wall_s = fitting::stats::median(wall);
    s.median_particle_steps = fitting::stats::median(steps);
    s.median_particle_steps_per_s = fitting::stats::median(rate);
    s.dt_s = fitting::stats::median(dt);
    s.median_sphere_steps = fitting::stats::median(spheres);
  }

  // Operating points: equal values of the physical axes.
  for (const std::string& a : study.axes)
    if (!is_numerical_setting(a)) study.physical_axes.push_back(a);
  if (study.physical_axes.size() == study.axes.size()) {
    std::string listed;
    for (const std::string& a : study.axes) listed += (listed.empty() ? "" : ", ") + a;
    throw std::invalid_argument(
        "sweep '" + study.sweep_name + "' is not a study: " +
        (study.axes.empty() ? std::string("it has no axes")
                            : "its axes (" + listed + ") are physical parameters, not numerical settings") +
        ". A study compares numerical settings of the same physics (time step /run/time_step/..., "
        "/run/integrator, /run/neighbor_skin_m, /material/<kind>/collision_time_s, clump sphere counts) "
        "against a reference; compare operating points with `rank` or `predict`");
  }
  std::vector<std::vector<std::size_t>> points;  // settings per operating point, sweep order
  for (std::size_t i = 0; i < study.settings.size(); ++i) {
    SettingSummary& s = study.settings[i];
    for (const auto& av : s.setting)
      if (!is_numerical_setting(av.first)) s.operating_point.push_back(av);
    auto it = std::find_if(points.begin(), points.end(), [&](const std::vector<std::size_t>& g) {
      return study.settings[g.front()].operating_point == s.operating_point;
    });
    if (it == points.end()) {
      points.emplace_back();
      it = points.end() - 1;
    }
    it->push_back(i);
  }

  std::vector<AxisValue> wanted;
  if (!options.reference.empty()) {
    wanted = resolve_reference(options.reference, study.axes);
    for (const auto& [pointer, value] : wanted) {
      if (!is_numerical_setting(pointer)) {
        throw std::invalid_argument("reference axis " + pointer +
                                    " is a physical parameter: the reference is chosen at every operating point; "
                                    "give values of numerical-setting axes only");
      }
    }
  }
  const auto eligible = [](const SettingSummary& s) { return s.n_done > 0 && s.n_unstable == 0; };
  const auto integrator_of = [](const SettingSummary& s) -> std::optional<std::size_t> {
    for (const auto& [p, v] : s.setting) {
      if (p != "/run/integrator") continue;
      const json j = json::parse(v, nullptr, false);
      if (!j.is_string()) return std::nullopt;
      if (const auto kind = solver::integrator_from_name(j.get<std::string>())) return static_cast<std::size_t>(*kind);
    }
    return std::nullopt;
  };
  const auto point_text = [](const std::vector<AxisValue>& p) {
    return p.empty() ? std::string() : " at " + setting_text(p, "(base scene)");
  };
  for (const std::vector<std::size_t>& group : points) {
    int ref = -1;
    const std::string at = point_text(study.settings[group.front()].operating_point);
    if (!wanted.empty()) {
      for (std::size_t i : group) {
        if (!matches(study.settings[i].setting, wanted)) continue;
        if (ref >= 0) {
          throw std::invalid_argument("reference " + setting_text(wanted, "(base scene)") + " matches several settings" + at +
                                      "; give a value for every numerical-setting axis");
        }
        ref = static_cast<int>(i);
      }
      if (ref < 0) throw std::invalid_argument("reference " + setting_text(wanted, "(base scene)") + " matches no setting of the sweep" + at);
      if (study.settings[static_cast<std::size_t>(ref)].n_done == 0) {
        throw std::invalid_argument("reference " + setting_text(wanted, "(base scene)") + " has no done run" + at);
      }
    } else {
      // 1. The most accurate scheme among the eligible settings (highest orders; a tie of two
      //    different schemes cannot be decided).
      std::optional<std::pair<int, int>> best_order;
      std::vector<std::size_t> best_schemes;
      for (std::size_t i : group) {
        if (!eligible(study.settings[i])) continue;
        const std::optional<std::size_t> k = integrator_of(study.settings[i]);
        if (!k) continue;
        const std::pair<int, int> o = solver::kIntegratorOrders[*k];
        if (!best_order || o > *best_order) {
          best_order = o;
          best_schemes = {*k};
        } else if (o == *best_order && std::find(best_schemes.begin(), best_schemes.end(), *k) == best_schemes.end()) {
          best_schemes.push_back(*k);
        }
      }
      if (best_schemes.size() > 1) {
        std::string names;
        for (std::size_t k : best_schemes) names += (names.empty() ? "" : " and ") + std::string(solver::kIntegratorNames[k]);
        throw std::invalid_argument("cannot tell the most accurate scheme" + at + ": " + names +
                                    " have the same order (contact " + std::to_string(best_order->first) +
                                    ", smooth " + std::to_string(best_order->second) +
                                    "); give the reference, e.g. --reference /run/integrator=" +
                                    std::string(solver::kIntegratorNames[best_schemes.front()]));
      }
      // 2.-3. Of that scheme: the finest time step, then the most sphere-steps (only when every
      // eligible setting has them), then the most particle-steps, then sweep order.
      bool by_spheres = true;
      for (std::size_t i : group)
        if (eligible(study.settings[i]) && !std::isfinite(study.settings[i].median_sphere_steps)) by_spheres = false;
      const auto finer = [&](const SettingSummary& a, const SettingSummary& b) {
        const bool fa = std::isfinite(a.dt_s), fb = std::isfinite(b.dt_s);
        if (fa != fb) return fa;
        if (fa && std::fabs(a.dt_s - b.dt_s) > 1e-9 * std::max(a.dt_s, b.dt_s)) return a.dt_s < b.dt_s;
        const auto key = [](double v) { return std::isfinite(v) ? v : -1.0; };
        if (by_spheres && key(a.median_sphere_steps) != key(b.median_sphere_steps))
          return key(a.median_sphere_steps) > key(b.median_sphere_steps);
        return key(a.median_particle_steps) > key(b.median_particle_steps);
      };
      for (std::size_t i : group) {
        const SettingSummary& s = study.settings[i];
        if (!eligible(s)) continue;
        if (!best_schemes.empty() && integrator_of(s) != best_schemes.front()) continue;
        if (ref < 0 || finer(s, study.settings[static_cast<std::size_t>(ref)])) ref = static_cast<int>(i);
      }
    }
    study.references.push_back(ref);
    for (std::size_t i : group) study.settings[i].reference = ref;
  }
  study.reference_index = study.references.empty() ? -1 : study.references.front();
  study.reference_rule = !wanted.empty() ? "given (--reference)"
                                         : "most accurate scheme (integrator order), then finest time step";

  std::vector<ClassSeries> means(study.settings.size());
  for (std::size_t i = 0; i < study.settings.size(); ++i) means[i] = seed_mean(done[i]);

  for (const int ref : study.references) {
    if (ref < 0) continue;
    const std::size_t r = static_cast<std::size_t>(ref);
    std::size_t with_curves = 0;
    double noise = 0.0;
    for (const StudyRunData* run : done[r]) {
      const ClassSeries one = seed_mean({run});
      if (one.empty()) continue;
      ++with_curves;
      const double d = max_abs_difference(one, means[r]);
      if (std::isfinite(d)) noise = std::max(noise, d);
    }
    if (with_curves >= 2) study.reference_noise = std::isnan(study.reference_noise) ? noise : std::max(study.reference_noise, noise);
  }
  if (study.reference_index >= 0) {
    study.options.reference = study.settings[static_cast<std::size_t>(study.reference_index)].setting;
  }
  for (std::size_t i = 0; i < study.settings.size(); ++i) {
    SettingSummary& s = study.settings[i];
    if (s.n_done == 0 || s.reference < 0) continue;
    const std::size_t r = static_cast<std::size_t>(s.reference);
    s.max_abs_delta_r = max_abs_difference(means[i], means[r]);
    s.t50_rel_err = passage_time_error(means[i], means[r], 0.5);
    s.t90_rel_err = passage_time_error(means[i], means[r], 0.9);
  }

  for (std::size_t i = 0; i < study.settings.size(); ++i) {
    SettingSummary& s = study.settings[i];
    if (static_cast<int>(i) == s.reference) {
      s.verdict = Verdict::reference;
    } else if (s.n_unstable > 0) {
      s.verdict = Verdict::unstable;
    } else if (s.n_done == 0 && s.n_failed > 0) {
      s.verdict = Verdict::failed;
    } else if (s.n_done == 0 || !std::isfinite(s.max_abs_delta_r)) {
      s.verdict = Verdict::no_data;
    } else if (s.max_abs_delta_r > options.tolerance_max_abs_delta_r) {
      s.verdict = Verdict::wrong;
    } else {
      s.verdict = Verdict::ok;
    }
  }

  const auto candidate = [](const SettingSummary& s) {
    return (s.verdict == Verdict::reference || s.verdict == Verdict::ok || s.verdict == Verdict::wrong) &&
           std::isfinite(s.median_cpu_s) && std::isfinite(s.max_abs_delta_r);
  };
  for (SettingSummary& p : study.settings) {
    if (!candidate(p)) continue;
    p.pareto = std::none_of(study.settings.begin(), study.settings.end(), [&](const SettingSummary& q) {
      return &q != &p && candidate(q) && q.operating_point == p.operating_point &&
             q.median_cpu_s <= p.median_cpu_s && q.max_abs_delta_r <= p.max_abs_delta_r &&
             (q.median_cpu_s < p.median_cpu_s || q.max_abs_delta_r < p.max_abs_delta_r);
    });
  }
  return study;
}

Study load_study(const std::string& db_path, const std::string& sweep_name_or_id, const StudyOptions& options) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
  std::optional<db::SweepRow> sweep = db::find_sweep(c, sweep_name_or_id);
  if (!sweep && !sweep_name_or_id.empty() && sweep_name_or_id.find_first_not_of("0123456789") == std::string::npos) {
    sweep = db::get_sweep(c, db::SweepId{std::stoll(sweep_name_or_id)});
  }
  if (!sweep) throw std::runtime_error("no sweep '" + sweep_name_or_id + "' in " + db_path);

  std::vector<std::string> axes;
  const json spec = json::parse(sweep->spec_json, nullptr, false);
  if (spec.is_object() && spec.contains("axes") && spec["axes"].is_array()) {
    for (const json& a : spec["axes"]) {
      if (a.is_object() && a.contains("path") && a["path"].is_string()) axes.push_back(a["path"].get<std::string>());
    }
  }

  const auto value_text = [](const json& v) { return v.is_number() ? number_text(v.get<double>()) : v.dump(); };
  std::vector<StudyRunData> runs;
  for (const db::StudyJobRow& row : db::list_study_jobs(c, sweep->id)) {
    StudyRunData r;
    r.job_id = row.id.value;
    r.seed = static_cast<std::uint64_t>(row.seed);
    r.state = std::string(db::to_string(row.state));
    const json job_axes = json::parse(row.axes_json, nullptr, false);
    if (job_axes.is_object()) {
      for (const std::string& a : axes) {
        if (job_axes.contains(a)) r.setting.emplace_back(a, value_text(job_axes[a]));
      }
      for (const auto& [k, v] : job_axes.items()) {
        if (std::find(axes.begin(), axes.end(), k) == axes.end()) {
          axes.push_back(k);
          r.setting.emplace_back(k, value_text(v));
        }
      }
    }
    if (row.state == db::JobState::failed) {
      r.failure_class = row.failure_class.value_or("");
      r.failure_message = row.last_error.value_or("");
    }
    r.cpu_time_s = row.cpu_time_s.value_or(kStudyNaN);
    r.wall_time_s = row.wall_time_s.value_or(kStudyNaN);
    r.particle_steps = row.particle_steps ? static_cast<double>(*row.particle_steps) : kStudyNaN;
    r.particle_steps_per_s = row.particle_steps_per_s.value_or(kStudyNaN);
    r.dt_s = row.dt_s.value_or(kStudyNaN);
    r.sphere_steps = row.sphere_steps ? static_cast<double>(*row.sphere_steps) : kStudyNaN;
    if (row.state == db::JobState::done && row.run_id) {
      for (const db::ResidualCurve& rc : db::load_residual_curves(c, *row.run_id)) {
        if (!(rc.initial_mass_kg > 0.0)) continue;
        StudyCurve sc;
        sc.size_class = rc.size_class;
        sc.class_name = rc.name;
        sc.t_s = rc.t_s;
        sc.remaining_fraction.reserve(rc.mass_kg.size());
        for (double m : rc.mass_kg) sc.remaining_fraction.push_back(m / rc.initial_mass_kg);
        r.curves.push_back(std::move(sc));
      }
    }
    runs.push_back(std::move(r));
  }
  return analyse_study(sweep->name, sweep->id.value, std::move(axes), runs, options);
}

}  // namespace sievebench::jobs
