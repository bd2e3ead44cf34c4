#include "jobs/analysis/auto_resolution.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "jobs/io/canonical.h"
#include "jobs/io/json_reader.h"
#include "jobs/io/problem.h"
#include "jobs/documents/scene_json.h"

namespace sievebench::jobs {

namespace {

constexpr double kMaxStepFraction = 0.25;  // pilot never goes beyond dt = t_c,min / 4
constexpr double kDefaultPilotTimeS = 0.5;

std::string value_text(double v) { return number_text(v); }

const SettingSummary* find_setting(const Study& s, const std::vector<AxisValue>& setting) {
  for (const SettingSummary& x : s.settings)
    if (x.setting == setting) return &x;
  return nullptr;
}

// Replaces the value of `pointer` in `setting` (appends it if absent).
std::vector<AxisValue> with(std::vector<AxisValue> setting, const std::string& pointer, const std::string& value) {
  for (AxisValue& a : setting)
    if (a.first == pointer) {
      a.second = value;
      return setting;
    }
  setting.emplace_back(pointer, value);
  return setting;
}

// Every pilot setting lists the same pointers (analyse_study groups by equal lists): the knobs that
// apply to the scene, at their reference values.
std::vector<AxisValue> reference_setting(const solver::Scene& scene) {
  const nlohmann::json doc = scene_to_json(scene);
  std::vector<AxisValue> s;
  auto add = [&](const std::string& p) {
    const nlohmann::json::json_pointer ptr(p);
    if (!doc.contains(ptr)) return;
    const nlohmann::json& v = doc.at(ptr);
    s.emplace_back(p, v.is_number() ? number_text(v.get<double>()) : v.dump());
  };
  add("/run/time_step/fraction_of_contact_time");
  add("/run/time_step/dt_s");
  for (const char* kind : {"particle_particle", "particle_wall"}) {
    add(std::string("/material/") + kind + "/normal_stiffness_n_per_m");
    add(std::string("/material/") + kind + "/collision_time_s");
  }
  for (size_t k = 0; k < scene.particles.classes.size(); ++k) {
    const std::string base = "/particles/classes/" + std::to_string(k) + "/shape/";
    for (const char* key : {"sphere_count", "spheres_across", "spheres_x", "spheres_y", "spheres_z"}) add(base + key);
  }
  return s;
}

double number_of(const std::vector<AxisValue>& s, const std::string& pointer) {
  for (const AxisValue& a : s)
    if (a.first == pointer) return nlohmann::json::parse(a.second).get<double>();
  return kStudyNaN;
}

bool has(const std::vector<AxisValue>& s, const std::string& pointer) {
  return std::any_of(s.begin(), s.end(), [&](const AxisValue& a) { return a.first == pointer; });
}

StudyRunData to_study_run(const solver::RunResult& r, const std::vector<AxisValue>& setting, std::uint64_t seed,
                          std::int64_t id) {
  StudyRunData d;
  d.job_id = id;
  d.seed = seed;
  d.setting = setting;
  d.cpu_time_s = r.diagnostics.cpu_time_s;
  d.wall_time_s = r.diagnostics.wall_time_s;
  d.particle_steps = static_cast<double>(r.diagnostics.particle_steps);
  d.particle_steps_per_s = r.diagnostics.particle_steps_per_s;
  d.dt_s = r.diagnostics.dt_s;
  if (r.stop_reason == solver::StopReason::unstable) {
    d.state = "failed";
    d.failure_class = "unstable";
    d.failure_message = r.instability ? r.instability->cause : "unstable";
    return d;
  }
  d.state = "done";
  for (size_t c = 0; c < r.classes.size(); ++c) {
    StudyCurve curve;
    curve.size_class = static_cast<int>(c);
    curve.class_name = r.classes[c].name;
    const double m0 = r.classes[c].initial_mass_kg;
    if (!(m0 > 0.0)) continue;
    for (const solver::ResidualSample& s : r.samples) {
      curve.t_s.push_back(s.t_s);
      curve.remaining_fraction.push_back(s.mass_kg[c] / m0);
    }
    d.curves.push_back(std::move(curve));
  }
  return d;
}

void fill_from(ResolutionChoice& ch, const Study& st, const std::vector<AxisValue>& chosen) {
  ch.tried = st.settings;
  ch.reference_noise = st.reference_noise;
  if (st.reference_index >= 0) {
    const SettingSummary& ref = st.settings[static_cast<size_t>(st.reference_index)];
    ch.reference_cpu_s = ref.median_cpu_s;
    ch.reference_particle_steps = ref.median_particle_steps;
  }
  if (const SettingSummary* s = find_setting(st, chosen)) {
    ch.expected_max_abs_delta_r = s->max_abs_delta_r;
    ch.chosen_cpu_s = s->median_cpu_s;
    ch.chosen_particle_steps = s->median_particle_steps;
  }
}

// The values of `setting` that differ from the reference.
std::vector<AxisValue> changed(const std::vector<AxisValue>& setting, const std::vector<AxisValue>& reference) {
  std::vector<AxisValue> out;
  for (const AxisValue& a : setting)
    if (std::find(reference.begin(), reference.end(), a) == reference.end()) out.push_back(a);
  return out;
}

}  // namespace

solver::Scene apply_setting(const solver::Scene& scene, const std::vector<AxisValue>& setting) {
  nlohmann::json doc = scene_to_json(scene);
  std::vector<Problem> problems;
  for (const AxisValue& a : setting) {
    nlohmann::json::json_pointer ptr;
    try {
      ptr = nlohmann::json::json_pointer(a.first);
    } catch (const std::exception&) {
      problems.push_back({a.first, "not a JSON Pointer", {}});
      continue;
    }
    if (ptr.empty() || !doc.contains(ptr.parent_pointer())) {
      problems.push_back({a.first, "does not exist in the scene document", {}});
      continue;
    }
    try {
      doc[ptr] = nlohmann::json::parse(a.second);
    } catch (const std::exception& e) {
      problems.push_back({a.first, std::string("value is not JSON: ") + e.what(), {}});
    }
  }
  if (!problems.empty()) throw ProblemsError(std::move(problems));
  if (doc.contains("run")) doc["run"].erase("resolution");
  return parse_scene(doc);
}

std::vector<std::vector<AxisValue>> pilot_candidates(const solver::Scene& scene, const std::vector<AxisValue>& current,
                                                     int stage, double min_contact_time_s) {
  std::vector<std::vector<AxisValue>> out;
  if (stage == 0) {
    const std::string pf = "/run/time_step/fraction_of_contact_time", pd = "/run/time_step/dt_s";
    if (has(current, pf)) {
      const double f = number_of(current, pf);
      for (double m : {2.0, 4.0})
        if (f * m <= kMaxStepFraction * (1 + 1e-12)) out.push_back(with(current, pf, value_text(f * m)));
    } else if (has(current, pd) && min_contact_time_s > 0.0) {
      const double dt = number_of(current, pd);
      for (double m : {2.0, 4.0})
        if (dt * m <= kMaxStepFraction * min_contact_time_s * (1 + 1e-12))
          out.push_back(with(current, pd, value_text(dt * m)));
    }
  } else if (stage == 1) {
    std::vector<AxisValue> soft = current;
    bool any = false;
    for (const char* kind : {"particle_particle", "particle_wall"}) {
      const std::string pk = std::string("/material/") + kind + "/normal_stiffness_n_per_m";
      const std::string pt = std::string("/material/") + kind + "/collision_time_s";
      if (has(soft, pk)) {
        soft = with(soft, pk, value_text(number_of(soft, pk) / 4.0));
        any = true;
      } else if (has(soft, pt)) {
        soft = with(soft, pt, value_text(number_of(soft, pt) * 2.0));
        any = true;
      }
    }
    if (any) out.push_back(soft);
  } else if (stage == 2) {
    std::vector<AxisValue> coarse = current;
    bool any = false;
    for (size_t k = 0; k < scene.particles.classes.size(); ++k) {
      const std::string base = "/particles/classes/" + std::to_string(k) + "/shape/";
      for (const char* key : {"sphere_count", "spheres_across", "spheres_x", "spheres_y", "spheres_z"}) {
        const std::string p = base + key;
        if (!has(coarse, p)) continue;
        const int n = static_cast<int>(number_of(coarse, p));
        const int m = std::max(2, static_cast<int>(std::ceil(2.0 * n / 3.0)));
        if (m < n) {
          coarse = with(coarse, p, std::to_string(m));
          any = true;
        }
      }
    }
    if (any) out.push_back(coarse);
  }
  return out;
}

ResolutionChoice choose_by_pilot(const solver::Scene& scene, const RunFunction& run, const solver::RunHooks& hooks) {
  if (!scene.run.resolution) throw std::invalid_argument("choose_by_pilot: the scene has no resolution request");
  const solver::AutoResolution req = *scene.run.resolution;
  solver::Scene base = scene;
  base.run.resolution.reset();
  solver::Scene pilot_base = base;
  pilot_base.run.simulated_time_s = req.pilot_time_s > 0.0 ? std::min(req.pilot_time_s, base.run.simulated_time_s)
                                                           : std::min(kDefaultPilotTimeS, base.run.simulated_time_s);

  ResolutionChoice ch;
  ch.source = "pilot";
  ch.tolerance_max_abs_delta_r = req.tolerance_max_abs_delta_r;
  const std::vector<AxisValue> ref = reference_setting(base);
  std::vector<StudyRunData> runs;
  std::vector<std::string> axes;
  for (const AxisValue& a : ref) axes.push_back(a.first);
  StudyOptions opt;
  opt.tolerance_max_abs_delta_r = req.tolerance_max_abs_delta_r;
  opt.reference = ref;
  double min_tc = 0.0;

  auto run_setting = [&](const std::vector<AxisValue>& setting) {
    const solver::Scene s = apply_setting(pilot_base, setting);
    for (int i = 0; i < req.pilot_seeds; ++i) {
      solver::Scene si = s;
      si.run.seed = base.run.seed + static_cast<std::uint64_t>(i);
      const solver::RunResult r = run(si, hooks);
      if (r.stop_reason == solver::StopReason::stopped_by_hook)
        throw std::runtime_error("pilot study stopped by its hook");
      ch.pilot_cpu_s += r.diagnostics.cpu_time_s;
      ++ch.pilot_runs;
      if (min_tc <= 0.0) min_tc = r.diagnostics.min_contact_time_s;
      runs.push_back(to_study_run(r, setting, si.run.seed, static_cast<std::int64_t>(runs.size()) + 1));
    }
    const Study st = analyse_study("pilot", 0, axes, runs, opt);
    const SettingSummary* x = find_setting(st, setting);
    return x && (x->verdict == Verdict::ok || x->verdict == Verdict::reference);
  };

  if (!run_setting(ref)) {
    // The scene as given is unstable in the pilot: nothing cheaper can be trusted.
    ch.setting = {};
    ch.scene = base;
    const Study st = analyse_study("pilot", 0, axes, runs, opt);
    fill_from(ch, st, ref);
    ch.reason = "kept the scene as given: its own pilot runs were not usable (unstable or no data)";
    return ch;
  }
  std::vector<AxisValue> best = ref;
  for (int stage = 0; stage < 3; ++stage) {
    for (const std::vector<AxisValue>& cand : pilot_candidates(base, best, stage, min_tc)) {
      if (!run_setting(cand)) break;
      best = cand;
    }
  }
  const Study st = analyse_study("pilot", 0, axes, runs, opt);
  fill_from(ch, st, best);
  ch.setting = changed(best, ref);
  ch.scene = apply_setting(base, ch.setting);
  std::ostringstream why;
  if (ch.setting.empty()) {
    why << "kept the scene as given: no cheaper setting stayed within max |dR| <= " << req.tolerance_max_abs_delta_r
        << " over " << req.pilot_seeds << " pilot seed(s)";
  } else {
    why << "chose " << setting_text(ch.setting, "(as given)") << ": the cheapest pilot setting with max |dR| = "
        << ch.expected_max_abs_delta_r << " <= " << req.tolerance_max_abs_delta_r << " against the scene as given ("
        << req.pilot_seeds << " seed(s), first " << pilot_base.run.simulated_time_s << " s)";
  }
  if (std::isfinite(ch.reference_noise) && ch.reference_noise > req.tolerance_max_abs_delta_r)
    why << "; note: the seed-to-seed noise " << ch.reference_noise << " exceeds the tolerance";
  ch.reason = why.str();
  return ch;
}

ResolutionChoice choose_from_study(const solver::Scene& scene, const Study& study) {
  if (!scene.run.resolution) throw std::invalid_argument("choose_from_study: the scene has no resolution request");
  solver::Scene base = scene;
  base.run.resolution.reset();
  ResolutionChoice ch;
  ch.source = "study " + study.sweep_name;
  ch.tolerance_max_abs_delta_r = scene.run.resolution->tolerance_max_abs_delta_r;
  if (study.reference_index < 0)
    throw std::runtime_error("study '" + study.sweep_name + "' has no usable reference setting (no done run)");
  const SettingSummary* best = &study.settings[static_cast<size_t>(study.reference_index)];
  for (const SettingSummary& s : study.settings) {
    if (s.verdict != Verdict::ok || !std::isfinite(s.median_cpu_s)) continue;
    if (!std::isfinite(best->median_cpu_s) || s.median_cpu_s < best->median_cpu_s) best = &s;
  }
  fill_from(ch, study, best->setting);
  ch.setting = best->setting;
  ch.scene = apply_setting(base, ch.setting);
  std::ostringstream why;
  if (best->verdict == Verdict::reference) {
    why << "used the reference of study '" << study.sweep_name << "' (" << setting_text(best->setting, "(as given)")
        << "): no other setting stayed within max |dR| <= " << ch.tolerance_max_abs_delta_r;
  } else {
    why << "chose " << setting_text(best->setting, "(as given)") << " from study '" << study.sweep_name
        << "': the cheapest setting (median " << best->median_cpu_s << " CPU s) with max |dR| = "
        << best->max_abs_delta_r << " <= " << ch.tolerance_max_abs_delta_r;
  }
  ch.reason = why.str();
  return ch;
}

ResolutionChoice resolve_auto(const solver::Scene& scene, const std::string& db_path, const RunFunction& run,
                              const solver::RunHooks& hooks) {
  if (!scene.run.resolution) throw std::invalid_argument("resolve_auto: the scene has no resolution request");
  const solver::AutoResolution& req = *scene.run.resolution;
  if (req.study.empty()) return choose_by_pilot(scene, run, hooks);
  if (db_path.empty())
    throw std::runtime_error("/run/resolution/study names study '" + req.study + "' but no database is given");
  StudyOptions opt;
  opt.tolerance_max_abs_delta_r = req.tolerance_max_abs_delta_r;
  return choose_from_study(scene, load_study(db_path, req.study, opt));
}

std::string resolution_family_key(const solver::Scene& scene) {
  solver::Scene s = scene;
  s.run.seed = 0;
  return sha256_hex(canonical_dump(scene_to_json(s)));
}

nlohmann::json ResolutionChoice::to_json() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json set = nlohmann::json::object();
  for (const AxisValue& a : setting) set[a.first] = nlohmann::json::parse(a.second);
  nlohmann::json tried_json = nlohmann::json::array();
  for (const SettingSummary& s : tried) {
    nlohmann::json v = nlohmann::json::object();
    for (const AxisValue& a : s.setting) v[a.first] = nlohmann::json::parse(a.second);
    tried_json.push_back({{"setting", v},
                          {"verdict", to_string(s.verdict)},
                          {"max_abs_delta_r", num(s.max_abs_delta_r)},
                          {"median_cpu_s", num(s.median_cpu_s)},
                          {"median_particle_steps", num(s.median_particle_steps)},
                          {"n_runs", s.n_runs},
                          {"n_unstable", s.n_unstable}});
  }
  return {{"mode", "auto"},
          {"source", source},
          {"setting", set},
          {"tolerance_max_abs_delta_r", tolerance_max_abs_delta_r},
          {"expected_max_abs_delta_r", num(expected_max_abs_delta_r)},
          {"reference_noise", num(reference_noise)},
          {"reference_cpu_s", num(reference_cpu_s)},
          {"chosen_cpu_s", num(chosen_cpu_s)},
          {"reference_particle_steps", num(reference_particle_steps)},
          {"chosen_particle_steps", num(chosen_particle_steps)},
          {"pilot_cpu_s", pilot_cpu_s},
          {"pilot_runs", pilot_runs},
          {"tried", tried_json},
          {"reason", reason}};
}

std::string ResolutionChoice::text() const {
  std::ostringstream o;
  o << "resolution: auto (" << source << ", tolerance max |dR| " << tolerance_max_abs_delta_r << ")\n";
  o << "  " << reason << "\n";
  for (size_t i = 0; i < tried.size(); ++i) {
    const SettingSummary& s = tried[i];
    o << "  tried " << (i == 0 ? setting_text(s.setting, "(as given)") : setting_text(changed(s.setting, tried[0].setting), "(as given)"))
      << ": " << to_string(s.verdict);
    if (std::isfinite(s.max_abs_delta_r)) o << ", max |dR| " << s.max_abs_delta_r;
    if (std::isfinite(s.median_cpu_s)) o << ", median " << s.median_cpu_s << " CPU s";
    o << "\n";
  }
  if (pilot_runs > 0) o << "  pilot: " << pilot_runs << " runs, " << pilot_cpu_s << " CPU s\n";
  return o.str();
}

}  // namespace sievebench::jobs
