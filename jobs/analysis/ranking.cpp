#include "jobs/analysis/ranking.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/report_queries.h"
#include "db/result_store.h"
#include "fitting/model_registry.h"
#include "db/job_listing.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/io/json_reader.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

bool axis_matches(const std::string& pointer, const std::string& by) {
  if (pointer == by) return true;
  return by.find('/') == std::string::npos && pointer.size() > by.size() &&
         pointer.compare(pointer.size() - by.size(), by.size(), by) == 0 &&
         pointer[pointer.size() - by.size() - 1] == '/';
}

// The axes matching --by (pointer or last token); std::runtime_error listing the swept ones if none.
std::vector<std::string> select_axes(const std::vector<std::string>& axes, const std::string& by) {
  std::vector<std::string> keep;
  for (const auto& a : axes)
    if (axis_matches(a, by)) keep.push_back(a);
  if (keep.empty()) {
    std::string known;
    for (const auto& a : axes) known += (known.empty() ? "" : ", ") + a;
    throw std::runtime_error("--by: '" + by + "' is not a swept parameter of the ranked runs (swept: " +
                             (known.empty() ? std::string("none") : known) + ")");
  }
  return keep;
}

// Breakdown order of axis values: numbers ascending, then the rest by JSON text.
std::tuple<bool, double, std::string> value_order(const json& v) {
  return std::make_tuple(!v.is_number(), v.is_number() ? v.get<double>() : 0.0, v.dump());
}

std::string value_text(const json& v) { return v.is_number() ? number_text(v.get<double>()) : v.dump(); }

// Joint fits compare against other data than their scope's single-curve fits: count, don't rank.
void unrank_joint(fitting::FitResult& f, bool joint) {
  if (joint) f.window_limited = true;
}

db::SweepId sweep_by_name_or_id(db::Connection& c, const std::string& name_or_id, const std::string& db_path) {
  std::optional<db::SweepRow> s = db::find_sweep(c, name_or_id);
  if (!s && name_or_id.find_first_not_of("0123456789") == std::string::npos) {
    s = db::get_sweep(c, db::SweepId{std::stoll(name_or_id)});
  }
  if (!s) throw std::runtime_error("no sweep '" + name_or_id + "' in " + db_path);
  return s->id;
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
  // intervals: one comparison per (run, sieve interval), from interval_fits.
  const bool intervals = options.scope == RankScope::intervals;
  for (const db::FitRecord& rec : intervals ? db::list_interval_fits(c, ff) : db::list_fits(c, ff)) {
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
  if (!options.by.empty()) axes = select_axes(axes, options.by);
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
    std::stable_sort(members.begin(), members.end(),
                     [&](const auto& x, const auto& y) { return value_order(x.first) < value_order(y.first); });
    std::vector<fitting::RunFits> grouped;
    for (auto& m : members) grouped.push_back(std::move(m.second));
    r.by_parameter.push_back({axis, fitting::summarize_by_group(grouped)});
  }
  return r;
}

Ranking rank_database(const std::string& db_path, const std::string& sweep_name_or_id, RankingOptions options) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
  if (!sweep_name_or_id.empty()) options.sweep = sweep_by_name_or_id(c, sweep_name_or_id, db_path);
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

// ---- replicate-aware benchmark ----------------------------------------------------------------

namespace {

namespace st = fitting::stats;

double mse(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return fitting::kNaN;
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return s / static_cast<double>(n);
}

struct BlockScores {
  std::vector<double> score, in_sample;  // per model; NaN = failure
  double sigma = fitting::kNaN;
};

BlockScores score_block(const BlockData& b, std::size_t n_models, BenchmarkScore score) {
  BlockScores out;
  out.score.assign(n_models, fitting::kNaN);
  out.in_sample.assign(n_models, fitting::kNaN);
  out.sigma = st::noise_floor(b.observed).sigma;
  const std::size_t n = b.observed.size();
  std::vector<double> min_aicc(n, std::numeric_limits<double>::infinity());
  if (score == BenchmarkScore::aicc) {
    for (std::size_t m = 0; m < n_models; ++m)
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(b.fits[m][i].aicc)) min_aicc[i] = std::min(min_aicc[i], b.fits[m][i].aicc);
  }
  for (std::size_t m = 0; m < n_models; ++m) {
    const auto& f = b.fits[m];
    bool all = f.size() == n;
    for (std::size_t i = 0; all && i < n; ++i) all = f[i].evaluable;
    if (!all) continue;
    double own = 0.0;
    for (std::size_t i = 0; i < n; ++i) own += mse(f[i].predicted, b.observed[i]);
    out.in_sample[m] = std::sqrt(own / static_cast<double>(n));
    if (score == BenchmarkScore::cross_seed) {
      double s = 0.0;
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j)
          if (i != j) s += mse(f[i].predicted, b.observed[j]);
      out.score[m] = std::sqrt(s / static_cast<double>(n * (n - 1)));
    } else {
      double s = 0.0;
      bool ok = true;
      for (std::size_t i = 0; i < n; ++i) {
        ok = ok && std::isfinite(f[i].aicc);
        s += f[i].aicc - min_aicc[i];
      }
      if (ok) out.score[m] = s / static_cast<double>(n);
    }
  }
  return out;
}

std::string join_models(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i == 0 ? "" : i + 1 == v.size() ? " and " : ", ") + v[i];
  return s;
}

}  // namespace

Benchmark benchmark_blocks(const std::vector<std::string>& models, const std::vector<BlockData>& blocks,
                           const BenchmarkOptions& options) {
  Benchmark out;
  out.score = options.score == BenchmarkScore::cross_seed ? "cross_seed" : "aicc";
  const std::size_t k = models.size();
  const std::size_t min_seeds = options.score == BenchmarkScore::cross_seed ? 2 : 1;
  std::vector<std::vector<double>> ranks, paired;  // [block][model]
  std::vector<int> point_of_block;
  std::map<int, int> point_index, seeds_of_point;
  std::vector<std::vector<double>> score_of(k), in_sample_of(k), ratio_of(k);
  std::vector<int> failures(k, 0);
  double floor_ss = 0.0;
  int floor_n = 0;
  for (const BlockData& b : blocks) {
    if (b.observed.size() < min_seeds || k == 0) {
      ++out.n_skipped_blocks;
      continue;
    }
    const BlockScores bs = score_block(b, k, options.score);
    const auto nf = st::noise_floor(b.observed);
    out.noise.push_back({b.point, b.point_label, b.scope, b.curve, nf.n_seeds, nf.loo_rms, nf.loo_max, nf.sigma});
    if (std::isfinite(nf.sigma)) {
      floor_ss += nf.sigma * nf.sigma;
      ++floor_n;
    }
    ranks.push_back(st::block_ranks(bs.score));
    // Paired values for the post-hoc tests: error / noise floor (scale-free across blocks) when the
    // floor is known, else the score itself.
    std::vector<double> pv(k);
    for (std::size_t m = 0; m < k; ++m) {
      const bool scaled = options.score == BenchmarkScore::cross_seed && std::isfinite(bs.sigma) && bs.sigma > 0;
      pv[m] = scaled ? bs.score[m] / bs.sigma : bs.score[m];
      if (std::isnan(bs.score[m])) ++failures[m];
      score_of[m].push_back(bs.score[m]);
      in_sample_of[m].push_back(bs.in_sample[m]);
      ratio_of[m].push_back(std::isfinite(bs.sigma) && bs.sigma > 0 ? bs.score[m] / bs.sigma : fitting::kNaN);
    }
    paired.push_back(std::move(pv));
    auto [it, inserted] = point_index.emplace(b.point, static_cast<int>(point_index.size()));
    point_of_block.push_back(it->second);
    seeds_of_point[b.point] = static_cast<int>(b.observed.size());
  }
  out.n_blocks = static_cast<int>(ranks.size());
  out.n_points = static_cast<int>(point_index.size());
  for (const auto& [p, n] : seeds_of_point) out.n_seeds = out.n_seeds == 0 ? n : std::min(out.n_seeds, n);
  out.noise_floor = floor_n > 0 ? std::sqrt(floor_ss / floor_n) : fitting::kNaN;
  if (ranks.empty()) {
    out.verdict = "nothing to rank: " +
                  std::string(options.score == BenchmarkScore::cross_seed
                                  ? "the cross-seed error needs points with >= 2 seeds"
                                  : "no fits with a comparable AICc");
    out.too_few_points = true;
    return out;
  }

  const st::FriedmanResult fr = st::friedman(ranks);
  out.friedman_chi2 = fr.chi2;
  out.friedman_p = fr.p;
  out.iman_davenport_f = fr.iman_davenport_f;
  out.iman_davenport_p = fr.iman_davenport_p;
  out.nemenyi_cd = st::nemenyi_cd(static_cast<int>(k), out.n_blocks);
  const auto wins = st::block_wins(ranks);
  const st::BootstrapCi ci = st::cluster_bootstrap(ranks, wins, point_of_block, options.n_resamples, options.seed);

  // Pairwise Holm-corrected Wilcoxon signed-rank tests over blocks. A failure (NaN) is worse than any
  // value: it is replaced by a value above every finite one (two failures tie and drop out).
  double top = 0.0;
  for (const auto& row : paired)
    for (double v : row)
      if (std::isfinite(v)) top = std::max(top, std::abs(v));
  const double failed_value = 2.0 * top + 1.0;
  std::vector<std::vector<double>> col(k);
  for (const auto& row : paired)
    for (std::size_t m = 0; m < k; ++m) col[m].push_back(std::isfinite(row[m]) ? row[m] : failed_value);
  std::vector<double> raw;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = a + 1; b < k; ++b) {
      raw.push_back(st::wilcoxon_signed_rank(col[a], col[b]).p);
      pairs.emplace_back(a, b);
    }
  const std::vector<double> adj = st::holm_adjust(raw);
  std::vector<std::vector<double>> adj_p(k, std::vector<double>(k, 1.0));
  for (std::size_t i = 0; i < pairs.size(); ++i) adj_p[pairs[i].first][pairs[i].second] = adj_p[pairs[i].second][pairs[i].first] = adj[i];

  // The post-hoc groups only after the omnibus test rejects (Iman-Davenport, Demsar's recommendation).
  const bool omnibus = std::isfinite(fr.iman_davenport_p) && fr.iman_davenport_p <= options.alpha;
  st::Grouping g;
  if (omnibus) {
    g = st::group_models(fr.mean_ranks, adj_p, options.alpha);
  } else {
    g = st::group_models(fr.mean_ranks, std::vector<std::vector<double>>(k, std::vector<double>(k, 1.0)), options.alpha);
    g.group_p.assign(1, fr.iman_davenport_p);
  }
  for (std::size_t gi = 0; gi < static_cast<std::size_t>(g.n_groups); ++gi) out.groups.push_back({{}, g.group_p[gi]});
  for (int m : g.order) {
    const auto mi = static_cast<std::size_t>(m);
    ModelBenchmark mb;
    mb.model = models[mi];
    mb.n_blocks = out.n_blocks;
    mb.n_failures = failures[mi];
    mb.mean_rank = fr.mean_ranks[mi];
    mb.mean_rank_lo = ci.mean_rank_lo[mi];
    mb.mean_rank_hi = ci.mean_rank_hi[mi];
    double w = 0.0;
    for (const auto& row : wins) w += row[mi];
    mb.win_rate = w / static_cast<double>(wins.size());
    mb.win_rate_lo = ci.win_rate_lo[mi];
    mb.win_rate_hi = ci.win_rate_hi[mi];
    mb.in_sample_rmse = st::median(in_sample_of[mi]);
    if (options.score == BenchmarkScore::cross_seed) {
      mb.cross_seed_error = st::median(score_of[mi]);
      mb.error_over_noise_floor = st::median(ratio_of[mi]);
    } else {
      double s = 0.0;
      int n = 0;
      for (double v : score_of[mi])
        if (std::isfinite(v)) { s += v; ++n; }
      mb.mean_delta_aicc = n ? s / n : fitting::kNaN;
    }
    mb.group = g.group[mi];
    out.groups[static_cast<std::size_t>(mb.group)].models.push_back(mb.model);
    out.models.push_back(std::move(mb));
  }

  // Too few points: even a perfect separation over the points could not pass the Holm-corrected
  // exact Wilcoxon test (smallest two-sided p with n pairs = 2^(1-n), times the m comparisons).
  // Blocks of one point share its runs, so the points, not the blocks, count here.
  const double m_pairs = static_cast<double>(k * (k - 1) / 2);
  const double best_attainable = m_pairs * std::ldexp(1.0, 1 - out.n_points);
  out.too_few_points = k >= 2 && best_attainable > options.alpha;
  std::ostringstream v;
  v.precision(3);
  if (k < 2) {
    v << "only one model: nothing to compare";
  } else if (out.too_few_points) {
    v << "too few points (" << out.n_points << ") to conclude anything: with " << k << " models, " << m_pairs
      << " pairwise tests need >= " << static_cast<int>(std::ceil(1.0 + std::log2(m_pairs / options.alpha)))
      << " points before any difference can be significant at alpha = " << options.alpha
      << "; the groups below treat the " << out.n_blocks << " blocks as independent and are indicative only";
  } else if (!omnibus) {
    v << "no model is distinguishable from the others (Friedman/Iman-Davenport p = " << fr.iman_davenport_p << ")";
  } else {
    v << "the models differ (Friedman/Iman-Davenport p = " << fr.iman_davenport_p << "); best group: "
      << join_models(out.groups.front().models);
  }
  out.verdict = v.str();
  return out;
}

std::vector<ParameterSpread> parameter_spread(const std::vector<ParameterSample>& samples) {
  // (model, parameter) in first-appearance order -> (point, scope) -> values, SEs.
  std::vector<std::pair<std::string, std::string>> keys;
  std::map<std::pair<std::string, std::string>, std::map<std::pair<int, int>, std::pair<std::vector<double>, std::vector<double>>>> by;
  for (const ParameterSample& s : samples) {
    if (!std::isfinite(s.value)) continue;
    const auto key = std::make_pair(s.model, s.parameter);
    if (!by.count(key)) keys.push_back(key);
    auto& cell = by[key][{s.point, s.scope}];
    cell.first.push_back(s.value);
    cell.second.push_back(s.wald_se);
  }
  std::vector<ParameterSpread> out;
  for (const auto& key : keys) {
    std::vector<double> means, sds, ses;
    for (const auto& [block, vs] : by[key]) {
      const auto& x = vs.first;
      if (x.size() < 2) continue;
      const st::MeanSd ms = st::mean_sd(x);
      means.push_back(ms.mean);
      sds.push_back(ms.sd);
      ses.push_back(st::median(vs.second));
    }
    ParameterSpread p;
    p.model = key.first;
    p.parameter = key.second;
    p.n_blocks = static_cast<int>(means.size());
    if (p.n_blocks == 0) continue;
    p.mean = st::median(means);
    p.seed_sd = st::median(sds);
    p.median_wald_se = st::median(ses);
    p.sd_over_se = p.median_wald_se > 0 ? p.seed_sd / p.median_wald_se : fitting::kNaN;
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

// Linear interpolation of (t, y) at `at` (clamped to the ends).
std::vector<double> resample(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>& at) {
  std::vector<double> out;
  out.reserve(at.size());
  std::size_t j = 0;
  for (double x : at) {
    while (j + 1 < t.size() && t[j + 1] < x) ++j;
    if (j + 1 >= t.size() || x <= t[j]) {
      out.push_back(x <= t.front() ? y.front() : y.back());
    } else {
      const double f = (x - t[j]) / (t[j + 1] - t[j]);
      out.push_back(y[j] + f * (y[j + 1] - y[j]));
    }
  }
  return out;
}

struct RunData {
  std::int64_t run = 0;
  int point = 0;
  RunTarget target;
  std::map<int, std::vector<double>> observed;  // scope -> R on the run's own times
  std::map<int, std::vector<double>> times;
  std::map<std::string, std::map<int, fitting::FitResult>> fits;  // model -> record scope -> fit
};

bool evaluable(const fitting::FitResult& f) {
  if (!(fitting::usable(f.status) || f.status == fitting::FitStatus::poor_fit)) return false;
  if (f.params.empty()) return false;
  for (double v : f.params)
    if (!std::isfinite(v)) return false;
  return true;
}

// R(t) of a fit at the times `t` for curve `scope` of the run (joint fits: per class, and the
// undersize as the initial-mass-weighted sum of the class predictions).
std::optional<std::vector<double>> predict_curve(const fitting::ModelInfo& info, const fitting::FitResult& f,
                                                 const RunTarget& rt, int scope, const std::vector<double>& t) {
  const fitting::FitTarget& tg = rt.target;
  auto info_of = [&](const fitting::Curve& c) {
    fitting::CurveInfo ci;
    ci.diameter_m = c.diameter_m;
    if (tg.deck) {
      ci.aperture_m = tg.deck->aperture_m;
      ci.wire_width_m = tg.deck->wire_width_m;
    }
    return ci;
  };
  auto clamp01 = [](double v) { return std::clamp(v, 0.0, 1.0); };
  const std::vector<double> q = info.to_internal(f.params);  // once per curve, not per sample
  std::vector<double> out(t.size(), 0.0);
  if (info.joint && scope == db::kScopeAllUndersize) {
    double w0 = 0.0;
    for (std::size_t c = 0; c < tg.curves.size(); ++c) {
      if (rt.scopes[c] == db::kScopeAllUndersize || !std::isfinite(tg.curves[c].diameter_m)) continue;
      const double w = tg.curves[c].initial;
      w0 += w;
      const fitting::CurveInfo ci = info_of(tg.curves[c]);
      for (std::size_t i = 0; i < t.size(); ++i) out[i] += w * clamp01(info.predict_internal(q.data(), t[i], ci));
    }
    if (!(w0 > 0)) return std::nullopt;
    for (double& v : out) v /= w0;
    return out;
  }
  for (std::size_t c = 0; c < tg.curves.size(); ++c) {
    if (rt.scopes[c] != scope) continue;
    const fitting::CurveInfo ci = info_of(tg.curves[c]);
    for (std::size_t i = 0; i < t.size(); ++i) out[i] = clamp01(info.predict_internal(q.data(), t[i], ci));
    for (double v : out)
      if (!std::isfinite(v)) return std::nullopt;
    return out;
  }
  return std::nullopt;
}

std::string point_label_of(const json& axes) {
  std::string s;
  if (!axes.is_object()) return s;
  for (const auto& [k, v] : axes.items()) {
    const std::string leaf = k.substr(k.rfind('/') + 1);
    s += (s.empty() ? "" : " ") + leaf + "=" + value_text(v);
  }
  return s;
}

std::string curve_name(const RunTarget& rt, int scope) {
  for (std::size_t c = 0; c < rt.scopes.size(); ++c)
    if (rt.scopes[c] == scope) return scope == db::kScopeAllUndersize ? "undersize" : rt.target.curves[c].label;
  return std::to_string(scope);
}

struct Assembled {
  std::vector<std::string> models;
  std::vector<BlockData> blocks;
  std::vector<ParameterSample> samples;
  std::vector<json> point_axes;  // per point
  std::vector<std::string> point_sweep;  // per point: its sweep's name
  int n_runs = 0;
};

Assembled assemble(db::Connection& c, const BenchmarkOptions& options) {
  Assembled a;
  // --scope intervals: the blocks are (point, sieve interval), from the interval curves and their
  // fits (interval_fits; a joint fit under db::kIntervalJoint, which equals kScopeAllUndersize, so
  // the joint lookup below is the same).
  const bool intervals = options.scope == RankScope::intervals;
  static_assert(db::kIntervalJoint == db::kScopeAllUndersize);
  std::map<std::string, int> point_of_json;
  std::map<std::int64_t, RunData> runs;
  for (const db::RunPoint& rp : db::list_run_points(c, options.sweep)) {
    auto [it, inserted] = point_of_json.emplace(rp.point_json, static_cast<int>(point_of_json.size()));
    if (inserted) {
      a.point_axes.push_back(json::parse(rp.axes_json, nullptr, false));
      const std::optional<db::SweepRow> sw = db::get_sweep(c, rp.sweep);
      a.point_sweep.push_back(sw ? sw->name : std::to_string(rp.sweep.value));
    }
    RunData rd;
    rd.run = rp.run.value;
    rd.point = it->second;
    const auto deck = deck_geometry_from_scene(rp.params_json);
    rd.target = intervals ? interval_target(db::load_interval_curves(c, rp.run), deck)
                          : run_target(db::load_residual_curves(c, rp.run), deck);
    for (std::size_t i = 0; i < rd.target.target.curves.size(); ++i) {
      const fitting::Curve& cv = rd.target.target.curves[i];
      std::vector<double> r;
      for (double v : cv.remaining) r.push_back(cv.initial > 0 ? v / cv.initial : fitting::kNaN);
      rd.observed[rd.target.scopes[i]] = std::move(r);
      rd.times[rd.target.scopes[i]] = cv.t_s;
    }
    runs.emplace(rd.run, std::move(rd));
  }
  db::FitFilter ff;
  ff.sweep = options.sweep;
  std::set<std::string> seen_models;
  for (const db::FitRecord& rec : intervals ? db::list_interval_fits(c, ff) : db::list_fits(c, ff)) {
    auto it = runs.find(rec.run_id.value);
    if (it == runs.end()) continue;
    fitting::FitResult f = fit_result_from_record(rec);
    const fitting::ModelInfo* info = nullptr;
    try {
      info = &fitting::find_model(f.model);
    } catch (const std::invalid_argument&) {
      continue;  // a model this build does not know cannot be evaluated
    }
    if (options.score == BenchmarkScore::aicc && (info->joint || info->windowed)) continue;
    seen_models.insert(f.model);
    if (fitting::usable(f.status)) {
      for (std::size_t i = 0; i < f.params.size(); ++i)
        a.samples.push_back({it->second.point, rec.scope, f.model, f.param_names[i], f.params[i],
                             i < f.std_errors.size() ? f.std_errors[i] : fitting::kNaN});
    }
    it->second.fits[f.model][rec.scope] = std::move(f);
  }
  for (const fitting::ModelInfo& m : fitting::registry())
    if (seen_models.count(m.name)) a.models.push_back(m.name);
  a.n_runs = static_cast<int>(runs.size());

  // Blocks: (point, scope) with the runs of the point in run id order.
  std::map<std::pair<int, int>, std::vector<const RunData*>> members;
  for (const auto& [id, rd] : runs) {
    for (const auto& [scope, r] : rd.observed) {
      const bool undersize = scope == db::kScopeAllUndersize;
      if (options.scope == RankScope::undersize && !undersize) continue;
      if (options.scope == RankScope::classes && undersize) continue;
      members[{rd.point, scope}].push_back(&rd);
    }
  }
  for (const auto& [key, rds] : members) {
    BlockData b;
    b.point = key.first;
    b.scope = key.second;
    b.point_label = point_label_of(a.point_axes[static_cast<std::size_t>(b.point)]);
    // Points of several sweeps (different base scenes) are told apart by their sweep's name.
    if (std::adjacent_find(a.point_sweep.begin(), a.point_sweep.end(), std::not_equal_to<>()) != a.point_sweep.end())
      b.point_label = a.point_sweep[static_cast<std::size_t>(b.point)] + ": " + b.point_label;
    b.curve = curve_name(rds.front()->target, b.scope);
    // Common grid: the first seed's times up to the earliest end of any seed.
    double t_end = std::numeric_limits<double>::infinity();
    for (const RunData* rd : rds) t_end = std::min(t_end, rd->times.at(b.scope).back());
    std::vector<double> grid;
    for (double t : rds.front()->times.at(b.scope))
      if (t <= t_end) grid.push_back(t);
    if (grid.empty()) continue;
    for (const RunData* rd : rds) b.observed.push_back(resample(rd->times.at(b.scope), rd->observed.at(b.scope), grid));
    for (const std::string& m : a.models) {
      const fitting::ModelInfo& info = fitting::find_model(m);
      std::vector<SeedModelFit> per_seed;
      for (const RunData* rd : rds) {
        SeedModelFit sf;
        const auto mit = rd->fits.find(m);
        const int rec_scope = info.joint ? db::kScopeAllUndersize : b.scope;
        if (mit != rd->fits.end() && mit->second.count(rec_scope)) {
          const fitting::FitResult& f = mit->second.at(rec_scope);
          if (evaluable(f)) {
            if (auto p = predict_curve(info, f, rd->target, b.scope, grid)) {
              sf.evaluable = true;
              sf.predicted = std::move(*p);
            }
          }
          if (fitting::usable(f.status) && !info.joint && !info.windowed) sf.aicc = f.aicc;
        }
        per_seed.push_back(std::move(sf));
      }
      b.fits.push_back(std::move(per_seed));
    }
    a.blocks.push_back(std::move(b));
  }
  return a;
}

Benchmark benchmark_subset(const Assembled& a, const std::vector<bool>& keep_point, const BenchmarkOptions& options) {
  std::vector<BlockData> blocks;
  std::set<int> points;
  for (const BlockData& b : a.blocks)
    if (keep_point[static_cast<std::size_t>(b.point)]) {
      blocks.push_back(b);
      points.insert(b.point);
    }
  std::vector<ParameterSample> samples;
  for (const ParameterSample& s : a.samples)
    if (keep_point[static_cast<std::size_t>(s.point)]) samples.push_back(s);
  Benchmark out = benchmark_blocks(a.models, blocks, options);
  out.spread = parameter_spread(samples);
  return out;
}

}  // namespace

BenchmarkReport benchmark(db::Connection& c, const BenchmarkOptions& options) {
  const Assembled a = assemble(c, options);
  BenchmarkReport rep;
  const std::size_t n_points = a.point_axes.size();
  rep.overall = benchmark_subset(a, std::vector<bool>(n_points, true), options);
  rep.overall.n_runs = a.n_runs;
  if (!options.breakdown) return rep;
  std::set<std::string> seen;
  for (const json& ax : a.point_axes)
    if (ax.is_object())
      for (const auto& [k, v] : ax.items()) seen.insert(k);
  std::vector<std::string> axes(seen.begin(), seen.end());
  if (!options.by.empty()) axes = select_axes(axes, options.by);
  for (const std::string& axis : axes) {
    std::vector<std::pair<json, std::string>> values;  // distinct, numeric ascending
    for (const json& ax : a.point_axes) {
      if (!ax.is_object() || !ax.contains(axis)) continue;
      const std::string text = value_text(ax.at(axis));
      if (std::none_of(values.begin(), values.end(), [&](const auto& v) { return v.second == text; }))
        values.emplace_back(ax.at(axis), text);
    }
    std::stable_sort(values.begin(), values.end(),
                     [&](const auto& x, const auto& y) { return value_order(x.first) < value_order(y.first); });
    for (const auto& [v, text] : values) {
      std::vector<bool> keep(n_points, false);
      for (std::size_t p = 0; p < n_points; ++p) {
        const json& ax = a.point_axes[p];
        keep[p] = ax.is_object() && ax.contains(axis) && value_text(ax.at(axis)) == text;
      }
      BenchmarkOptions o = options;
      o.breakdown = false;
      rep.by_parameter.push_back({axis, text, benchmark_subset(a, keep, o)});
    }
  }
  return rep;
}

BenchmarkReport benchmark_database(const std::string& db_path, const std::string& sweep_name_or_id,
                                   BenchmarkOptions options) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
  if (!sweep_name_or_id.empty()) options.sweep = sweep_by_name_or_id(c, sweep_name_or_id, db_path);
  return benchmark(c, options);
}

std::vector<PointParameterSpread> point_parameter_spread(db::Connection& c, db::JobId job) {
  const std::vector<db::RunPoint> all = db::list_run_points(c);
  const auto self = std::find_if(all.begin(), all.end(), [&](const db::RunPoint& p) { return p.job.value == job.value; });
  std::vector<PointParameterSpread> out;
  if (self == all.end()) return out;
  // (scope, model, parameter) in first-appearance order -> values, SEs; this job's value.
  std::vector<std::tuple<int, std::string, std::string>> keys;
  std::map<std::tuple<int, std::string, std::string>, std::tuple<std::vector<double>, std::vector<double>, double>> by;
  for (const db::RunPoint& rp : all) {
    if (rp.point_json != self->point_json) continue;
    db::FitFilter ff;
    ff.run_id = rp.run;
    for (const db::FitRecord& rec : db::list_fits(c, ff)) {
      const fitting::FitResult f = fit_result_from_record(rec);
      if (!fitting::usable(f.status)) continue;
      for (std::size_t i = 0; i < f.params.size(); ++i) {
        if (!std::isfinite(f.params[i])) continue;
        const auto key = std::make_tuple(rec.scope, f.model, f.param_names[i]);
        auto [it, inserted] = by.emplace(key, std::make_tuple(std::vector<double>{}, std::vector<double>{}, fitting::kNaN));
        if (inserted) keys.push_back(key);
        std::get<0>(it->second).push_back(f.params[i]);
        std::get<1>(it->second).push_back(i < f.std_errors.size() ? f.std_errors[i] : fitting::kNaN);
        if (rp.job.value == job.value) std::get<2>(it->second) = f.params[i];
      }
    }
  }
  std::sort(keys.begin(), keys.end());
  for (const auto& key : keys) {
    const auto& [x, se, own] = by.at(key);
    PointParameterSpread p;
    p.scope = std::get<0>(key);
    p.model = std::get<1>(key);
    p.parameter = std::get<2>(key);
    p.n_seeds = static_cast<int>(x.size());
    p.this_run = own;
    const st::MeanSd ms = st::mean_sd(x);
    p.mean = ms.mean;
    p.seed_sd = ms.sd;
    p.median_wald_se = st::median(se);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<PointParameterSpread> point_parameter_spread(const std::string& db_path, db::JobId job) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
  return point_parameter_spread(c, job);
}

std::vector<std::string> best_group(const Benchmark& b) {
  return b.groups.empty() ? std::vector<std::string>{} : b.groups.front().models;
}

}  // namespace sievebench::jobs
