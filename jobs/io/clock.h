// Time source of the queue service: REAL Unix seconds, the unit of every `*_at`, `leased_until` and
// `run_after` column (db/records.h). Passed into every db call so tests can expire leases and hit
// time limits without sleeping.
#pragma once

#include <chrono>
#include <cmath>
#include <ctime>
#include <string>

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

// Unix seconds as ISO 8601 UTC to the second, e.g. "2026-12-17T13:52:04Z" (the fraction is
// truncated towards the past); "" if not finite or not representable. Every time a person reads
// (`show`, the HTML report) is written this way.
inline std::string iso_utc(double unix_s) {
  if (!std::isfinite(unix_s)) return {};
  const std::time_t t = static_cast<std::time_t>(std::floor(unix_s));
  std::tm tm{};
  if (!gmtime_r(&t, &tm)) return {};
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace sievebench::jobs
