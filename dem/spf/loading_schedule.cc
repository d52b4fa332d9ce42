#include "dem/spf/loading_schedule.h"

#include <cmath>
#include <sstream>

namespace sandbridge::spf {

namespace {
const char* const kSection = "Loading schedule";
}

void ScheduleParameters::declare_parameters(dem::ParameterSchema& s) {
  s.enter_subsection(kSection);
  s.declare_text("steps", "",
                 "Steps 'sigma_H sigma_h P_outer max_duration' (Pa, Pa, Pa, s) separated by ';', "
                 "each held until sanding is steady or for max_duration (sections 3.4.4-3.4.5). "
                 "Empty: the scene's fixed loading.");
  s.declare_real("steady sanding rate", 0.0, 0.0, 1.0e6, "kg/s",
                 "A step is steady once the sanding rate over the rate window is at most this "
                 "(0: every step runs its full duration unless no sand at all is produced).");
  s.declare_real("rate window", 1.0e-3, 0.0, 1.0e6, "s",
                 "Model time over which the sanding rate is measured.");
  s.declare_real("minimum hold", 0.0, 0.0, 1.0e6, "s",
                 "No step ends for being steady before it has lasted this long.");
  s.leave_subsection();
}

void ScheduleParameters::parse_parameters(const dem::ParameterValues& values) {
  dem::ParameterValues v = values;
  v.enter_subsection(kSection);
  steps = parse_load_steps(v.get_text("steps"), v.full_path("steps"));
  steady_rate = v.get_real("steady sanding rate");
  rate_window = v.get_real("rate window");
  minimum_hold = v.get_real("minimum hold");
  check();
}

void ScheduleParameters::check() const {
  const std::string sec = std::string(kSection) + "/";
  if (steps.empty())
    throw dem::InputError(sec + "steps", "''", "at least one step 'sigma_H sigma_h P_outer t'");
  if (!(rate_window > 0.0))
    throw dem::InputError(sec + "rate window", dem::format_number(rate_window), "> 0 s");
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const LoadStep& s = steps[k];
    const std::string which = "step " + std::to_string(k + 1);
    if (!(s.max_duration > 0.0))
      throw dem::InputError(sec + "steps",
                            which + " with duration " + dem::format_number(s.max_duration) + " s",
                            "a duration > 0 s for every step");
    if (!(s.sigma_H >= 0.0 && s.sigma_h >= 0.0 && s.outer_pressure >= 0.0))
      throw dem::InputError(sec + "steps", which + " with negative stress or pressure",
                            "stresses and pressures >= 0 Pa");
    if (rate_window > s.max_duration)
      throw dem::InputError(sec + "rate window", dem::format_number(rate_window) + " s",
                            "at most the shortest step duration (" +
                                dem::format_number(s.max_duration) + " s, " + which + ")");
  }
  if (!(steady_rate >= 0.0))
    throw dem::InputError(sec + "steady sanding rate", dem::format_number(steady_rate), ">= 0");
  if (!(minimum_hold >= 0.0))
    throw dem::InputError(sec + "minimum hold", dem::format_number(minimum_hold), ">= 0 s");
}

std::vector<LoadStep> parse_load_steps(const std::string& text, const std::string& parameter) {
  std::vector<LoadStep> steps;
  std::stringstream all(text);
  std::string item;
  while (std::getline(all, item, ';')) {
    if (item.find_first_not_of(" \t") == std::string::npos)
      continue;
    std::istringstream in(item);
    LoadStep s;
    if (!(in >> s.sigma_H >> s.sigma_h >> s.outer_pressure >> s.max_duration))
      throw dem::InputError(parameter, "'" + item + "'",
                            "four numbers 'sigma_H sigma_h P_outer max_duration' per step, steps "
                            "separated by ';'");
    std::string rest;
    if (in >> rest)
      throw dem::InputError(parameter, "'" + item + "'", "exactly four numbers per step");
    steps.push_back(s);
  }
  return steps;
}

LoadingSchedule::LoadingSchedule(const ScheduleParameters& parameters, double start_time,
                                 double produced_mass)
    : p_(parameters), start_(start_time) {
  p_.check();
  samples_.push_back({start_time, produced_mass});
}

double LoadingSchedule::mass_at(double t) const {
  if (t <= samples_.front().time)
    return samples_.front().mass;
  for (std::size_t k = 1; k < samples_.size(); ++k)
    if (samples_[k].time >= t) {
      const Sample& a = samples_[k - 1];
      const Sample& b = samples_[k];
      const double w = (t - a.time) / (b.time - a.time);
      return a.mass + w * (b.mass - a.mass);
    }
  return samples_.back().mass;
}

double LoadingSchedule::windowed_rate() const {
  const double now = samples_.back().time;
  if (now - start_ < p_.rate_window)
    return -1.0;
  return (samples_.back().mass - mass_at(now - p_.rate_window)) / p_.rate_window;
}

bool LoadingSchedule::record(double time, double cumulative_mass) {
  if (finished())
    return false;
  if (time > samples_.back().time)
    samples_.push_back({time, cumulative_mass});
  else
    samples_.back().mass = cumulative_mass;
  const double age = time - start_;
  if (age >= p_.steps[index_].max_duration) {
    end_step(time, StepEnd::max_duration);
    return true;
  }
  const double rate = windowed_rate();
  if (age >= p_.minimum_hold && rate >= 0.0 && rate <= p_.steady_rate) {
    end_step(time, StepEnd::steady);
    return true;
  }
  return false;
}

void LoadingSchedule::end_step(double time, StepEnd how) {
  outcomes_.push_back({start_, time, samples_.back().mass - samples_.front().mass, how});
  ++index_;
  start_ = time;
  const double mass = samples_.back().mass;
  samples_.assign(1, {time, mass});
}

void LoadingSchedule::save_checkpoint(dem::SectionWriter& out) const {
  out.write_integers(
      "counters", {static_cast<std::int64_t>(p_.steps.size()), static_cast<std::int64_t>(index_)});
  out.write_real("step start", start_);
  std::vector<double> samples;
  for (const Sample& s : samples_)
    samples.insert(samples.end(), {s.time, s.mass});
  out.write_reals("samples", samples);
  std::vector<double> outcomes;
  std::vector<std::int64_t> ended_by;
  for (const StepOutcome& o : outcomes_) {
    outcomes.insert(outcomes.end(), {o.start, o.end, o.produced_mass});
    ended_by.push_back(o.ended_by == StepEnd::steady ? 0 : 1);
  }
  out.write_reals("outcomes", outcomes);
  out.write_integers("ended by", ended_by);
}

void LoadingSchedule::load_checkpoint(const dem::SectionReader& in) {
  const auto counters = in.read_integers("counters", 2);
  if (counters[0] != static_cast<std::int64_t>(p_.steps.size()))
    throw dem::CheckpointError(in.where() + ": the checkpoint's loading schedule has " +
                               std::to_string(counters[0]) + " steps, this case's " +
                               std::to_string(p_.steps.size()) + " (Loading schedule/steps)");
  if (counters[1] < 0 || counters[1] > counters[0])
    throw dem::CheckpointError(in.where() + ": current step " + std::to_string(counters[1]) +
                               " is outside the schedule");
  index_ = static_cast<std::size_t>(counters[1]);
  start_ = in.read_real("step start");
  const auto samples = in.read_reals("samples");
  if (samples.empty() || samples.size() % 2 != 0)
    throw dem::CheckpointError(in.where() + "/samples is not a list of (time, mass) pairs");
  samples_.clear();
  for (std::size_t k = 0; k < samples.size(); k += 2)
    samples_.push_back({samples[k], samples[k + 1]});
  const auto ended_by = in.read_integers("ended by", index_);
  const auto outcomes = in.read_reals("outcomes", 3 * index_);
  outcomes_.clear();
  for (std::size_t k = 0; k < index_; ++k)
    outcomes_.push_back({outcomes[3 * k], outcomes[3 * k + 1], outcomes[3 * k + 2],
                         ended_by[k] == 0 ? StepEnd::steady : StepEnd::max_duration});
}

}  // namespace sandbridge::spf
