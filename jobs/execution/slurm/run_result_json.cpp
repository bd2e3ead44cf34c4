#include "jobs/execution/slurm/run_result_json.h"

#include <array>
#include <string_view>
#include <utility>

#include "jobs/io/json_reader.h"

namespace sievebench::jobs {
namespace {

using json = nlohmann::json;

constexpr std::array<std::pair<solver::StopReason, std::string_view>, 3> kStopReasons{{
    {solver::StopReason::completed, "completed"},
    {solver::StopReason::unstable, "unstable"},
    {solver::StopReason::stopped_by_hook, "stopped_by_hook"},
}};

// One row per Diagnostics field: JSON key and member pointer, so writer and reader cannot diverge.
struct DoubleField {
  std::string_view key;
  double solver::Diagnostics::*member;
};
struct IntField {
  std::string_view key;
  std::int64_t solver::Diagnostics::*member;
};
constexpr std::array kDiagnosticDoubles{
    DoubleField{"dt_s", &solver::Diagnostics::dt_s},
    DoubleField{"min_contact_time_s", &solver::Diagnostics::min_contact_time_s},
    DoubleField{"max_overlap_ratio", &solver::Diagnostics::max_overlap_ratio},
    DoubleField{"settle_wall_s", &solver::Diagnostics::settle_wall_s},
    DoubleField{"settle_cpu_s", &solver::Diagnostics::settle_cpu_s},
    DoubleField{"vibrate_wall_s", &solver::Diagnostics::vibrate_wall_s},
    DoubleField{"vibrate_cpu_s", &solver::Diagnostics::vibrate_cpu_s},
    DoubleField{"wall_time_s", &solver::Diagnostics::wall_time_s},
    DoubleField{"cpu_time_s", &solver::Diagnostics::cpu_time_s},
    DoubleField{"particle_steps_per_s", &solver::Diagnostics::particle_steps_per_s},
    DoubleField{"sphere_steps_per_s", &solver::Diagnostics::sphere_steps_per_s},
    DoubleField{"pass_plane_z_m", &solver::Diagnostics::pass_plane_z_m},
    DoubleField{"neighbor_skin_m", &solver::Diagnostics::neighbor_skin_m},
};
constexpr std::array kDiagnosticInts{
    IntField{"steps", &solver::Diagnostics::steps},
    IntField{"settle_steps", &solver::Diagnostics::settle_steps},
    IntField{"particle_steps", &solver::Diagnostics::particle_steps},
    IntField{"sphere_steps", &solver::Diagnostics::sphere_steps},
    IntField{"neighbor_rebuilds", &solver::Diagnostics::neighbor_rebuilds},
};

json doubles(const std::vector<double>& values) {
  json out = json::array();
  for (double v : values) out.push_back(double_to_json(v));
  return out;
}

std::vector<double> read_doubles(const JsonReader& r) {
  std::vector<double> out(r.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = r.at(i).as_double();
  return out;
}

std::vector<int> read_ints(const JsonReader& r) {
  std::vector<int> out(r.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = r.at(i).as_int();
  return out;
}

solver::Diagnostics read_diagnostics(const JsonReader& r) {
  if (!r.raw().is_object()) r.fail("expected an object");
  for (const auto& [key, v] : r.raw().items()) {
    bool known = false;
    for (const auto& f : kDiagnosticDoubles) known = known || f.key == key;
    for (const auto& f : kDiagnosticInts) known = known || f.key == key;
    if (!known) r.at(key).fail("unknown field");
  }
  solver::Diagnostics d;
  for (const auto& f : kDiagnosticDoubles) d.*f.member = r.at(f.key).as_double();
  for (const auto& f : kDiagnosticInts) d.*f.member = r.at(f.key).as_int64();
  return d;
}

}  // namespace

json run_result_to_json(const solver::RunResult& result) {
  json classes = json::array();
  for (const auto& c : result.classes) {
    classes.push_back({{"name", c.name},
                       {"diameter_m", double_to_json(c.diameter_m)},
                       {"sieve_diameter_m", double_to_json(c.sieve_diameter_m)},
                       {"volume_equivalent_diameter_m", double_to_json(c.volume_equivalent_diameter_m)},
                       {"member_spheres", c.member_spheres},
                       {"particle_mass_kg", double_to_json(c.particle_mass_kg)},
                       {"initial_count", c.initial_count},
                       {"initial_mass_kg", double_to_json(c.initial_mass_kg)}});
  }
  json samples = json::array();
  for (const auto& s : result.samples) {
    samples.push_back({{"t_s", double_to_json(s.t_s)},
                       {"mass_kg", doubles(s.mass_kg)},
                       {"count", s.count},
                       {"kinetic_energy_j", double_to_json(s.kinetic_energy_j)}});
    if (!result.intervals.empty()) {
      samples.back()["interval_mass_kg"] = doubles(s.interval_mass_kg);
      samples.back()["interval_count"] = s.interval_count;
    }
  }
  json ids = json::array(), classes_of = json::array(), times = json::array();
  for (const auto& p : result.passages) {
    ids.push_back(p.particle_id);
    classes_of.push_back(p.size_class);
    times.push_back(double_to_json(p.t_s));
  }
  json diagnostics = json::object();
  for (const auto& f : kDiagnosticDoubles) diagnostics[std::string(f.key)] = double_to_json(result.diagnostics.*f.member);
  for (const auto& f : kDiagnosticInts) diagnostics[std::string(f.key)] = result.diagnostics.*f.member;
  std::string_view stop = "completed";
  for (const auto& [value, name] : kStopReasons) {
    if (value == result.stop_reason) stop = name;
  }
  json instability = nullptr;
  if (result.instability) {
    instability = {{"t_s", double_to_json(result.instability->t_s)},
                   {"particle_id", result.instability->particle_id},
                   {"cause", result.instability->cause}};
  }
  json out = {{"classes", std::move(classes)},
          {"samples", std::move(samples)},
          {"passages", {{"particle_id", std::move(ids)}, {"size_class", std::move(classes_of)}, {"t_s", std::move(times)}}},
          {"diagnostics", std::move(diagnostics)},
          {"stop_reason", std::string(stop)},
          {"instability", std::move(instability)}};
  // Sieve intervals (optional key: files without it stay valid): class-major as in the result.
  if (!result.intervals.empty()) {
    json intervals = json::array();
    for (const auto& iv : result.intervals) {
      intervals.push_back({{"size_class", iv.size_class},
                           {"lower_m", double_to_json(iv.lower_m)},
                           {"upper_m", double_to_json(iv.upper_m)},
                           {"initial_count", iv.initial_count},
                           {"initial_mass_kg", double_to_json(iv.initial_mass_kg)}});
    }
    out["intervals"] = std::move(intervals);
  }
  return out;
}

solver::RunResult run_result_from_json(const json& value) {
  const JsonReader root(value, "");
  root.expect_object({"classes", "samples", "passages", "diagnostics", "stop_reason", "instability", "intervals"});
  solver::RunResult out;

  if (root.has("intervals")) {
    const JsonReader intervals = root.at("intervals");
    for (std::size_t j = 0; j < intervals.size(); ++j) {
      const JsonReader iv = intervals.at(j);
      iv.expect_object({"size_class", "lower_m", "upper_m", "initial_count", "initial_mass_kg"});
      out.intervals.push_back({iv.at("size_class").as_int(), iv.at("lower_m").as_double(), iv.at("upper_m").as_double(),
                               iv.at("initial_count").as_int(), iv.at("initial_mass_kg").as_double()});
    }
  }

  const JsonReader classes = root.at("classes");
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const JsonReader c = classes.at(i);
    c.expect_object({"name", "diameter_m", "sieve_diameter_m", "volume_equivalent_diameter_m", "member_spheres",
                     "particle_mass_kg", "initial_count", "initial_mass_kg"});
    solver::ClassSummary k;
    k.name = c.at("name").as_string();
    k.diameter_m = c.at("diameter_m").as_double();
    k.sieve_diameter_m = c.at("sieve_diameter_m").as_double();
    k.volume_equivalent_diameter_m = c.at("volume_equivalent_diameter_m").as_double();
    k.member_spheres = c.at("member_spheres").as_int();
    k.particle_mass_kg = c.at("particle_mass_kg").as_double();
    k.initial_count = c.at("initial_count").as_int();
    k.initial_mass_kg = c.at("initial_mass_kg").as_double();
    out.classes.push_back(std::move(k));
  }

  const JsonReader samples = root.at("samples");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const JsonReader s = samples.at(i);
    s.expect_object({"t_s", "mass_kg", "count", "kinetic_energy_j", "interval_mass_kg", "interval_count"});
    solver::ResidualSample sample;
    sample.t_s = s.at("t_s").as_double();
    sample.mass_kg = read_doubles(s.at("mass_kg"));
    sample.count = read_ints(s.at("count"));
    sample.kinetic_energy_j = s.at("kinetic_energy_j").as_double();
    if (sample.mass_kg.size() != out.classes.size()) s.at("mass_kg").fail("needs one value per class");
    if (sample.count.size() != out.classes.size()) s.at("count").fail("needs one value per class");
    if (!out.intervals.empty()) {
      sample.interval_mass_kg = read_doubles(s.at("interval_mass_kg"));
      sample.interval_count = read_ints(s.at("interval_count"));
      if (sample.interval_mass_kg.size() != out.intervals.size())
        s.at("interval_mass_kg").fail("needs one value per sieve interval");
      if (sample.interval_count.size() != out.intervals.size())
        s.at("interval_count").fail("needs one value per sieve interval");
    } else if (s.has("interval_mass_kg") || s.has("interval_count")) {
      s.at(s.has("interval_mass_kg") ? "interval_mass_kg" : "interval_count").fail("given without /intervals");
    }
    out.samples.push_back(std::move(sample));
  }

  const JsonReader passages = root.at("passages");
  passages.expect_object({"particle_id", "size_class", "t_s"});
  const std::vector<int> ids = read_ints(passages.at("particle_id"));
  const std::vector<int> size_classes = read_ints(passages.at("size_class"));
  const std::vector<double> times = read_doubles(passages.at("t_s"));
  if (size_classes.size() != ids.size()) passages.at("size_class").fail("length differs from particle_id");
  if (times.size() != ids.size()) passages.at("t_s").fail("length differs from particle_id");
  for (std::size_t i = 0; i < ids.size(); ++i) out.passages.push_back({ids[i], size_classes[i], times[i]});

  out.diagnostics = read_diagnostics(root.at("diagnostics"));

  const JsonReader stop = root.at("stop_reason");
  const std::string stop_text = stop.as_string();
  bool found = false;
  for (const auto& [v, name] : kStopReasons) {
    if (name == stop_text) {
      out.stop_reason = v;
      found = true;
    }
  }
  if (!found) stop.fail("unknown stop reason '" + stop_text + "'");

  const JsonReader inst = root.at("instability");
  if (!inst.is_null()) {
    inst.expect_object({"t_s", "particle_id", "cause"});
    out.instability = solver::Instability{inst.at("t_s").as_double(), inst.at("particle_id").as_int(),
                                          inst.at("cause").as_string()};
  }
  return out;
}

}  // namespace sievebench::jobs
