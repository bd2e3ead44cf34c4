// drive() over a scripted Backend: restarts, signal handling, max_jobs split.
#include "jobs/execution/pool.h"

#include <gtest/gtest.h>

#include <deque>
#include <map>

namespace sievebench::jobs {
namespace {

// Each submitted execution ends after `polls_until_end` polls with the next scripted state.
class ScriptedBackend final : public Backend {
 public:
  std::deque<ExecutionState> script;  // end state of each submitted execution, in submit order
  int polls_until_end = 2;
  std::vector<ExecutionRequest> submitted;
  std::vector<std::pair<std::vector<std::string>, bool>> cancels;
  bool end_on_cancel = true;

  std::string_view name() const override { return "scripted"; }
  std::string submit(const ExecutionRequest& r) override {
    submitted.push_back(r);
    const std::string id = "e" + std::to_string(submitted.size());
    State s;
    s.end = script.empty() ? ExecutionState::finished : script.front();
    if (!script.empty()) script.pop_front();
    s.left = polls_until_end;
    live[id] = s;
    return id;
  }
  std::vector<ExecutionStatus> poll(const std::vector<std::string>& ids) override {
    std::vector<ExecutionStatus> out;
    for (const auto& id : ids) {
      State& s = live.at(id);
      ExecutionStatus st;
      st.external_id = id;
      if (s.cancelled && end_on_cancel) {
        st.state = ExecutionState::cancelled;
      } else if (--s.left <= 0) {
        st.state = s.end;
        if (s.end == ExecutionState::failed) st.message = id + " died";
      }
      out.push_back(st);
    }
    return out;
  }
  void cancel(const std::vector<std::string>& ids, bool force) override {
    cancels.emplace_back(ids, force);
    for (const auto& id : ids) live.at(id).cancelled = true;
  }

 private:
  struct State {
    ExecutionState end = ExecutionState::finished;
    int left = 0;
    bool cancelled = false;
  };
  std::map<std::string, State> live;
};

PoolOptions fast(int n) {
  PoolOptions o;
  o.executions = n;
  o.poll_interval_s = 0.001;
  o.lease_s = 5.0;
  return o;
}

TEST(Pool, AllFinishNormally) {
  ScriptedBackend b;
  std::atomic<int> signals{0};
  const PoolSummary s = drive(b, fast(3), signals, [] { return true; });
  EXPECT_EQ(s.started, 3);
  EXPECT_EQ(s.finished, 3);
  EXPECT_EQ(s.restarted, 0);
  EXPECT_FALSE(s.interrupted);
  ASSERT_EQ(b.submitted.size(), 3u);
  EXPECT_DOUBLE_EQ(b.submitted[0].lease_s, 5.0);
}

TEST(Pool, FailedExecutionIsRestartedWhileWorkRemains) {
  ScriptedBackend b;
  b.script = {ExecutionState::failed, ExecutionState::finished, ExecutionState::finished};
  std::atomic<int> signals{0};
  const PoolSummary s = drive(b, fast(2), signals, [] { return true; });
  EXPECT_EQ(s.failed, 1);
  EXPECT_EQ(s.restarted, 1);
  EXPECT_EQ(s.started, 3);
  EXPECT_EQ(s.finished, 2);
  ASSERT_EQ(s.messages.size(), 1u);
  EXPECT_EQ(s.messages[0], "e1 died");
}

TEST(Pool, NoRestartWithoutWorkAndRestartBudgetIsFinite) {
  ScriptedBackend idle;
  idle.script = {ExecutionState::failed};
  std::atomic<int> signals{0};
  EXPECT_EQ(drive(idle, fast(1), signals, [] { return false; }).restarted, 0);

  ScriptedBackend crashing;
  crashing.script = std::deque<ExecutionState>(50, ExecutionState::failed);
  PoolOptions o = fast(2);
  o.max_restarts = 3;
  const PoolSummary s = drive(crashing, o, signals, [] { return true; });
  EXPECT_EQ(s.restarted, 3);
  EXPECT_EQ(s.failed, 5);
}

TEST(Pool, FirstSignalCancelsGracefullySecondForcefully) {
  ScriptedBackend b;
  b.polls_until_end = 1000000;
  b.end_on_cancel = false;
  std::atomic<int> signals{0};
  int ticks = 0;
  const PoolSummary s = drive(
      b, fast(2), signals, [] { return true; },
      [&] {
        ++ticks;
        if (ticks == 3) signals = 1;
        if (ticks == 6) signals = 2;
        if (ticks == 8) b.end_on_cancel = true;
      });
  EXPECT_TRUE(s.interrupted);
  ASSERT_EQ(b.cancels.size(), 2u);
  EXPECT_FALSE(b.cancels[0].second);
  EXPECT_TRUE(b.cancels[1].second);
  EXPECT_EQ(b.cancels[0].first.size(), 2u);
  EXPECT_EQ(s.cancelled, 2);
  EXPECT_EQ(s.restarted, 0);
}

TEST(Pool, MaxJobsIsSplitOverExecutions) {
  ScriptedBackend b;
  std::atomic<int> signals{0};
  PoolOptions o = fast(3);
  o.max_jobs = 7;
  drive(b, o, signals, [] { return true; });
  ASSERT_EQ(b.submitted.size(), 3u);
  EXPECT_EQ(b.submitted[0].max_jobs + b.submitted[1].max_jobs + b.submitted[2].max_jobs, 7);
  EXPECT_EQ(b.submitted[0].max_jobs, 3);
  EXPECT_EQ(b.submitted[2].max_jobs, 2);

  ScriptedBackend few;
  o.max_jobs = 1;
  drive(few, o, signals, [] { return true; });
  EXPECT_EQ(few.submitted.size(), 1u);  // no execution with a zero budget
}

}  // namespace
}  // namespace sievebench::jobs
