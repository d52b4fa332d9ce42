#include "bridge/run/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace sandbridge::bridge {

Progress::Progress(std::string label, std::string unit, long total,
                   std::function<void(const std::string&)> log, double log_interval_seconds)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total > 0 ? total : 1),
      log_(std::move(log)),
      log_interval_(log_interval_seconds),
      terminal_(::isatty(STDOUT_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_report_(start_) {}

std::string Progress::format(long done, long total, double elapsed_seconds,
                             const std::string& unit) {
  const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const double rate = elapsed_seconds > 0 ? done / elapsed_seconds : 0.0;
  char buffer[128];
  if (rate > 0 && done < total) {
    const long eta = std::lround((total - done) / rate);
    std::snprintf(buffer, sizeof buffer, "%5.1f%%  %.3g %s/s  ETA %ld:%02ld", 100.0 * fraction,
                  rate, unit.c_str(), eta / 60, eta % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%5.1f%%  %.3g %s/s", 100.0 * fraction, rate,
                  unit.c_str());
  }
  return buffer;
}

void Progress::update(long done) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double since_report = std::chrono::duration<double>(now - last_report_).count();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (terminal_) {
    if (since_report < 0.2)
      return;
    std::printf("\r%s: %s   ", label_.c_str(), format(done, total_, elapsed, unit_).c_str());
    std::fflush(stdout);
  } else {
    if (since_report < log_interval_)
      return;
    log_(label_ + ": " + format(done, total_, elapsed, unit_));
  }
  last_report_ = now;
}

void Progress::finish() {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (terminal_) std::printf("\r%*s\r", 70, "");
  char line[160];
  std::snprintf(line, sizeof line, "%s: %ld %s in %.3g s (%.3g %s/s)", label_.c_str(), done_,
                unit_.c_str(), elapsed, elapsed > 0 ? done_ / elapsed : 0.0, unit_.c_str());
  log_(line);
}

}  // namespace sandbridge::bridge
