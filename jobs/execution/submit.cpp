#include "jobs/execution/submit.h"

#include <algorithm>
#include <functional>
#include <set>
#include <stdexcept>
#include <unordered_set>

#include "db/job_listing.h"
#include "db/migrations.h"
#include "db/ownership.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "jobs/io/canonical.h"
#include "jobs/io/input_file.h"
#include "jobs/io/json_text.h"
#include "jobs/io/problem.h"
#include "jobs/documents/sweep_spec.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

// Differences shown in a conflict message; the rest are counted.
constexpr std::size_t kMaxDifferencesShown = 20;
constexpr std::string_view kBaseSeedPointer = "/base/run/seed";
// A value is quoted in a message only when its JSON text is this short.
constexpr std::size_t kMaxValueText = 60;

void collect_differences(const json& a, const json& b, const std::string& pointer, std::vector<std::string>& out,
                         std::size_t limit) {
  if (out.size() >= limit) return;
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (const auto& [k, v] : a.items()) keys.insert(k);
    for (const auto& [k, v] : b.items()) keys.insert(k);
    for (const std::string& k : keys) {
      const std::string here = pointer + "/" + escape_pointer_token(k);
      if (!a.contains(k) || !b.contains(k)) {
        if (out.size() < limit) out.push_back(here);
      } else {
        collect_differences(a.at(k), b.at(k), here, out, limit);
      }
    }
    return;
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) collect_differences(a[i], b[i], pointer + "/" + std::to_string(i), out, limit);
    return;
  }
  if (canonical_dump(a) != canonical_dump(b)) out.push_back(pointer);
}

std::string value_text(const json& doc, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!doc.contains(p)) return "absent";
  const json& v = doc.at(p);
  const std::string text = canonical_dump(v);
  if (text.size() <= kMaxValueText) return text;
  return v.is_array() ? "an array of " + std::to_string(v.size()) : std::string("a longer ") + v.type_name();
}

std::string describe(const json& stored, const json& given, const std::string& pointer) {
  return "stored " + value_text(stored, pointer) + ", given " + value_text(given, pointer);
}

ProblemsError one_problem(std::string pointer, std::string message) {
  return ProblemsError(std::vector<Problem>{Problem{std::move(pointer), std::move(message), {}}});
}

bool starts_with(const std::string& pointer, std::string_view prefix) {
  return pointer.compare(0, prefix.size(), prefix) == 0 &&
         (pointer.size() == prefix.size() || pointer[prefix.size()] == '/');
}

// Differences --append does not apply (the stored sweep's values stay).
bool is_policy(const std::string& pointer) {
  for (std::string_view key : {"/priority", "/max_attempts", "/time_limit_s", "/fit_models"}) {
    if (starts_with(pointer, key)) return true;
  }
  return false;
}

// Differences --append applies by growing the stored sweep.
bool is_growth(const std::string& pointer, const json& stored, const json& given) {
  if (starts_with(pointer, "/seeds")) return true;
  if (!starts_with(pointer, "/axes") || pointer == "/axes") return false;
  // /axes/<i>/values[/...] with the same paths (a differing path or axis count is reported there).
  const std::size_t slash = pointer.find('/', 6);
  return slash != std::string::npos && starts_with(pointer.substr(slash), "/values") &&
         stored.at("axes").size() == given.at("axes").size();
}

void push_unique(json& list, const json& value) {
  const std::string text = canonical_dump(value);
  for (const json& v : list) {
    if (canonical_dump(v) == text) return;
  }
  list.push_back(value);
}

// The stored resolved document grown by the given one's axis values (zip: points) and seeds.
json grown_document(const json& stored, const json& given) {
  json out = stored;
  json& axes = out["axes"];
  if (stored.at("mode") == "zip" && !axes.empty()) {
    std::set<std::string> points;
    const std::size_t n = axes[0]["values"].size();
    auto point_text = [](const json& ax, std::size_t i) {
      json point = json::array();
      for (const json& a : ax) point.push_back(a["values"][i]);
      return canonical_dump(point);
    };
    for (std::size_t i = 0; i < n; ++i) points.insert(point_text(axes, i));
    const json& new_axes = given.at("axes");
    for (std::size_t i = 0; i < new_axes[0]["values"].size(); ++i) {
      if (!points.insert(point_text(new_axes, i)).second) continue;
      for (std::size_t a = 0; a < axes.size(); ++a) axes[a]["values"].push_back(new_axes[a]["values"][i]);
    }
  } else {
    for (std::size_t a = 0; a < axes.size(); ++a) {
      for (const json& v : given.at("axes")[a]["values"]) push_unique(axes[a]["values"], v);
    }
  }
  for (const json& s : given.at("seeds")) push_unique(out["seeds"], s);
  return out;
}

// The stored spec of a sweep row in resolved form, or nullopt when it cannot be known (an older
// version stored the document as given; with base_file its base scene was not recorded).
std::optional<json> stored_resolved(const db::SweepRow& row) {
  const json raw = json::parse(row.spec_json, nullptr, false);
  if (!raw.is_object() || raw.contains("base_file") || !raw.contains("base")) return std::nullopt;
  try {
    SweepSpec spec = parse_sweep(raw, {});
    spec.name = row.name;
    return resolved_document(spec);
  } catch (const std::exception&) {
    // Stored by this version but no longer valid under today's rules: compare it as stored.
    if (raw.contains("seeds") && raw.contains("mode") && raw.contains("fit_models")) return raw;
    return std::nullopt;
  }
}

struct Plan {
  SweepSpec spec;                      // what the sweep row will hold
  std::vector<JobSpec> jobs;           // every job of that sweep
  std::optional<db::SweepUpdate> update;
  bool appended = false;
  std::vector<std::string> ignored;
};

[[noreturn]] void conflict(const std::string& name, const json& stored, const json& given,
                           const std::vector<std::string>& diffs, const std::string& headline) {
  std::vector<Problem> problems;
  problems.push_back({"/name", headline, {}});
  for (std::size_t i = 0; i < diffs.size() && i < kMaxDifferencesShown; ++i) {
    const std::string what = starts_with(diffs[i], "/base") ? "base scene differs from sweep '" : "differs from sweep '";
    problems.push_back({diffs[i], what + name + "': " + describe(stored, given, diffs[i]), {}});
  }
  if (diffs.size() > kMaxDifferencesShown) {
    problems.push_back({"", "and " + std::to_string(diffs.size() - kMaxDifferencesShown) + " more differences", {}});
  }
  throw ProblemsError(std::move(problems));
}

// Decides what a submit of `spec` does to the sweep `row` of the same name (nullopt: none stored).
Plan plan_submit(SweepSpec spec, std::vector<JobSpec> expanded, const std::optional<db::SweepRow>& row,
                 const SubmitOptions& options, const std::function<bool(const std::vector<JobSpec>&)>& all_present) {
  Plan plan;
  const db::SweepSpec record = to_sweep_record(spec);
  if (!row || row->spec_sha == record.spec_sha) {
    plan.spec = std::move(spec);
    plan.jobs = std::move(expanded);
    return plan;
  }
  const std::optional<json> stored = stored_resolved(*row);
  if (!stored) {
    // Older row without a recorded base scene: only the same document with every job present.
    const json raw = json::parse(row->spec_json, nullptr, false);
    if (!options.append && raw == spec.document && all_present(expanded)) {
      plan.spec = std::move(spec);
      plan.jobs = std::move(expanded);
      plan.update = db::SweepUpdate{row->spec_sha, false};
      return plan;
    }
    throw one_problem("/name", "sweep '" + row->name +
                                   "' was stored by an older version with its base scene in a file that was not "
                                   "recorded, so this spec cannot be compared with it; submit it with --as NEW_NAME");
  }
  const json given = resolved_document(spec);
  std::vector<std::string> diffs = json_differences(*stored, given);
  // The base's own /run/seed reaches no job (the seeds list sets every job's seed).
  std::erase(diffs, std::string(kBaseSeedPointer));
  if (diffs.empty()) {  // the same spec, stored in an older spelling
    plan.spec = std::move(spec);
    plan.jobs = std::move(expanded);
    plan.update = db::SweepUpdate{row->spec_sha, false};
    return plan;
  }
  if (!options.append) {
    conflict(row->name, *stored, given, diffs,
             "sweep '" + row->name + "' already exists with a different spec (" + std::to_string(diffs.size()) +
                 (diffs.size() == 1 ? " difference" : " differences") +
                 "); submit with --as NEW_NAME to store a new version, or --append to add axis values or seeds to it");
  }
  std::vector<std::string> blocking;
  for (const std::string& d : diffs) {
    if (is_policy(d)) {
      plan.ignored.push_back(d + ": " + describe(*stored, given, d));
    } else if (!is_growth(d, *stored, given)) {
      blocking.push_back(d);
    }
  }
  if (!blocking.empty()) {
    conflict(row->name, *stored, given, blocking,
             "--append adds only axis values and seeds to sweep '" + row->name +
                 "', but its base scene, axis paths or mode differ; submit with --as NEW_NAME instead");
  }
  const json grown = grown_document(*stored, given);
  plan.appended = canonical_dump(grown) != canonical_dump(*stored);
  plan.spec = parse_sweep(grown, {});
  plan.jobs = expand(plan.spec);
  plan.update = db::SweepUpdate{row->spec_sha, plan.appended};
  return plan;
}

}  // namespace

std::vector<std::string> json_differences(const nlohmann::json& stored, const nlohmann::json& given,
                                          std::size_t limit) {
  std::vector<std::string> out;
  collect_differences(stored, given, "", out, limit);
  return out;
}

SubmitReport submit_sweep(const nlohmann::json& document, const std::filesystem::path& base_dir,
                          const std::string& db_path, const SubmitOptions& options, const Clock& clock) {
  SweepSpec spec = parse_sweep(document, base_dir);
  if (options.as_name) {
    if (options.as_name->empty()) throw one_problem("/name", "--as: the sweep name must not be empty");
    spec.name = *options.as_name;
  }
  std::vector<JobSpec> expanded = expand(spec);

  // Planned on a read-only connection: a conflict is found without writing anything.
  std::optional<db::SweepRow> row;
  std::unordered_set<std::string> present;
  const bool have_db = std::filesystem::exists(db_path);
  std::optional<db::Connection> ro;
  if (have_db) {
    ro.emplace(db::Connection::open(db_path, db::OpenMode::read_only));
    // A foreign or damaged file is refused before anything of it is read as ours (a new, empty file
    // is fine: the write below claims it).
    if (db::classify_database(*ro) != db::DatabaseKind::fresh) db::require_ours_read_only(*ro);
    if (db::schema_version(*ro) > 0) row = db::find_sweep(*ro, spec.name);
    if (row) {
      for (const db::JobListRow& j : db::list_jobs(*ro, {row->id, std::nullopt})) present.insert(j.case_key);
    }
  }
  const auto all_present = [&present](const std::vector<JobSpec>& jobs) {
    return std::all_of(jobs.begin(), jobs.end(), [&](const JobSpec& j) { return present.count(j.case_key) > 0; });
  };
  Plan plan = plan_submit(std::move(spec), std::move(expanded), row, options, all_present);
  ro.reset();

  const db::SweepSpec record = to_sweep_record(plan.spec);
  SubmitReport rep;
  rep.sweep_name = plan.spec.name;
  rep.dry_run = options.dry_run;
  rep.appended = plan.appended;
  rep.ignored = plan.ignored;
  rep.spec_sha = plan.update && !plan.update->replace_spec ? row->spec_sha : record.spec_sha;
  rep.n_jobs = static_cast<std::int64_t>(plan.jobs.size());
  rep.n_points = point_count(plan.spec);
  {
    std::set<std::string> seen;
    for (const JobSpec& j : plan.jobs) {
      rep.cases.push_back({j.axes, j.seed, j.case_key, present.count(j.case_key) > 0});
      for (const std::string& w : j.warnings) {
        std::string line = j.axes.dump() + ": " + w;
        if (seen.insert(line).second) rep.warnings.push_back(std::move(line));
      }
    }
  }
  if (options.dry_run) {
    rep.sweep_created = !row.has_value();
    if (row) rep.sweep_id = row->id;
    for (const JobSpec& j : plan.jobs) rep.n_existing += present.count(j.case_key) ? 1 : 0;
    rep.n_new = rep.n_jobs - rep.n_existing;
    return rep;
  }
  std::vector<db::NewJob> jobs;
  jobs.reserve(plan.jobs.size());
  for (const JobSpec& j : plan.jobs) jobs.push_back(to_new_job(j));
  db::Connection c = db::Connection::open(db_path);
  db::migrate(c);
  db::SubmitResult res;
  try {
    res = db::insert_sweep(c, record, jobs, clock.now_s(), plan.update, settle_records(plan.jobs));
  } catch (const db::SweepConflictError& e) {
    throw one_problem("/name", e.what());
  }
  rep.sweep_id = res.sweep_id;
  rep.sweep_created = res.sweep_created;
  rep.n_new = res.n_new;
  rep.n_existing = res.n_existing;
  return rep;
}

SubmitReport submit_sweep(const nlohmann::json& document, const std::filesystem::path& base_dir,
                          const std::string& db_path, bool dry_run, const Clock& clock) {
  SubmitOptions options;
  options.dry_run = dry_run;
  return submit_sweep(document, base_dir, db_path, options, clock);
}

SubmitReport submit_sweep_file(const std::filesystem::path& sweep_file, const std::string& db_path,
                               const SubmitOptions& options, const Clock& clock) {
  const nlohmann::json doc = parse_json_text(read_input_file(sweep_file, "sweep", kMaxJsonInputBytes));
  return submit_sweep(doc, sweep_file.parent_path(), db_path, options, clock);
}

SubmitReport submit_sweep_file(const std::filesystem::path& sweep_file, const std::string& db_path, bool dry_run,
                               const Clock& clock) {
  SubmitOptions options;
  options.dry_run = dry_run;
  return submit_sweep_file(sweep_file, db_path, options, clock);
}

}  // namespace sievebench::jobs
