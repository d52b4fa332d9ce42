#pragma once
// Progress of a long loop: on a terminal, one line redrawn in place (percent, rate, ETA); otherwise
// a log line every few seconds, so that batch logs show a run is alive without flooding them.

#include <chrono>
#include <functional>
#include <string>

namespace sandbridge::bridge {

class Progress {
 public:
  /// unit: what is counted ("steps"); total: how many; log: where non-terminal lines go.
  Progress(std::string label, std::string unit, long total,
           std::function<void(const std::string&)> log, double log_interval_seconds = 10.0);
  /// Reports that done units of work are finished.
  void update(long done);
  /// Ends the line on a terminal and logs the final rate.
  void finish();

  /// "37.5% 1.2e+04 steps/s ETA 0:42" for the given state; pure, for tests.
  static std::string format(long done, long total, double elapsed_seconds, const std::string& unit);

 private:
  std::string label_;
  std::string unit_;
  long total_;
  std::function<void(const std::string&)> log_;
  double log_interval_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_report_;
  long done_ = 0;
};

}  // namespace sandbridge::bridge
