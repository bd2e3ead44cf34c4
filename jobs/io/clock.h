// Time source of the queue service: REAL Unix seconds, the unit of every `*_at`, `leased_until` and
// `run_after` column (db/records.h). Passed into every db call so tests can expire leases and hit
// time limits without sleeping.
#pragma once

#include <chrono>

namespace sievebench::jobs {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds since 1970-01-01T00:00:00Z (fractional).
  virtual double now_s() const = 0;
};

// Wall clock (std::chrono::system_clock). Not monotonic: a clock step moves leases with it, which
// the lease margin (lease_s, heartbeat every lease_s / 3) absorbs for ordinary NTP slews.
class SystemClock final : public Clock {
 public:
  double now_s() const override {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }
};

// Manually driven clock for tests: time moves only by set()/advance(). Not thread-safe.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(double start_s = 1.0e9) : now_(start_s) {}
  double now_s() const override { return now_; }
  void set(double t_s) { now_ = t_s; }
  void advance(double dt_s) { now_ += dt_s; }

 private:
  double now_;
};

}  // namespace sievebench::jobs
