#include "db/result_store.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string_view>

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

// Multi-row INSERT of one table for one run: `INSERT INTO t (run_id, c1, .., cm) VALUES (?1, ?2, ..,
// ?m+1), (?1, ?m+2, ..), ..`, the run id bound once as ?1. One sqlite3_step then inserts up to
// 2^kMaxBatchLevel rows instead of one; a remainder is split into power-of-two batches, so at most
// kMaxBatchLevel + 1 statement texts per table are ever prepared (and cached per connection).
constexpr int kMaxBatchLevel = 8;  // 256 rows per statement; see bench numbers in the report

class BatchInsert {
 public:
  BatchInsert(std::string_view head, int per_row) : per_row_(per_row) {
    for (int level = 0; level <= kMaxBatchLevel; ++level) {
      std::string sql(head);
      sql += " VALUES ";
      int p = 2;
      for (int r = 0; r < (1 << level); ++r) {
        sql += r ? ", (?1" : "(?1";
        for (int k = 0; k < per_row; ++k) {
          sql += ", ?";
          sql += std::to_string(p++);
        }
        sql += ')';
      }
      sql_[static_cast<std::size_t>(level)] = std::move(sql);
    }
  }

  // bind_row(stmt, first_param, row) binds the per_row values of row `row` (0-based, in insertion
  // order) to ?first_param ... ?first_param + per_row - 1.
  template <class BindRow>
  void insert(Connection& c, std::int64_t run_id, std::size_t n_rows, const BindRow& bind_row) const {
    // Largest level whose highest parameter number 1 + 2^level * per_row fits this build's limit.
    int top = kMaxBatchLevel;
    while (top > 0 && 1 + (std::int64_t{1} << top) * per_row_ > c.max_variables()) --top;
    std::size_t done = 0;
    for (int level = top; level >= 0 && done < n_rows; --level) {
      const std::size_t rows = std::size_t{1} << level;
      if (n_rows - done < rows) continue;
      auto st = c.cached(sql_[static_cast<std::size_t>(level)]);
      st->bind(1, run_id);
      for (; n_rows - done >= rows; done += rows) {
        for (std::size_t r = 0; r < rows; ++r) bind_row(*st, 2 + static_cast<int>(r) * per_row_, done + r);
        st->run();
        st->reset();  // bindings, including ?1, are kept
      }
    }
  }

 private:
  int per_row_;
  std::array<std::string, kMaxBatchLevel + 1> sql_;
};

const BatchInsert& size_class_insert() {
  static const BatchInsert b(
      "INSERT INTO size_classes (run_id, size_class, name, diameter_m, particle_mass_kg, initial_count,"
      " initial_mass_kg)",
      6);
  return b;
}
const BatchInsert& residual_insert() {
  static const BatchInsert b("INSERT INTO residual_samples (run_id, size_class, t_s, mass_kg, count)", 4);
  return b;
}
const BatchInsert& interval_insert() {
  static const BatchInsert b(
      "INSERT INTO sieve_intervals (run_id, interval, size_class, lower_m, upper_m, initial_count, initial_mass_kg)",
      6);
  return b;
}
const BatchInsert& interval_sample_insert() {
  static const BatchInsert b("INSERT INTO interval_samples (run_id, interval, t_s, mass_kg, count)", 4);
  return b;
}
const BatchInsert& energy_insert() {
  static const BatchInsert b("INSERT INTO run_energy (run_id, t_s, kinetic_energy_j)", 2);
  return b;
}
const BatchInsert& passage_insert() {
  static const BatchInsert b("INSERT INTO passage_events (run_id, particle_id, size_class, t_s, deck_contacts)", 4);
  return b;
}

// Interval masses are sums of the same particle masses as their class's, in another order: they
// agree to n_particles * eps relative (2e-10 for 10^6 particles at eps = 2.2e-16), so 1e-9 of the
// class's mass is a bound no rounding reaches and any misassigned particle (>= 1e-6 of a class of
// <= 10^6 particles) exceeds. Counts add up exactly.
constexpr double kIntervalMassRelTol = 1e-9;

// The sieve intervals of each class add up to the class (counts exactly, masses to
// kIntervalMassRelTol) at `where` (a sample, or the load at t = 0).
void check_interval_sums(const RunRecord& run, const std::string& where, const std::vector<double>& class_mass,
                         const std::vector<int>& class_count, const std::vector<double>& interval_mass,
                         const std::vector<int>& interval_count) {
  std::vector<double> mass(class_mass.size(), 0.0);
  std::vector<std::int64_t> count(class_mass.size(), 0);
  for (std::size_t j = 0; j < run.intervals.size(); ++j) {
    const auto k = static_cast<std::size_t>(run.intervals[j].size_class);
    mass[k] += interval_mass[j];
    count[k] += interval_count[j];
  }
  for (std::size_t k = 0; k < mass.size(); ++k) {
    const bool mass_ok = std::abs(mass[k] - class_mass[k]) <= kIntervalMassRelTol * std::abs(class_mass[k]);
    if (count[k] != class_count[k] || !mass_ok) {
      throw std::invalid_argument("run record: " + where + ": the sieve intervals of class " + std::to_string(k) +
                                  " hold " + std::to_string(count[k]) + " particles of " + std::to_string(mass[k]) +
                                  " kg, the class " + std::to_string(class_count[k]) + " of " +
                                  std::to_string(class_mass[k]) + " kg");
    }
  }
}

void validate_intervals(const RunRecord& run) {
  const std::size_t n = run.classes.size();
  const std::size_t m = run.intervals.size();
  std::vector<bool> covered(n, false);
  for (std::size_t j = 0; j < m; ++j) {
    const IntervalRecord& iv = run.intervals[j];
    if (iv.size_class < 0 || static_cast<std::size_t>(iv.size_class) >= n) {
      throw std::invalid_argument("run record: sieve interval " + std::to_string(j) + " has size_class " +
                                  std::to_string(iv.size_class) + " outside [0, " + std::to_string(n) + ")");
    }
    if (!(iv.lower_m >= 0.0 && iv.upper_m > iv.lower_m)) {
      throw std::invalid_argument("run record: sieve interval " + std::to_string(j) + " is not 0 <= lower_m < upper_m");
    }
    covered[static_cast<std::size_t>(iv.size_class)] = true;
  }
  if (m == 0) {
    for (std::size_t i = 0; i < run.samples.size(); ++i) {
      if (!run.samples[i].interval_mass_kg.empty() || !run.samples[i].interval_count.empty()) {
        throw std::invalid_argument("run record: sample " + std::to_string(i) + " has interval values but the run no sieve intervals");
      }
    }
    return;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!covered[k]) throw std::invalid_argument("run record: class " + std::to_string(k) + " has no sieve interval");
  }
  std::vector<double> class_mass, interval_mass;
  std::vector<int> class_count, interval_count;
  for (const ClassRecord& k : run.classes) class_mass.push_back(k.initial_mass_kg), class_count.push_back(k.initial_count);
  for (const IntervalRecord& iv : run.intervals)
    interval_mass.push_back(iv.initial_mass_kg), interval_count.push_back(iv.initial_count);
  check_interval_sums(run, "the load at t = 0", class_mass, class_count, interval_mass, interval_count);
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    const SampleRecord& s = run.samples[i];
    if (s.interval_mass_kg.size() != m || s.interval_count.size() != m) {
      throw std::invalid_argument("run record: sample " + std::to_string(i) + " (t_s=" + std::to_string(s.t_s) +
                                  ") has " + std::to_string(s.interval_mass_kg.size()) + " interval masses and " +
                                  std::to_string(s.interval_count.size()) + " interval counts for " +
                                  std::to_string(m) + " sieve intervals");
    }
    check_interval_sums(run, "sample " + std::to_string(i) + " (t_s=" + std::to_string(s.t_s) + ")", s.mass_kg, s.count,
                        s.interval_mass_kg, s.interval_count);
  }
}

// Appends the rows of `sql` (key, t_s, mass_kg, count of one run, ordered by key then t_s) to the
// curves `out` (ordered by the same key, member `key`).
template <class Curve>
void attach_samples(Connection& c, std::string_view sql, RunId run, std::vector<Curve>& out, int Curve::*key,
                    const char* unknown) {
  auto s = c.cached(sql);
  s->bind(1, run.value);
  std::size_t idx = 0;
  while (s->step()) {
    const int k = s->column_int(0);
    while (idx < out.size() && out[idx].*key != k) ++idx;
    if (idx == out.size()) throw DbError(1, unknown + std::to_string(k));
    out[idx].t_s.push_back(s->column_double(1));
    out[idx].mass_kg.push_back(s->column_double(2));
    out[idx].count.push_back(s->column_int(3));
  }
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
  validate_intervals(run);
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
        " instability_particle_id, instability_cause, diagnostics_json, created_at, settle_group)"
        " SELECT ?1, ?2, ?3, ?4, j.case_key, j.seed, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17,"
        " ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, ?29 FROM jobs j WHERE j.id = ?1");
    ins->bind_all(job.value, attempt, run.solver_version, run.git_hash, run.stop_reason,
                  static_cast<std::int64_t>(run.classes.size()), n_particles, run.settle_wall_s, run.settle_cpu_s,
                  run.vibrate_wall_s, run.vibrate_cpu_s, run.wall_time_s, run.cpu_time_s, run.particle_steps,
                  run.particle_steps_per_s, run.n_steps, run.settle_steps, run.dt_s, run.min_contact_time_s,
                  run.max_overlap_ratio, run.pass_plane_z_m, run.neighbor_rebuilds, run.neighbor_skin_m,
                  run.instability_t_s, run.instability_particle_id, run.instability_cause, run.diagnostics_json,
                  now, run.settle_group);
    ins->run();  // no RETURNING: in SQLite 3.40 it buffers the row in a temporary B-tree
    if (c.changes() != 1) throw DbError(1, "insert_run_rows: job " + std::to_string(job.value) + " does not exist");
    id = RunId{c.last_insert_rowid()};
  }
  // Rows go in primary-key order (class-major residuals, particle-ordered passages): the run id is
  // the largest so far, so every insert appends at the right edge of its WITHOUT ROWID B-tree and
  // SQLite's append path keeps the pages full instead of splitting them in the middle.
  size_class_insert().insert(c, id.value, run.classes.size(), [&](Statement& st, int p, std::size_t k) {
    const auto& cl = run.classes[k];
    st.bind(p, static_cast<int>(k));
    st.bind(p + 1, cl.name);
    st.bind(p + 2, cl.diameter_m);
    st.bind(p + 3, cl.particle_mass_kg);
    st.bind(p + 4, cl.initial_count);
    st.bind(p + 5, cl.initial_mass_kg);
  });
  const std::size_t n_samples = run.samples.size();
  std::vector<std::size_t> by_time(n_samples);
  for (std::size_t i = 0; i < n_samples; ++i) by_time[i] = i;
  std::stable_sort(by_time.begin(), by_time.end(),
                   [&](std::size_t a, std::size_t b) { return run.samples[a].t_s < run.samples[b].t_s; });
  residual_insert().insert(c, id.value, run.classes.size() * n_samples, [&](Statement& st, int p, std::size_t row) {
    const std::size_t k = row / n_samples;
    const SampleRecord& s = run.samples[by_time[row % n_samples]];
    st.bind(p, static_cast<int>(k));
    st.bind(p + 1, s.t_s);
    st.bind(p + 2, s.mass_kg[k]);
    st.bind(p + 3, s.count[k]);
  });
  interval_insert().insert(c, id.value, run.intervals.size(), [&](Statement& st, int p, std::size_t j) {
    const IntervalRecord& iv = run.intervals[j];
    st.bind(p, static_cast<int>(j));
    st.bind(p + 1, iv.size_class);
    st.bind(p + 2, iv.lower_m);
    st.bind(p + 3, iv.upper_m);
    st.bind(p + 4, iv.initial_count);
    st.bind(p + 5, iv.initial_mass_kg);
  });
  interval_sample_insert().insert(c, id.value, run.intervals.size() * n_samples,
                                  [&](Statement& st, int p, std::size_t row) {
                                    const std::size_t j = row / n_samples;
                                    const SampleRecord& s = run.samples[by_time[row % n_samples]];
                                    st.bind(p, static_cast<int>(j));
                                    st.bind(p + 1, s.t_s);
                                    st.bind(p + 2, s.interval_mass_kg[j]);
                                    st.bind(p + 3, s.interval_count[j]);
                                  });
  energy_insert().insert(c, id.value, n_samples, [&](Statement& st, int p, std::size_t row) {
    const SampleRecord& s = run.samples[by_time[row]];
    st.bind(p, s.t_s);
    st.bind(p + 1, s.kinetic_energy_j);
  });
  std::vector<std::size_t> by_particle(run.passages.size());
  for (std::size_t i = 0; i < by_particle.size(); ++i) by_particle[i] = i;
  std::stable_sort(by_particle.begin(), by_particle.end(), [&](std::size_t a, std::size_t b) {
    return run.passages[a].particle_id < run.passages[b].particle_id;
  });
  passage_insert().insert(c, id.value, by_particle.size(), [&](Statement& st, int p, std::size_t row) {
    const PassageRecord& e = run.passages[by_particle[row]];
    st.bind(p, e.particle_id);
    st.bind(p + 1, e.size_class);
    st.bind(p + 2, e.t_s);
    st.bind(p + 3, e.deck_contacts);
  });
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
  attach_samples(c, "SELECT size_class, t_s, mass_kg, count FROM residual_samples WHERE run_id = ?1 ORDER BY size_class, t_s",
                 run, out, &ResidualCurve::size_class, "residual sample of unknown size class ");
  return out;
}

std::vector<IntervalCurve> load_interval_curves(Connection& c, RunId run) {
  std::vector<IntervalCurve> out;
  {
    auto s = c.cached(
        "SELECT i.interval, i.size_class, c.name, i.lower_m, i.upper_m, i.initial_count, i.initial_mass_kg"
        " FROM sieve_intervals i JOIN size_classes c ON c.run_id = i.run_id AND c.size_class = i.size_class"
        " WHERE i.run_id = ?1 ORDER BY i.interval");
    s->bind(1, run.value);
    while (s->step()) {
      IntervalCurve r;
      r.interval = s->column_int(0);
      r.size_class = s->column_int(1);
      r.class_name = s->column_text(2);
      r.lower_m = s->column_double(3);
      r.upper_m = s->column_double(4);
      r.initial_count = s->column_int(5);
      r.initial_mass_kg = s->column_double(6);
      out.push_back(std::move(r));
    }
  }
  attach_samples(c, "SELECT interval, t_s, mass_kg, count FROM interval_samples WHERE run_id = ?1 ORDER BY interval, t_s",
                 run, out, &IntervalCurve::interval, "interval sample of unknown sieve interval ");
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
