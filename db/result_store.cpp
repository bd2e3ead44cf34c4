#include "db/result_store.h"

#include <stdexcept>

namespace sievebench::db {
namespace {

std::string quote_json_string(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\u00";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

}  // namespace

void validate_run_record(const RunRecord& run) {
  const std::size_t n = run.classes.size();
  if (n == 0) throw std::invalid_argument("run record: no size classes");
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    const auto& s = run.samples[i];
    if (s.mass_kg.size() != n || s.count.size() != n) {
      throw std::invalid_argument("run record: sample " + std::to_string(i) + " (t_s=" + std::to_string(s.t_s) +
                                  ") has " + std::to_string(s.mass_kg.size()) + " masses and " +
                                  std::to_string(s.count.size()) + " counts for " + std::to_string(n) +
                                  " classes");
    }
  }
  for (std::size_t i = 0; i < run.passages.size(); ++i) {
    const int k = run.passages[i].size_class;
    if (k < 0 || static_cast<std::size_t>(k) >= n) {
      throw std::invalid_argument("run record: passage " + std::to_string(i) + " has size_class " +
                                  std::to_string(k) + " outside [0, " + std::to_string(n) + ")");
    }
  }
}

RunId insert_run_rows(Connection& c, JobId job, int attempt, const RunRecord& run, double now) {
  validate_run_record(run);
  {
    auto del = c.cached("DELETE FROM runs WHERE job_id = ?1");
    del->bind(1, job.value);
    del->run();
  }
  std::int64_t n_particles = 0;
  for (const auto& k : run.classes) n_particles += k.initial_count;
  RunId id;
  {
    auto ins = c.cached(
        "INSERT INTO runs (job_id, attempt, solver_version, git_hash, case_key, seed, stop_reason, n_classes,"
        " n_particles, settle_wall_s, settle_cpu_s, vibrate_wall_s, vibrate_cpu_s, wall_time_s, cpu_time_s,"
        " particle_steps, particle_steps_per_s, n_steps, settle_steps, dt_s, min_contact_time_s,"
        " max_overlap_ratio, pass_plane_z_m, neighbor_rebuilds, neighbor_skin_m, instability_t_s,"
        " instability_particle_id, instability_cause, diagnostics_json, created_at)"
        " SELECT ?1, ?2, ?3, ?4, j.case_key, j.seed, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17,"
        " ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28 FROM jobs j WHERE j.id = ?1 RETURNING id");
    ins->bind_all(job.value, attempt, run.solver_version, run.git_hash, run.stop_reason,
                  static_cast<std::int64_t>(run.classes.size()), n_particles, run.settle_wall_s, run.settle_cpu_s,
                  run.vibrate_wall_s, run.vibrate_cpu_s, run.wall_time_s, run.cpu_time_s, run.particle_steps,
                  run.particle_steps_per_s, run.n_steps, run.settle_steps, run.dt_s, run.min_contact_time_s,
                  run.max_overlap_ratio, run.pass_plane_z_m, run.neighbor_rebuilds, run.neighbor_skin_m,
                  run.instability_t_s, run.instability_particle_id, run.instability_cause, run.diagnostics_json,
                  now);
    if (!ins->step()) throw DbError(1, "insert_run_rows: job " + std::to_string(job.value) + " does not exist");
    id = RunId{ins->column_int64(0)};
    ins->run();
  }
  {
    auto ins = c.cached(
        "INSERT INTO size_classes (run_id, size_class, name, diameter_m, particle_mass_kg, initial_count,"
        " initial_mass_kg) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
    for (std::size_t k = 0; k < run.classes.size(); ++k) {
      const auto& cl = run.classes[k];
      ins->reset();
      ins->bind_all(id.value, static_cast<int>(k), cl.name, cl.diameter_m, cl.particle_mass_kg, cl.initial_count,
                    cl.initial_mass_kg);
      ins->run();
    }
  }
  {
    auto ins = c.cached(
        "INSERT INTO residual_samples (run_id, size_class, t_s, mass_kg, count) VALUES (?1, ?2, ?3, ?4, ?5)");
    auto en = c.cached("INSERT INTO run_energy (run_id, t_s, kinetic_energy_j) VALUES (?1, ?2, ?3)");
    for (const auto& s : run.samples) {
      for (std::size_t k = 0; k < run.classes.size(); ++k) {
        ins->reset();
        ins->bind_all(id.value, static_cast<int>(k), s.t_s, s.mass_kg[k], s.count[k]);
        ins->run();
      }
      en->reset();
      en->bind_all(id.value, s.t_s, s.kinetic_energy_j);
      en->run();
    }
  }
  {
    auto ins = c.cached(
        "INSERT INTO passage_events (run_id, particle_id, size_class, t_s, deck_contacts) VALUES (?1, ?2, ?3, ?4, ?5)");
    for (const auto& p : run.passages) {
      ins->reset();
      ins->bind_all(id.value, p.particle_id, p.size_class, p.t_s, p.deck_contacts);
      ins->run();
    }
  }
  return id;
}

std::optional<RunId> run_for_job(Connection& c, JobId job) {
  auto s = c.cached("SELECT id FROM runs WHERE job_id = ?1");
  s->bind(1, job.value);
  if (!s->step()) return std::nullopt;
  return RunId{s->column_int64(0)};
}

std::vector<ResidualCurve> load_residual_curves(Connection& c, RunId run) {
  std::vector<ResidualCurve> out;
  {
    auto s = c.cached(
        "SELECT size_class, name, diameter_m, particle_mass_kg, initial_count, initial_mass_kg"
        " FROM size_classes WHERE run_id = ?1 ORDER BY size_class");
    s->bind(1, run.value);
    while (s->step()) {
      ResidualCurve r;
      r.size_class = s->column_int(0);
      r.name = s->column_text(1);
      r.diameter_m = s->column_double(2);
      r.particle_mass_kg = s->column_double(3);
      r.initial_count = s->column_int(4);
      r.initial_mass_kg = s->column_double(5);
      out.push_back(std::move(r));
    }
  }
  auto s = c.cached(
      "SELECT size_class, t_s, mass_kg, count FROM residual_samples WHERE run_id = ?1 ORDER BY size_class, t_s");
  s->bind(1, run.value);
  std::size_t idx = 0;
  while (s->step()) {
    const int k = s->column_int(0);
    while (idx < out.size() && out[idx].size_class != k) ++idx;
    if (idx == out.size()) throw DbError(1, "residual sample of unknown size class " + std::to_string(k));
    out[idx].t_s.push_back(s->column_double(1));
    out[idx].mass_kg.push_back(s->column_double(2));
    out[idx].count.push_back(s->column_int(3));
  }
  return out;
}

std::vector<RunId> runs_missing_fits(Connection& c, std::optional<SweepId> sweep,
                                     const std::vector<std::string>& models) {
  std::optional<std::string> models_json;
  if (!models.empty()) {
    std::string j = "[";
    for (std::size_t i = 0; i < models.size(); ++i) {
      if (i) j += ',';
      j += quote_json_string(models[i]);
    }
    models_json = j + "]";
  }
  auto s = c.cached(
      "SELECT r.id FROM runs r JOIN jobs j ON j.id = r.job_id JOIN sweeps sw ON sw.id = j.sweep_id"
      " WHERE (?1 IS NULL OR j.sweep_id = ?1) AND EXISTS ("
      "  SELECT 1 FROM json_each(coalesce(?2, sw.fit_models_json)) m"
      "  WHERE NOT EXISTS (SELECT 1 FROM fits f WHERE f.run_id = r.id AND f.model = m.value))"
      " ORDER BY r.id");
  s->bind(1, sweep ? std::optional<std::int64_t>(sweep->value) : std::nullopt);
  s->bind(2, models_json);
  std::vector<RunId> out;
  while (s->step()) out.push_back(RunId{s->column_int64(0)});
  return out;
}

void for_each_residual_row(Connection& c, std::optional<SweepId> sweep,
                           const std::function<void(const ResidualExportRow&)>& row) {
  auto s = c.cached(
      "SELECT r.id, j.id, sw.name, j.case_key, j.axes_json, j.seed, rs.size_class, c.name, c.diameter_m, rs.t_s,"
      " rs.mass_kg, rs.count, CASE WHEN c.initial_mass_kg > 0 THEN rs.mass_kg / c.initial_mass_kg END"
      " FROM residual_samples rs"
      " JOIN size_classes c ON c.run_id = rs.run_id AND c.size_class = rs.size_class"
      " JOIN runs r ON r.id = rs.run_id JOIN jobs j ON j.id = r.job_id JOIN sweeps sw ON sw.id = j.sweep_id"
      " WHERE (?1 IS NULL OR j.sweep_id = ?1) ORDER BY rs.run_id, rs.size_class, rs.t_s");
  s->bind(1, sweep ? std::optional<std::int64_t>(sweep->value) : std::nullopt);
  ResidualExportRow r;
  while (s->step()) {
    r.run_id = RunId{s->column_int64(0)};
    r.job_id = JobId{s->column_int64(1)};
    r.sweep_name = s->column_text(2);
    r.case_key = s->column_text(3);
    r.axes_json = s->column_text(4);
    r.seed = s->column_int64(5);
    r.size_class = s->column_int(6);
    r.class_name = s->column_text(7);
    r.diameter_m = s->column_double(8);
    r.t_s = s->column_double(9);
    r.mass_kg = s->column_double(10);
    r.count = s->column_int(11);
    r.remaining_fraction = s->column_optional_double(12);
    row(r);
  }
}

}  // namespace sievebench::db
