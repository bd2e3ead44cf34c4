#include "cli/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace sievebench::cli {

ProgressLine::ProgressLine(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressLine::~ProgressLine() { finish(); }

bool ProgressLine::is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

void ProgressLine::update(double fraction, const std::string& detail) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  fraction = std::isfinite(fraction) ? std::fmin(std::fmax(fraction, 0.0), 1.0) : 0.0;
  std::ostringstream line;
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(fraction * kWidth);
  line << '\r' << label_ << " [" << std::string(filled, '#') << std::string(kWidth - filled, '.')
       << "] " << static_cast<int>(fraction * 100.0) << "% ";
  if (fraction > 0.01) {
    line << "ETA " << static_cast<long>(elapsed_s * (1.0 - fraction) / fraction) << " s ";
  }
  line << detail << "\x1b[K";
  std::fputs(line.str().c_str(), stderr);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::finish() {
  if (enabled_ && drawn_) {
    std::fputs("\r\x1b[K", stderr);
    std::fflush(stderr);
    drawn_ = false;
  }
}

double queue_fraction(std::int64_t finished, std::int64_t todo, const std::vector<std::optional<double>>& running) {
  if (todo <= 0) return 1.0;
  double partial = 0.0;
  for (const std::optional<double>& p : running)
    if (p && std::isfinite(*p)) partial += std::fmin(std::fmax(*p, 0.0), 1.0);
  return std::fmin((static_cast<double>(finished) + partial) / static_cast<double>(todo), 1.0);
}

}  // namespace sievebench::cli
