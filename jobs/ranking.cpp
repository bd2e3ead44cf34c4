#include "jobs/ranking.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_listing.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "jobs/fit_stage.h"
#include "jobs/json_reader.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

bool axis_matches(const std::string& pointer, const std::string& by) {
  if (pointer == by) return true;
  return by.find('/') == std::string::npos && pointer.size() > by.size() &&
         pointer.compare(pointer.size() - by.size(), by.size(), by) == 0 &&
         pointer[pointer.size() - by.size() - 1] == '/';
}

std::string value_text(const json& v) { return v.is_number() ? number_text(v.get<double>()) : v.dump(); }

// Joint fits compare against other data than their scope's single-curve fits: count, don't rank.
void unrank_joint(fitting::FitResult& f, bool joint) {
  if (joint) f.window_limited = true;
}

}  // namespace

Ranking rank_comparisons(const std::vector<fitting::RunFits>& comparisons) {
  Ranking r;
  std::set<std::string> runs;
  for (const auto& c : comparisons) runs.insert(c.run_key.substr(0, c.run_key.find('/')));
  r.n_runs = static_cast<int>(runs.size());
  r.n_comparisons = static_cast<int>(comparisons.size());
  r.models = fitting::summarize_across_runs(comparisons);
  return r;
}

Ranking rank_results(const std::vector<fitting::FitResult>& fits) {
  std::map<int, fitting::RunFits> by_curve;
  for (fitting::FitResult f : fits) {
    fitting::RunFits& rf = by_curve[f.curve_index];
    rf.run_key = "csv/" + std::to_string(f.curve_index);
    unrank_joint(f, f.curve_index < 0);
    rf.fits.push_back(std::move(f));
  }
  std::vector<fitting::RunFits> comparisons;
  for (auto& [k, v] : by_curve) comparisons.push_back(std::move(v));
  Ranking r = rank_comparisons(comparisons);
  r.n_runs = 1;
  return r;
}

Ranking rank_stored_fits(db::Connection& c, const RankingOptions& options) {
  db::JobListFilter jf;
  jf.sweep = options.sweep;
  std::map<std::int64_t, json> axes_of_run;
  for (const db::JobListRow& j : db::list_jobs(c, jf)) {
    if (j.run_id) axes_of_run[j.run_id->value] = json::parse(j.axes_json, nullptr, false);
  }
  db::FitFilter ff;
  ff.sweep = options.sweep;
  // (run, scope) -> comparison, in run/scope order (list_fits is ordered so).
  std::vector<fitting::RunFits> comparisons;
  std::vector<std::int64_t> comparison_run;
  std::map<std::pair<std::int64_t, int>, std::size_t> index;
  for (const db::FitRecord& rec : db::list_fits(c, ff)) {
    const bool undersize = rec.scope == db::kScopeAllUndersize;
    if (options.scope == RankScope::undersize && !undersize) continue;
    if (options.scope == RankScope::classes && undersize) continue;
    const auto key = std::make_pair(rec.run_id.value, rec.scope);
    auto [it, inserted] = index.emplace(key, comparisons.size());
    if (inserted) {
      fitting::RunFits rf;
      rf.run_key = std::to_string(rec.run_id.value) + "/" + std::to_string(rec.scope);
      comparisons.push_back(std::move(rf));
      comparison_run.push_back(rec.run_id.value);
    }
    fitting::FitResult f = fit_result_from_record(rec);
    const json extra = json::parse(rec.extra_json, nullptr, false);
    unrank_joint(f, extra.is_object() && extra.value("joint", false));
    comparisons[it->second].fits.push_back(std::move(f));
  }
  Ranking r = rank_comparisons(comparisons);

  std::vector<std::string> axes;  // every axis pointer seen, sorted
  {
    std::set<std::string> seen;
    for (std::int64_t run : comparison_run) {
      const json& a = axes_of_run[run];
      if (a.is_object()) {
        for (const auto& [k, v] : a.items()) seen.insert(k);
      }
    }
    axes.assign(seen.begin(), seen.end());
  }
  if (!options.by.empty()) {
    std::vector<std::string> keep;
    for (const auto& a : axes) {
      if (axis_matches(a, options.by)) keep.push_back(a);
    }
    if (keep.empty()) {
      std::string known;
      for (const auto& a : axes) known += (known.empty() ? "" : ", ") + a;
      throw std::runtime_error("--by: '" + options.by + "' is not a swept parameter of the ranked runs (swept: " +
                               (known.empty() ? std::string("none") : known) + ")");
    }
    axes = keep;
  }
  for (const std::string& axis : axes) {
    // Comparisons whose run has this axis, grouped by its value; numeric groups ascending.
    std::vector<std::pair<json, fitting::RunFits>> members;
    for (std::size_t i = 0; i < comparisons.size(); ++i) {
      const json& a = axes_of_run[comparison_run[i]];
      if (!a.is_object() || !a.contains(axis)) continue;
      fitting::RunFits rf = comparisons[i];
      rf.group = value_text(a.at(axis));
      members.emplace_back(a.at(axis), std::move(rf));
    }
    const auto sort_key = [](const json& v) {
      return std::make_tuple(!v.is_number(), v.is_number() ? v.get<double>() : 0.0, v.dump());
    };
    std::stable_sort(members.begin(), members.end(),
                     [&](const auto& x, const auto& y) { return sort_key(x.first) < sort_key(y.first); });
    std::vector<fitting::RunFits> grouped;
    for (auto& m : members) grouped.push_back(std::move(m.second));
    r.by_parameter.push_back({axis, fitting::summarize_by_group(grouped)});
  }
  return r;
}

Ranking rank_database(const std::string& db_path, const std::string& sweep_name_or_id, RankingOptions options) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
  if (!sweep_name_or_id.empty()) {
    std::optional<db::SweepRow> s = db::find_sweep(c, sweep_name_or_id);
    if (!s && sweep_name_or_id.find_first_not_of("0123456789") == std::string::npos) {
      s = db::get_sweep(c, db::SweepId{std::stoll(sweep_name_or_id)});
    }
    if (!s) throw std::runtime_error("no sweep '" + sweep_name_or_id + "' in " + db_path);
    options.sweep = s->id;
  }
  return rank_stored_fits(c, options);
}

std::string best_model(const std::vector<fitting::ModelSummary>& models) {
  const fitting::ModelSummary* best = nullptr;
  for (const auto& m : models) {
    if (m.n_ranked == 0 || !std::isfinite(m.mean_rank)) continue;
    if (!best || m.mean_rank < best->mean_rank || (m.mean_rank == best->mean_rank && m.win_rate > best->win_rate)) {
      best = &m;
    }
  }
  return best ? best->model : std::string();
}

}  // namespace sievebench::jobs
