#include "jobs/execution/slurm/slurm_backend.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "db/backend_store.h"
#include "db/job_queue.h"
#include "db/settle_store.h"
#include "jobs/io/atomic_file.h"
#include "jobs/documents/convert.h"
#include "jobs/execution/attempt.h"
#include "jobs/io/input_file.h"
#include "jobs/io/json_text.h"
#include "jobs/execution/slurm/manifest.h"

namespace sievebench::jobs::slurm {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kBatchFormatVersion = 1;
constexpr double kUnknownLimitTaskTime_s = 24.0 * 3600.0;
constexpr double kTaskTimeMargin_s = 120.0;
constexpr const char* kBatchFileName = "batch.json";

std::string host_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "localhost";
  return host;
}

// Single-quoted for sh: ' becomes '\''.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') {
      out += "'\\''";
    } else {
      out += ch;
    }
  }
  return out + "'";
}

std::string new_batch_id(double now, int counter) {
  std::ostringstream s;
  s << "sb-" << static_cast<long long>(now) << "-" << ::getpid() << "-" << counter;
  return s.str();
}

}  // namespace

double task_time_limit_s(const std::vector<std::optional<double>>& limits) {
  double sum = kTaskTimeMargin_s;
  for (const auto& l : limits) {
    if (!l) return kUnknownLimitTaskTime_s;
    sum += *l;
  }
  return sum;
}

int default_signal_ahead_s(double time_limit_s) {
  const double rounded_s = 60.0 * std::max(1.0, std::ceil(time_limit_s / 60.0 - 1e-9));
  return static_cast<int>(std::min(120.0, std::floor(rounded_s * 5.0 / 6.0)));
}

bool SlurmBackend::TaskSlot::resolved() const {
  return std::all_of(cases.begin(), cases.end(), [](const CaseSlot& c) { return c.resolved; });
}

std::string SlurmBackend::TaskSlot::label() const {
  return std::to_string(array_job_id) + "_" + std::to_string(array_task);
}

SlurmBackend::SlurmBackend(SlurmBackendOptions options, SlurmClient& client, const Clock& clock)
    : o_(std::move(options)), client_(client), clock_(clock), c_(db::Connection::open(o_.db_path)) {
  if (o_.shared_dir.empty() || !o_.shared_dir.is_absolute()) {
    throw std::invalid_argument("--shared-dir must be an absolute directory shared with the compute nodes (got '" +
                                o_.shared_dir.string() + "')");
  }
  if (o_.executable.empty()) throw std::invalid_argument("the sievebench executable for run-task is not known");
  if (o_.cases_per_task < 1) throw std::invalid_argument("--cases-per-task must be >= 1");
  if (o_.array_max < 0) throw std::invalid_argument("--array-max must be >= 0");
  if (!(o_.lease_s > 0)) throw std::invalid_argument("lease_s must be > 0");
}

int SlurmBackend::effective_array_max() {
  if (!cluster_max_array_) {
    try {
      cluster_max_array_ = client_.max_array_size();
    } catch (const std::exception& e) {
      cluster_max_array_ = 1001;  // Slurm's default MaxArraySize
      events_.push_back(std::string("cannot read MaxArraySize (using 1001): ") + e.what());
    }
  }
  return o_.array_max > 0 ? std::min(o_.array_max, *cluster_max_array_) : *cluster_max_array_;
}

void SlurmBackend::write_batch_file(const Batch& b) const {
  json arrays = json::array();
  for (const auto& a : b.arrays) arrays.push_back({{"array_job_id", a.array_job_id}, {"offset", a.offset}, {"count", a.count}});
  json tasks = json::array();
  for (const auto& t : b.tasks) {
    json cases = json::array();
    for (const auto& c : t.cases) {
      cases.push_back({{"job_id", c.job.value}, {"attempt", c.attempt}, {"case_key", c.case_key}, {"seed", c.seed}});
    }
    tasks.push_back({{"index", t.index}, {"array_job_id", t.array_job_id}, {"array_task", t.array_task},
                     {"cases", cases}});
  }
  const json doc = {{"format_version", kBatchFormatVersion}, {"batch_id", b.id},      {"worker_id", b.worker_id},
                    {"submitted_at_s", b.submitted_at},     {"arrays", arrays},     {"tasks", tasks}};
  write_file_atomic(b.dir / kBatchFileName, doc.dump(1) + "\n");
}

std::string SlurmBackend::submit(const ExecutionRequest& request) {
  auto id = submit_ready(request);
  if (!id) throw std::runtime_error("no queued job is ready to run");
  return *id;
}

std::optional<std::string> SlurmBackend::submit_ready(const ExecutionRequest& request) {
  const double now = clock_.now_s();
  Batch b;
  b.id = new_batch_id(now, ++counter_);
  b.worker_id = "slurm:" + b.id;
  b.dir = o_.shared_dir / b.id;
  b.submitted_at = now;
  db::WorkerInfo who;
  who.worker_id = b.worker_id;
  who.backend = "slurm";
  who.host = host_name();

  // Shared settles run on local workers only (db::claim_next leaves their jobs queued): say so
  // instead of leaving those jobs waiting.
  if (const std::int64_t n = db::count_shared_settle_jobs(c_, db::JobState::queued); n > 0) {
    throw SharedSettleUnsupported(std::string(kSharedSettleUnsupported) + " (" + std::to_string(n) +
                             " queued jobs start from a shared bed: run them with `sievebench work` on the "
                             "local backend)");
  }
  std::vector<db::ClaimedJob> jobs;
  while (request.max_jobs <= 0 || static_cast<std::int64_t>(jobs.size()) < request.max_jobs) {
    auto job = db::claim_next(c_, who, o_.lease_s, now);
    if (!job) break;
    jobs.push_back(std::move(*job));
  }
  if (jobs.empty()) return std::nullopt;
  claimed_ += static_cast<std::int64_t>(jobs.size());

  // Jobs that cannot be handed to Slurm (their file cannot be written, sbatch refuses) are failed
  // right away as error (retried while attempts remain), so that no claimed job waits for its lease.
  auto fail_jobs = [&](const std::vector<const db::ClaimedJob*>& which, const std::string& message) {
    db::FailureReport r;
    r.failure_class = db::FailureClass::error;
    r.message = message;
    r.retryable = db::default_retryable(r.failure_class);
    r.retry_delay_s = o_.retry_delay_s;
    for (const db::ClaimedJob* j : which) db::fail(c_, j->id, j->attempt, b.worker_id, r, clock_.now_s());
  };

  std::vector<const db::ClaimedJob*> all;
  for (const auto& j : jobs) all.push_back(&j);
  const fs::path manifests = b.dir / "manifests";
  const fs::path results = b.dir / "results";
  const fs::path logs = b.dir / "logs";
  std::vector<double> limits;
  try {
    fs::create_directories(manifests);
    fs::create_directories(results);
    fs::create_directories(logs);
    for (std::size_t first = 0; first < jobs.size(); first += static_cast<std::size_t>(o_.cases_per_task)) {
      const std::size_t last = std::min(jobs.size(), first + static_cast<std::size_t>(o_.cases_per_task));
      TaskManifest m;
      m.batch_id = b.id;
      m.task_index = static_cast<int>(b.tasks.size());
      m.result_dir = (fs::path(b.id) / "results").string();
      std::vector<std::optional<double>> case_limits;
      for (std::size_t i = first; i < last; ++i) case_limits.push_back(jobs[i].time_limit_s);
      const double limit = o_.time_limit_s ? *o_.time_limit_s : task_time_limit_s(case_limits);
      limits.push_back(limit);
      TaskSlot slot;
      slot.index = m.task_index;
      for (std::size_t i = first; i < last; ++i) {
        const db::ClaimedJob& j = jobs[i];
        m.cases.push_back({j.id.value, j.attempt, j.case_key, j.time_limit_s.value_or(limit), json::parse(j.params_json)});
        slot.cases.push_back({j.id, j.attempt, j.case_key, j.seed, false});
      }
      write_manifest(manifests / manifest_file_name(m.task_index), m);
      b.tasks.push_back(std::move(slot));
    }
    // The batch shell becomes run-task (exec), so --signal=B:USR1 reaches it directly. $1 = the
    // array's offset in the batch: task index = offset + SLURM_ARRAY_TASK_ID.
    const std::string script = "#!/bin/sh\n# Generated by `sievebench work --backend slurm` for batch " + b.id +
                               ".\nexec " + shell_quote(o_.executable) + " run-task --shared-dir " +
                               shell_quote(o_.shared_dir.string()) + " " + shell_quote((manifests / "task_").string()) +
                               "\"$(($1 + SLURM_ARRAY_TASK_ID))\".json\n";
    write_file_atomic(b.dir / "task.sh", script);
    fs::permissions(b.dir / "task.sh", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                           fs::perms::others_read | fs::perms::others_exec);
    write_batch_file(b);
  } catch (const std::exception& e) {
    fail_jobs(all, "cannot write the task files of batch " + b.id + ": " + e.what());
    throw std::runtime_error("cannot write the task files of batch " + b.id + " in " + b.dir.string() + ": " +
                             e.what());
  }

  const int per_array = effective_array_max();
  int submitted_tasks = 0;
  std::string last_error;
  // Tasks of one sbatch call share one --time: consecutive tasks with the same limit form a chunk.
  std::size_t start = 0;
  while (start < b.tasks.size()) {
    std::size_t end = start + 1;
    while (end < b.tasks.size() && end - start < static_cast<std::size_t>(per_array) && limits[end] == limits[start]) ++end;
    const int offset = static_cast<int>(start), count = static_cast<int>(end - start);
    SbatchRequest rq;
    rq.script_path = (b.dir / "task.sh").string();
    rq.script_args = {std::to_string(offset)};
    rq.job_name = b.id;
    rq.partition = o_.partition;
    rq.array = {0, count - 1, 0};
    rq.time_limit_s = limits[start];
    rq.signal_ahead_s = o_.signal_ahead_s ? *o_.signal_ahead_s : default_signal_ahead_s(limits[start]);
    rq.output_path = (logs / "%A_%a.out").string();
    rq.error_path = (logs / "%A_%a.err").string();
    rq.working_dir = b.dir.string();
    rq.extra_args = o_.sbatch_args;
    try {
      const std::int64_t array_id = client_.submit(rq);
      b.arrays.push_back({array_id, offset, count});
      for (int k = 0; k < count; ++k) {
        TaskSlot& t = b.tasks[static_cast<std::size_t>(offset + k)];
        t.array_job_id = array_id;
        t.array_task = k;
        for (const CaseSlot& c : t.cases) db::set_external_id(c_, c.job, c.attempt, b.worker_id, t.label());
      }
      submitted_tasks += count;
      std::ostringstream ev;
      ev << "batch " << b.id << ": array " << array_id << " = tasks " << offset << ".." << (offset + count - 1)
         << " (--time " << format_time_limit(limits[start]) << ", warning " << rq.signal_ahead_s << " s ahead)";
      events_.push_back(ev.str());
    } catch (const std::exception& e) {
      last_error = e.what();
      std::vector<const db::ClaimedJob*> chunk_jobs;
      for (std::size_t t = start; t < end; ++t) {
        for (CaseSlot& c : b.tasks[t].cases) {
          c.resolved = true;
          for (const auto& j : jobs) {
            if (j.id == c.job) chunk_jobs.push_back(&j);
          }
        }
      }
      fail_jobs(chunk_jobs, "sbatch failed: " + last_error);
      events_.push_back("batch " + b.id + ": sbatch failed for tasks " + std::to_string(offset) + ".." +
                        std::to_string(offset + count - 1) + ": " + last_error);
    }
    start = end;
  }
  write_batch_file(b);
  if (submitted_tasks == 0) throw std::runtime_error("sbatch failed: " + last_error);
  const std::string id = b.id;
  batches_.emplace(id, std::move(b));
  return id;
}

void SlurmBackend::ingest_result(Batch& b, CaseSlot& c, const CaseResult& r, double now) {
  c.resolved = true;
  if (r.job_id != c.job.value) {
    record_failure(b, c, db::FailureClass::missing_result,
                   "result file names job " + std::to_string(r.job_id) + " instead of " + std::to_string(c.job.value),
                   std::nullopt, std::nullopt, now);
    return;
  }
  const RunProvenance prov{c.case_key, static_cast<std::uint64_t>(c.seed), b.worker_id, r.solver};
  db::RunRecord record = attempt_run_record(r.run, prov, r.resolution);
  record.git_hash = r.solver_git_hash;  // the build that ran the case, not the service's
  const std::string who = "job " + std::to_string(c.job.value) + " attempt " + std::to_string(c.attempt);
  const StoredAttempt stored = store_attempt(c_, AttemptFence{c.job, c.attempt, b.worker_id}, record, now);
  if (!stored.run) {
    ++b.stale;
    events_.push_back(who + ": result discarded (the job was cancelled or its lease expired)");
    return;
  }
  ++b.done;
  // Fitting takes time (seconds per run for every model): the batch's other leases are renewed
  // after each one, so that a poll that ingests many results cannot let them expire.
  db::renew_leases(c_, b.worker_id, o_.lease_s, clock_.now_s());
  events_.push_back(who + " done, " + std::to_string(stored.n_fits) + " fits" +
                    (stored.fit_error.empty() ? std::string() : " (" + stored.fit_error + ")"));
}

void SlurmBackend::record_failure(Batch& b, CaseSlot& c, db::FailureClass cls, const std::string& message,
                                  std::optional<int> exit_code, std::optional<int> signal, double now,
                                  std::optional<bool> retryable) {
  c.resolved = true;
  db::FailureReport r;
  r.failure_class = cls;
  r.message = message;
  r.exit_code = exit_code;
  r.signal = signal;
  r.retryable = retryable.value_or(db::default_retryable(cls));
  r.retry_delay_s = o_.retry_delay_s;
  const auto state = db::fail(c_, c.job, c.attempt, b.worker_id, r, now);
  if (!state) {
    ++b.stale;
    return;
  }
  ++b.failed;
  b.failed_jobs.push_back(c.job);
  events_.push_back("job " + std::to_string(c.job.value) + " attempt " + std::to_string(c.attempt) + " failed (" +
                    std::string(db::to_string(cls)) + (*state == db::JobState::queued ? ", requeued" : "") +
                    "): " + message);
}

void SlurmBackend::resolve_task(Batch& b, TaskSlot& t, const std::optional<TaskRecord>& rec, double now) {
  const bool active = rec && !is_terminal(rec->state);
  if (active && rec->state == SlurmState::pending) return;  // nothing can have been written yet
  std::optional<TaskVerdict> verdict;
  if (rec && !active) {
    verdict = classify(*rec);
    if (verdict->kind != TaskVerdict::Kind::finished) b.all_completed = false;
  }
  const fs::path results = b.dir / "results";
  for (CaseSlot& c : t.cases) {
    if (c.resolved) continue;
    ResultRead read;
    try {
      read = read_case_result(results, c.case_key, c.attempt);
    } catch (const std::exception& e) {
      read.status = ResultStatus::corrupt;
      read.message = e.what();
    }
    if (read.status == ResultStatus::ok) {
      ingest_result(b, c, *read.result, now);
      continue;
    }
    if (read.status == ResultStatus::recorded_failure) {
      const RecordedFailure& f = *read.failure;
      // The task's own message, unchanged: the same case gives the same reason on both backends
      // (the attempt row carries the Slurm task id).
      record_failure(b, c, f.failure_class, f.message, std::nullopt, std::nullopt, now, f.retryable);
      continue;
    }
    if (!verdict) continue;  // still running (or not yet known): its file may still come
    const CaseOutcome out = resolve_case(*verdict, false, read.message);
    const db::FailureClass cls = out.failure.value_or(db::FailureClass::missing_result);
    std::optional<int> exit_code, signal;
    if (rec->exit_code != 0) exit_code = rec->exit_code;
    if (rec->signal != 0) signal = rec->signal;
    record_failure(b, c, cls, std::string(to_string(cls)) + ": " + out.message, exit_code, signal, now);
  }
}

std::vector<ExecutionStatus> SlurmBackend::poll(const std::vector<std::string>& batch_ids) {
  const double now = clock_.now_s();
  std::vector<std::int64_t> arrays;
  double since = now;
  for (const std::string& id : batch_ids) {
    const auto it = batches_.find(id);
    if (it == batches_.end()) continue;
    for (const auto& t : it->second.tasks) {
      if (!t.resolved() && t.array_job_id != 0) arrays.push_back(t.array_job_id);
    }
    since = std::min(since, it->second.submitted_at);
  }
  std::sort(arrays.begin(), arrays.end());
  arrays.erase(std::unique(arrays.begin(), arrays.end()), arrays.end());

  std::vector<TaskRecord> active, finished;
  bool state_known = true;
  try {
    active = client_.active(arrays);
    finished = latest_per_task(client_.finished(arrays, since));
    if (!client_.last_problem().empty()) events_.push_back(client_.last_problem());
  } catch (const std::exception& e) {
    // Never conclude anything from a failed query: results are still ingested, states wait.
    state_known = false;
    events_.push_back(std::string("cannot query Slurm: ") + e.what());
  }
  std::map<std::int64_t, std::vector<TaskRecord>> shown;

  std::vector<ExecutionStatus> out;
  for (const std::string& id : batch_ids) {
    const auto it = batches_.find(id);
    if (it == batches_.end()) {
      out.push_back({id, ExecutionState::failed, std::nullopt, std::nullopt, "unknown batch", {}});
      continue;
    }
    Batch& b = it->second;
    for (TaskSlot& t : b.tasks) {
      if (t.resolved() || t.array_job_id == 0) continue;
      std::optional<TaskRecord> rec;
      if (state_known) {
        const auto a = find_task(active, t.array_job_id, t.array_task);
        if (a && !is_terminal(a->state)) {
          rec = a;
        } else {
          const int n = [&] {
            for (const auto& chunk : b.arrays) {
              if (chunk.array_job_id == t.array_job_id) return chunk.count;
            }
            return t.array_task + 1;
          }();
          rec = tasks_of_array(finished, t.array_job_id, n)[static_cast<std::size_t>(t.array_task)];
          if (!rec) {
            if (!shown.count(t.array_job_id)) shown[t.array_job_id] = client_.shown(t.array_job_id);
            const auto s = tasks_of_array(shown[t.array_job_id], t.array_job_id, n)[static_cast<std::size_t>(t.array_task)];
            if (s && is_terminal(s->state)) rec = s;
          }
        }
      }
      resolve_task(b, t, rec, now);
      if (t.resolved()) continue;
      if (state_known && !rec) {
        if (!t.unknown_since) t.unknown_since = now;
        if (now - *t.unknown_since > o_.lost_grace_s) {
          for (CaseSlot& c : t.cases) {
            if (c.resolved) continue;
            record_failure(b, c, db::FailureClass::missing_result,
                           "lost: Slurm task " + t.label() + " is known to neither squeue, sacct/jobcomp nor scontrol "
                           "for " + std::to_string(static_cast<int>(now - *t.unknown_since)) + " s and left no result",
                           std::nullopt, std::nullopt, now);
          }
          b.all_completed = false;
        }
      } else {
        t.unknown_since.reset();
      }
    }
    const bool open = std::any_of(b.tasks.begin(), b.tasks.end(), [](const TaskSlot& t) { return !t.resolved(); });
    ExecutionStatus st;
    st.external_id = b.id;
    if (open) {
      db::renew_leases(c_, b.worker_id, o_.lease_s, now);
      st.state = ExecutionState::running;
    } else {
      st.state = b.cancelled ? ExecutionState::cancelled
                 : (b.failed == 0 && b.all_completed) ? ExecutionState::finished
                                                      : ExecutionState::failed;
      st.failed_jobs = b.failed_jobs;
    }
    std::ostringstream msg;
    msg << "batch " << b.id << ": " << b.done << " done, " << b.failed << " failed";
    if (b.stale) msg << ", " << b.stale << " discarded";
    st.message = msg.str();
    out.push_back(std::move(st));
  }
  for (const auto& st : out) {
    if (st.state != ExecutionState::running) batches_.erase(st.external_id);
  }
  return out;
}

void SlurmBackend::cancel(const std::vector<std::string>& batch_ids, bool /*force*/) {
  std::vector<std::string> labels;
  for (const std::string& id : batch_ids) {
    const auto it = batches_.find(id);
    if (it == batches_.end()) continue;
    it->second.cancelled = true;
    for (const auto& a : it->second.arrays) labels.push_back(std::to_string(a.array_job_id));
  }
  client_.cancel(labels);
}

std::vector<std::string> SlurmBackend::adopt() {
  std::map<std::string, std::set<std::pair<std::int64_t, int>>> open;  // worker id -> (job, attempt)
  std::set<std::string> alive;  // batches whose driver renewed a lease within lease_s / 2
  const double now = clock_.now_s();
  for (const db::OpenAttempt& a : db::open_attempts(c_, "slurm")) {
    if (a.worker_id.rfind("slurm:", 0) != 0) continue;
    open[a.worker_id].insert({a.job.value, a.attempt});
    if (a.heartbeat_at && now - *a.heartbeat_at < o_.lease_s / 2.0) alive.insert(a.worker_id);
  }
  for (const std::string& w : alive) open.erase(w);
  std::vector<std::string> adopted;
  for (const auto& [worker_id, attempts] : open) {
    const std::string id = worker_id.substr(6);
    if (batches_.count(id) || id.empty() || id.find('/') != std::string::npos) continue;
    const fs::path dir = o_.shared_dir / id;
    try {
      const fs::path file = dir / kBatchFileName;
      const std::optional<std::string> text = read_input_file_if_exists(file, "batch file", kMaxSharedFileBytes);
      if (!text) continue;  // another shared directory's batch: its leases expire unless that driver returns
      const json doc = parse_json_file_text(*text, file.string());
      if (doc.at("format_version").get<int>() != kBatchFormatVersion) continue;
      Batch b;
      b.id = id;
      b.worker_id = worker_id;
      b.dir = dir;
      b.submitted_at = doc.at("submitted_at_s").get<double>();
      for (const auto& a : doc.at("arrays")) {
        b.arrays.push_back(
            {a.at("array_job_id").get<std::int64_t>(), a.at("offset").get<int>(), a.at("count").get<int>()});
      }
      for (const auto& t : doc.at("tasks")) {
        TaskSlot slot;
        slot.index = t.at("index").get<int>();
        slot.array_job_id = t.at("array_job_id").get<std::int64_t>();
        slot.array_task = t.at("array_task").get<int>();
        for (const auto& c : t.at("cases")) {
          CaseSlot cs{db::JobId{c.at("job_id").get<std::int64_t>()}, c.at("attempt").get<int>(),
                      c.at("case_key").get<std::string>(), c.at("seed").get<std::int64_t>(), false};
          cs.resolved = slot.array_job_id == 0 || !attempts.count({cs.job.value, cs.attempt});
          slot.cases.push_back(std::move(cs));
        }
        b.tasks.push_back(std::move(slot));
      }
      db::renew_leases(c_, worker_id, o_.lease_s, clock_.now_s());
      events_.push_back("adopted batch " + id + " (" + std::to_string(attempts.size()) + " open attempts)");
      batches_.emplace(id, std::move(b));
      adopted.push_back(id);
    } catch (const std::exception& e) {
      events_.push_back("cannot adopt batch " + id + ": " + e.what());
    }
  }
  return adopted;
}

std::vector<std::string> SlurmBackend::take_events() {
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

}  // namespace sievebench::jobs::slurm
