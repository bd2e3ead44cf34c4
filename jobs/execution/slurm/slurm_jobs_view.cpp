#include "jobs/execution/slurm/slurm_jobs_view.h"

#include <algorithm>
#include <map>
#include <set>

#include "jobs/execution/slurm/text_fields.h"

namespace sievebench::jobs::slurm {
namespace {

struct OpenSlurmAttempt {
  db::JobId job;
  std::string sweep;
  int attempt = 0;
  std::string external_id;
};

std::vector<OpenSlurmAttempt> open_slurm_attempts(Service& s, std::optional<db::SweepId> sweep) {
  std::vector<OpenSlurmAttempt> out;
  for (const db::RunningJob& r : s.running(sweep)) {
    const auto detail = s.job(r.id);
    if (!detail) continue;
    for (const db::AttemptRow& a : detail->attempts) {
      if (a.n != r.attempt || a.outcome != db::AttemptOutcome::running || a.backend != "slurm") continue;
      out.push_back({r.id, r.sweep_name, a.n, a.external_id.value_or("")});
    }
  }
  return out;
}

std::optional<std::pair<std::int64_t, int>> parse_label(const std::string& label) {
  const auto us = label.find('_');
  if (us == std::string::npos) return std::nullopt;
  const auto id = parse_int(std::string_view(label).substr(0, us));
  const auto task = parse_int(std::string_view(label).substr(us + 1));
  if (!id || !task) return std::nullopt;
  return std::make_pair(*id, static_cast<int>(*task));
}

}  // namespace

std::vector<SlurmRunningTask> slurm_running_tasks(Service& s, std::optional<db::SweepId> sweep, SlurmClient& client,
                                                  std::string& problem) {
  std::vector<SlurmRunningTask> out;
  std::set<std::int64_t> arrays;
  for (const OpenSlurmAttempt& a : open_slurm_attempts(s, sweep)) {
    out.push_back({a.job, a.sweep, a.attempt, a.external_id, "", ""});
    if (const auto l = parse_label(a.external_id)) arrays.insert(l->first);
  }
  if (arrays.empty()) return out;
  try {
    const auto active = client.active({arrays.begin(), arrays.end()});
    for (SlurmRunningTask& t : out) {
      const auto l = parse_label(t.slurm_job);
      if (!l) continue;
      if (const auto rec = find_task(active, l->first, l->second)) {
        t.state = std::string(to_string(rec->state));
        t.reason = rec->reason == "None" ? "" : rec->reason;
      }
    }
  } catch (const std::exception& e) {
    problem = e.what();
  }
  return out;
}

SlurmCancelReport cancel_with_scancel(Service& s, const db::CancelFilter& filter, SlurmClient& client) {
  std::set<std::string> candidates;
  const std::set<db::JobId> ids(filter.ids.begin(), filter.ids.end());
  for (const OpenSlurmAttempt& a : open_slurm_attempts(s, filter.sweep)) {
    if (!ids.empty() && !ids.count(a.job)) continue;
    if (!a.external_id.empty()) candidates.insert(a.external_id);
  }
  SlurmCancelReport rep;
  rep.cancelled = s.cancel(filter);
  for (const OpenSlurmAttempt& a : open_slurm_attempts(s, std::nullopt)) candidates.erase(a.external_id);
  rep.scancelled.assign(candidates.begin(), candidates.end());
  if (rep.scancelled.empty()) return rep;
  try {
    client.cancel(rep.scancelled);
  } catch (const std::exception& e) {
    rep.problem = e.what();
  }
  return rep;
}

}  // namespace sievebench::jobs::slurm
