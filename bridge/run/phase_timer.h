#pragma once
// Wall time per phase of a run (contacts, forces, flow, FEM assemble, ...), printed as a table at
// the end of every run so that a slowdown is seen where it happens.

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace sandbridge::bridge {

class PhaseTimer {
 public:
  /// Adds the time between construction and destruction to a phase.
  class Scope {
   public:
    Scope(PhaseTimer& timer, std::string phase);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    PhaseTimer& timer_;
    std::string phase_;
    std::chrono::steady_clock::time_point start_;
  };

  Scope scope(const std::string& phase) { return Scope(*this, phase); }
  void add(const std::string& phase, double seconds);

  struct Row {
    std::string phase;
    double seconds = 0.0;
    long calls = 0;
  };
  /// Phases in the order they were first timed.
  std::vector<Row> rows() const;
  std::string table(double total_wall_seconds) const;

 private:
  std::vector<Row> rows_;
};

}  // namespace sandbridge::bridge
