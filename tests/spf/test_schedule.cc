// Step-rate loading schedules: when a step ends, from a produced-mass history with a closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/spf/loading_schedule.h"

namespace sandbridge::spf {
namespace {

ScheduleParameters two_steps() {
  ScheduleParameters p;
  p.steps = parse_load_steps("40e6 40e6 1e6 0.5; 40e6 40e6 10e6 0.2", "steps");
  p.steady_rate = 1e-4;  // kg/s
  p.rate_window = 0.01;  // s
  p.minimum_hold = 0.02;
  return p;
}

// Sanding that decays exponentially within a step, m(t) = M (1 - exp(-t / tau)): the rate over
// the window w ending at t is M (exp(-(t - w) / tau) - exp(-t / tau)) / w, so the step is steady
// at t* = tau ln(M (exp(w / tau) - 1) / (w r_steady)).
TEST(LoadingSchedule, AStepEndsWhenTheWindowedSandingRateFallsBelowTheThreshold) {
  const ScheduleParameters p = two_steps();
  const double M = 2e-4, tau = 0.03, dt = 1e-4;
  const double w = p.rate_window;
  const double t_steady = tau * std::log(M * (std::exp(w / tau) - 1.0) / (w * p.steady_rate));
  ASSERT_GT(t_steady, p.minimum_hold);
  ASSERT_LT(t_steady, p.steps[0].max_duration);

  LoadingSchedule schedule(p);
  double t = 0.0;
  while (schedule.current_index() == 0) {
    t += dt;
    schedule.record(t, M * (1.0 - std::exp(-t / tau)));
    ASSERT_LT(t, 1.0);
  }
  ASSERT_EQ(schedule.outcomes().size(), 1u);
  const StepOutcome& first = schedule.outcomes()[0];
  EXPECT_EQ(first.ended_by, StepEnd::steady);
  // Linear interpolation of the samples costs O(dt^2 / tau^2) in the rate; the end is found at
  // the first sample past t*.
  EXPECT_NEAR(first.end, t_steady, 1.01 * dt);
  EXPECT_NEAR(first.produced_mass, M * (1.0 - std::exp(-first.end / tau)), 1e-15);
  EXPECT_EQ(schedule.step_start(), first.end);
  EXPECT_DOUBLE_EQ(schedule.current().outer_pressure, 10e6);
}

TEST(LoadingSchedule, ASteadilySandingStepRunsItsFullDurationAndTheScheduleFinishes) {
  const ScheduleParameters p = two_steps();
  LoadingSchedule schedule(p, 1.0, 5e-3);
  const double rate = 10.0 * p.steady_rate;  // never steady
  const double dt = 1e-3;
  int n = 0;
  for (double t = 1.0 + dt; !schedule.finished(); t += dt, ++n)
    schedule.record(t, 5e-3 + rate * (t - 1.0));
  ASSERT_EQ(schedule.outcomes().size(), 2u);
  for (const StepOutcome& o : schedule.outcomes())
    EXPECT_EQ(o.ended_by, StepEnd::max_duration);
  EXPECT_NEAR(schedule.outcomes()[0].end - 1.0, 0.5, 1.01 * dt);
  EXPECT_NEAR(schedule.outcomes()[1].end - schedule.outcomes()[0].end, 0.2, 1.01 * dt);
  EXPECT_NEAR(schedule.outcomes()[0].produced_mass, rate * (schedule.outcomes()[0].end - 1.0),
              1e-12);
  EXPECT_FALSE(schedule.record(10.0, 1.0));
}

TEST(LoadingSchedule, NoStepEndsAsSteadyBeforeTheMinimumHold) {
  ScheduleParameters p = two_steps();
  p.minimum_hold = 0.1;
  LoadingSchedule schedule(p);
  double t = 0.0;
  while (schedule.current_index() == 0) {
    t += 1e-3;
    schedule.record(t, 0.0);  // no sand at all: steady as soon as allowed
  }
  EXPECT_NEAR(schedule.outcomes()[0].end, 0.1, 1.01e-3);
  EXPECT_EQ(schedule.outcomes()[0].ended_by, StepEnd::steady);
}

TEST(LoadingSchedule, BadSchedulesAreRefusedWithTheParameterNamed) {
  EXPECT_THROW(parse_load_steps("60e6 60e6 10e6", "steps"), dem::InputError);
  EXPECT_THROW(parse_load_steps("60e6 60e6 10e6 1 2", "steps"), dem::InputError);
  ScheduleParameters p = two_steps();
  p.steps[1].max_duration = 0.0;  // a step with no duration
  try {
    p.check();
    FAIL() << "a step without duration must be refused";
  } catch (const dem::InputError& e) {
    EXPECT_EQ(e.parameter(), "Loading schedule/steps");
    EXPECT_NE(std::string(e.what()).find("step 2"), std::string::npos) << e.what();
  }
  p = two_steps();
  p.rate_window = 0.3;  // longer than step 2
  EXPECT_THROW(p.check(), dem::InputError);
  p = two_steps();
  p.steps.clear();
  EXPECT_THROW(p.check(), dem::InputError);
  p = two_steps();
  p.steps[0].outer_pressure = -1.0;
  EXPECT_THROW(p.check(), dem::InputError);
}

}  // namespace
}  // namespace sandbridge::spf
