#pragma once
// Loading schedules of the step-rate sanding tests (thesis sections 3.4.4-3.4.5, Fig. 3.19-3.22):
// a list of steps, each a far-field effective stress pair (sigma_H, sigma_h) and an outer
// boundary fluid pressure, held until sanding is steady (the sanding rate has fallen below a
// threshold) or for at most the step's duration.
//
// The schedule itself only decides when a step ends, from the cumulative produced mass it is
// fed after each coupling iteration; the scene applies the step's stresses and pressure.

#include <string>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/parameters.h"

namespace sandbridge::spf {

struct LoadStep {
  double sigma_H = 0.0;         ///< Pa, effective, at the outer boundary
  double sigma_h = 0.0;         ///< Pa
  double outer_pressure = 0.0;  ///< Pa
  double max_duration = 0.0;    ///< s of model time
};

struct ScheduleParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);
  /// Throws InputError for an empty schedule, a step without duration, negative stresses or
  /// pressures, or a rate window longer than a step could ever be judged over.
  void check() const;

  std::vector<LoadStep> steps;
  double steady_rate = 0.0;   ///< kg/s; a step is steady once the windowed rate is below this
  double rate_window = 0.0;   ///< s over which the rate is measured
  double minimum_hold = 0.0;  ///< s; no step ends by steadiness before this
};

/// Reads "sigma_H sigma_h P_outer max_duration; ..." (Pa, Pa, Pa, s); throws InputError naming
/// `parameter` when a step is malformed.
std::vector<LoadStep> parse_load_steps(const std::string& text, const std::string& parameter);

enum class StepEnd { steady, max_duration };

struct StepOutcome {
  double start = 0.0, end = 0.0;  ///< s
  double produced_mass = 0.0;     ///< kg during the step
  StepEnd ended_by = StepEnd::max_duration;
};

class LoadingSchedule : public dem::Checkpointable {
 public:
  /// Starts the first step at start_time, with produced_mass (kg) produced before it.
  explicit LoadingSchedule(const ScheduleParameters& parameters, double start_time = 0.0,
                           double produced_mass = 0.0);

  bool finished() const { return index_ >= p_.steps.size(); }
  std::size_t current_index() const { return index_; }
  const LoadStep& current() const { return p_.steps.at(index_); }
  double step_start() const { return start_; }

  /// Records the cumulative produced mass at model time t (non-decreasing in t). Returns true
  /// when the current step ends with this sample; current() is then the next step.
  bool record(double time, double cumulative_mass);
  /// Rate (kg/s) over the last rate_window of the current step, from the recorded samples with
  /// linear interpolation; negative when the step is younger than the window.
  double windowed_rate() const;

  const std::vector<StepOutcome>& outcomes() const { return outcomes_; }

  /// Section "loading_schedule": the current step, its start and produced-mass samples, and the
  /// outcomes of the steps done. Throws dem::CheckpointError when the checkpoint's schedule has
  /// another number of steps than this one.
  std::string checkpoint_section() const override { return "loading_schedule"; }
  void save_checkpoint(dem::SectionWriter& out) const override;
  void load_checkpoint(const dem::SectionReader& in) override;

 private:
  struct Sample {
    double time, mass;
  };
  double mass_at(double t) const;
  void end_step(double time, StepEnd how);

  ScheduleParameters p_;
  std::size_t index_ = 0;
  double start_ = 0.0;
  std::vector<Sample> samples_;  ///< of the current step, the first at its start
  std::vector<StepOutcome> outcomes_;
};

}  // namespace sandbridge::spf
