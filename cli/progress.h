// Progress line with ETA for long commands, drawn on stderr only when stderr is a terminal.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sievebench::cli {

class ProgressLine {
 public:
  // `enabled` = draw at all (default: stderr is a TTY).
  explicit ProgressLine(std::string label, bool enabled = is_terminal());
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // fraction in [0, 1]; `detail` is shown after the bar. Redraws at most ~10 times a second.
  void update(double fraction, const std::string& detail = {});
  // Clears the line (called by the destructor).
  void finish();

  static bool is_terminal();
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

// Fraction of a queue's work done: (finished + sum of the running jobs' progress) / todo, where a
// job's progress is its stored fraction of steps done (settle + simulated time, jobs.progress, in
// [0, 1]; absent counts 0). `todo` = jobs to finish (finished included); 1 when nothing is to do.
double queue_fraction(std::int64_t finished, std::int64_t todo, const std::vector<std::optional<double>>& running);

}  // namespace sievebench::cli
