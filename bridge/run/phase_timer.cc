#include "bridge/run/phase_timer.h"

#include <cstdio>

namespace sandbridge::bridge {

PhaseTimer::Scope::Scope(PhaseTimer& timer, std::string phase)
    : timer_(timer), phase_(std::move(phase)), start_(std::chrono::steady_clock::now()) {}

PhaseTimer::Scope::~Scope() {
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
  timer_.add(phase_, elapsed.count());
}

void PhaseTimer::add(const std::string& phase, double seconds) {
  for (auto& row : rows_) {
    if (row.phase == phase) {
      row.seconds += seconds;
      ++row.calls;
      return;
    }
  }
  rows_.push_back({phase, seconds, 1});
}

std::vector<PhaseTimer::Row> PhaseTimer::rows() const {
  return rows_;
}

std::string PhaseTimer::table(double total_wall_seconds) const {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "%-28s %8s %12s %7s\n", "phase", "calls", "wall [s]", "share");
  out += line;
  out += std::string(58, '-') + "\n";
  for (const auto& row : rows_) {
    const double share = total_wall_seconds > 0 ? 100.0 * row.seconds / total_wall_seconds : 0.0;
    std::snprintf(line, sizeof line, "%-28s %8ld %12.4f %6.1f%%\n", row.phase.c_str(), row.calls,
                  row.seconds, share);
    out += line;
  }
  std::snprintf(line, sizeof line, "%-28s %8s %12.4f\n", "total (wall)", "", total_wall_seconds);
  out += line;
  return out;
}

}  // namespace sandbridge::bridge
