#include "bridge/coupling/coupling_scheme.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>

namespace sandbridge::coupling {

namespace {

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    sum += a[i] * b[i];
  return sum;
}

double norm(const std::vector<double>& values) {
  return std::sqrt(dot(values, values));
}

/// Denominator of a field's relative residual: its norm, but at least that of a field whose
/// every value is `scale`.
double magnitude(const std::vector<double>& values, double scale) {
  return std::max(norm(values), scale * std::sqrt(static_cast<double>(values.size())));
}

std::string format(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

/// A copy, because participants return their field lists by value.
std::optional<FieldInfo> find_field(const std::vector<FieldInfo>& fields, const std::string& name) {
  for (const FieldInfo& field : fields)
    if (field.name == name)
      return field;
  return std::nullopt;
}

void require(bool condition, const std::string& parameter, double value,
             const std::string& allowed) {
  if (!condition)
    throw std::invalid_argument("SchemeParameters: " + parameter + " = " + format(value) +
                                " is not allowed; " + allowed);
}

/// Aitken's dynamic relaxation factor in the vector form of Kuttler & Wall, "Fixed-point
/// fluid-structure interaction solvers with dynamic relaxation", Comput. Mech. 43 (2008) 61-72:
///   omega_{k+1} = -omega_k * r_k . (r_{k+1} - r_k) / ||r_{k+1} - r_k||^2
/// over the concatenated relaxed data. It is the secant method along the last step, so it keeps
/// omega when the residual did not change (nothing to fit a secant to) and clamps the result.
double aitken_omega(double omega, const std::vector<double>& previous,
                    const std::vector<double>& current, const SchemeParameters& parameters) {
  std::vector<double> change(current.size());
  for (std::size_t i = 0; i < current.size(); ++i)
    change[i] = current[i] - previous[i];
  const double change_squared = dot(change, change);
  if (!(change_squared > 0.0) || !std::isfinite(change_squared))
    return omega;
  const double next = -omega * dot(previous, change) / change_squared;
  if (!std::isfinite(next))
    return omega;
  return std::clamp(next, parameters.aitken_omega_min, parameters.aitken_omega_max);
}

/// Watches the residuals of one window for divergence. A field's residual norm is divided by its
/// magnitude in the window's first iteration, not by its current one: a diverging iterate grows
/// the current magnitude with the residual, and the relative residual of the convergence check
/// levels off (at |1 - g'| / |g'| for a linear interface map of slope g') instead of growing.
class DivergenceMonitor {
 public:
  explicit DivergenceMonitor(const SchemeParameters& parameters) : parameters_(parameters) {}

  /// Records one iteration: the norms ||x_new - x_used|| and the magnitudes (residual
  /// denominators) of every exchanged field.
  void record(const std::vector<double>& residual_norms, const std::vector<double>& magnitudes) {
    if (iterations_ == 0) {
      references_ = magnitudes;
      history_.resize(magnitudes.size());
    }
    ++iterations_;
    largest_ = -1.0;
    for (std::size_t e = 0; e < residual_norms.size(); ++e) {
      const double value = residual_norms[e] / references_[e];
      history_[e].push_back(value);
      if (!std::isfinite(largest_))
        continue;  // the first field that went non-finite is the one to name
      if (!std::isfinite(value) || value > largest_) {
        largest_ = value;
        largest_exchange_ = e;
      }
    }
    const bool grew = iterations_ > 1 && largest_ > previous_largest_;
    if (grew && growth_streak_ == 0)
      streak_start_ = previous_largest_;
    growth_streak_ = grew ? growth_streak_ + 1 : 0;
    if (iterations_ == 1)
      first_largest_ = largest_;
    previous_largest_ = largest_;
  }

  /// Why the window diverges, empty when it does not.
  std::string reason() const {
    if (!std::isfinite(largest_))
      return "is not finite";
    if (growth_streak_ >= parameters_.divergence_growth_count &&
        largest_ >= parameters_.divergence_streak_factor * streak_start_)
      return "grew " + std::to_string(growth_streak_) + " iterations in a row, by a factor " +
             format(largest_ / streak_start_);
    if (first_largest_ > 0.0 && largest_ > parameters_.divergence_factor * first_largest_)
      return "exceeds its first iteration's value by more than the divergence factor " +
             format(parameters_.divergence_factor);
    return "";
  }

  std::size_t largest_exchange() const { return largest_exchange_; }
  const std::vector<double>& history(std::size_t exchange) const { return history_[exchange]; }

 private:
  const SchemeParameters& parameters_;
  unsigned int iterations_ = 0;
  std::vector<double> references_;
  std::vector<std::vector<double>> history_;
  double largest_ = 0.0;
  double first_largest_ = 0.0;
  double previous_largest_ = 0.0;
  std::size_t largest_exchange_ = 0;
  unsigned int growth_streak_ = 0;
  double streak_start_ = 0.0;  ///< the largest residual just before the current streak
};

std::string direction_text(const Exchange& exchange, const std::string& first,
                           const std::string& second) {
  return exchange.direction == Direction::first_to_second
             ? "from '" + first + "' to '" + second + "'"
             : "from '" + second + "' to '" + first + "'";
}

/// Names the diverging field, its history, every field's residual now and what to change.
[[noreturn]] void throw_diverged(const DivergenceMonitor& monitor, const std::string& reason,
                                 const WindowReport& report, const std::vector<Exchange>& exchanges,
                                 const SchemeParameters& parameters, const std::string& first,
                                 const std::string& second, unsigned long window) {
  const Exchange& culprit = exchanges[monitor.largest_exchange()];
  std::ostringstream message;
  message << "Coupling of '" << first << "' and '" << second << "' diverged in window " << window
          << ", iteration " << report.iterations << ": the residual of '" << culprit.field
          << "' (sent " << direction_text(culprit, first, second) << ") " << reason
          << ". Its residual norm relative to its first iteration's magnitude:";
  for (double value : monitor.history(monitor.largest_exchange()))
    message << ' ' << value;
  message << ". Relative residuals now:";
  for (const FieldResidual& entry : report.residuals)
    message << " '" << entry.field << "' " << entry.residual << ';';
  message << " relaxation " << (parameters.relaxation == Relaxation::aitken ? "Aitken" : "fixed")
          << ", initial omega " << parameters.initial_omega << ", last omega " << report.omega
          << ". To fix it: reduce the relaxation factor (initial_omega), widen the overlap band "
             "or run more DEM steps per iteration.";
  throw CouplingDiverged(message.str(), culprit.field, report.iterations);
}

}  // namespace

void SchemeParameters::check() const {
  require(initial_omega > 0.0 && initial_omega <= 1.0, "initial_omega", initial_omega,
          "it must be in (0, 1]");
  require(max_iterations >= 1, "max_iterations", max_iterations, "it must be at least 1");
  require(divergence_growth_count >= 1, "divergence_growth_count", divergence_growth_count,
          "it must be at least 1");
  require(divergence_factor > 1.0, "divergence_factor", divergence_factor,
          "it must be greater than 1");
  require(divergence_streak_factor > 1.0, "divergence_streak_factor", divergence_streak_factor,
          "it must be greater than 1");
  require(aitken_omega_min > 0.0, "aitken_omega_min", aitken_omega_min, "it must be positive");
  require(aitken_omega_max >= aitken_omega_min && std::isfinite(aitken_omega_max),
          "aitken_omega_max", aitken_omega_max,
          "it must be finite and at least aitken_omega_min = " + format(aitken_omega_min));
}

double WindowReport::residual(const std::string& field) const {
  for (const FieldResidual& entry : residuals)
    if (entry.field == field)
      return entry.residual;
  throw std::out_of_range("WindowReport: no exchanged field named '" + field + "'");
}

CouplingScheme::CouplingScheme(Participant& first, Participant& second,
                               std::vector<Exchange> exchanges, SchemeParameters parameters)
    : first_(first),
      second_(second),
      exchanges_(std::move(exchanges)),
      parameters_(parameters),
      omega_(parameters.initial_omega) {
  parameters_.check();
  check_exchanges();
}

Participant& CouplingScheme::sender(const Exchange& exchange) const {
  return exchange.direction == Direction::first_to_second ? first_ : second_;
}

Participant& CouplingScheme::receiver(const Exchange& exchange) const {
  return exchange.direction == Direction::first_to_second ? second_ : first_;
}

void CouplingScheme::check_exchanges() const {
  std::set<std::string> names;
  for (const Exchange& exchange : exchanges_) {
    const std::string which = "exchange of '" + exchange.field + "': ";
    if (exchange.field.empty())
      throw std::invalid_argument("CouplingScheme: an exchange has an empty field name");
    if (!names.insert(exchange.field).second)
      throw std::invalid_argument("CouplingScheme: " + which + "the field is exchanged twice");
    if (!(exchange.tolerance > 0.0))
      throw std::invalid_argument("CouplingScheme: " + which + "tolerance = " +
                                  format(exchange.tolerance) + " must be positive");
    if (!(exchange.scale > 0.0) || !std::isfinite(exchange.scale))
      throw std::invalid_argument("CouplingScheme: " + which + "scale = " + format(exchange.scale) +
                                  " must be positive and finite");
    if (exchange.relaxed && exchange.direction != Direction::second_to_first)
      throw std::invalid_argument("CouplingScheme: " + which +
                                  "only data sent from the second participant to the first "
                                  "can be relaxed");
  }
}

std::vector<std::size_t> CouplingScheme::check_fields() const {
  std::vector<std::size_t> sizes;
  for (const Exchange& exchange : exchanges_) {
    const Participant& from = sender(exchange);
    const Participant& to = receiver(exchange);
    const std::optional<FieldInfo> written = find_field(from.written_fields(), exchange.field);
    const std::optional<FieldInfo> read = find_field(to.read_fields(), exchange.field);
    const std::string which = "CouplingScheme: field '" + exchange.field + "' ";
    if (!written)
      throw std::invalid_argument(which + "is not written by '" + from.name() + "'");
    if (!read)
      throw std::invalid_argument(which + "is not read by '" + to.name() + "'");
    if (written->size() != read->size())
      throw std::invalid_argument(which + "has " + std::to_string(written->size()) +
                                  " values in '" + from.name() + "' but " +
                                  std::to_string(read->size()) + " in '" + to.name() + "'");
    sizes.push_back(written->size());
  }
  return sizes;
}

std::vector<double> CouplingScheme::written_values(std::size_t exchange,
                                                   std::size_t expected_size) const {
  const Participant& from = sender(exchanges_[exchange]);
  std::vector<double> values = from.field(exchanges_[exchange].field);
  if (values.size() != expected_size)
    throw std::length_error("CouplingScheme: '" + from.name() + "' returned " +
                            std::to_string(values.size()) + " values of field '" +
                            exchanges_[exchange].field + "', its FieldInfo says " +
                            std::to_string(expected_size));
  return values;
}

void CouplingScheme::initialize() {
  first_.initialize();
  second_.initialize();
  const std::vector<std::size_t> sizes = check_fields();
  sent_values_.clear();
  last_residuals_.clear();
  for (std::size_t e = 0; e < exchanges_.size(); ++e) {
    sent_values_.push_back(written_values(e, sizes[e]));
    last_residuals_.emplace_back(sizes[e], 0.0);
  }
  omega_ = parameters_.initial_omega;
  windows_ = 0;
  time_ = 0.0;
  ready_ = true;
}

SchemeState CouplingScheme::state() const {
  return SchemeState{omega_, sent_values_, last_residuals_, windows_, time_};
}

void CouplingScheme::restore(const SchemeState& state) {
  const std::vector<std::size_t> sizes = check_fields();
  if (state.sent_values.size() != exchanges_.size() ||
      state.last_residuals.size() != exchanges_.size())
    throw std::invalid_argument("CouplingScheme::restore: the state has " +
                                std::to_string(state.sent_values.size()) +
                                " exchanges, the scheme " + std::to_string(exchanges_.size()));
  for (std::size_t e = 0; e < exchanges_.size(); ++e) {
    if (state.sent_values[e].size() != sizes[e] || state.last_residuals[e].size() != sizes[e])
      throw std::invalid_argument("CouplingScheme::restore: field '" + exchanges_[e].field +
                                  "' has " + std::to_string(sizes[e]) +
                                  " values but the state holds " +
                                  std::to_string(state.sent_values[e].size()));
  }
  omega_ = state.omega;
  sent_values_ = state.sent_values;
  last_residuals_ = state.last_residuals;
  windows_ = state.windows;
  time_ = state.time;
  ready_ = true;
}

double CouplingScheme::window_length(double dt) const {
  const double length = std::min({dt, first_.max_time_step(), second_.max_time_step()});
  if (!(length > 0.0) || !std::isfinite(length))
    throw std::invalid_argument("CouplingScheme: window length " + format(length) +
                                " s is not positive and finite (dt = " + format(dt) + " s, '" +
                                first_.name() + "' allows " + format(first_.max_time_step()) +
                                " s, '" + second_.name() + "' allows " +
                                format(second_.max_time_step()) + " s)");
  return length;
}

void CouplingScheme::send(Direction direction) {
  for (std::size_t e = 0; e < exchanges_.size(); ++e)
    if (exchanges_[e].direction == direction)
      receiver(exchanges_[e]).set_field(exchanges_[e].field, sent_values_[e]);
}

void CouplingScheme::receive(Direction direction, std::vector<std::vector<double>>& new_values) {
  for (std::size_t e = 0; e < exchanges_.size(); ++e) {
    if (exchanges_[e].direction != direction)
      continue;
    new_values[e] = written_values(e, sent_values_[e].size());
    std::vector<double>& residual = last_residuals_[e];
    residual.resize(new_values[e].size());
    for (std::size_t i = 0; i < residual.size(); ++i)
      residual[i] = new_values[e][i] - sent_values_[e][i];
  }
}

std::vector<double> CouplingScheme::relaxed_residual() const {
  // Each field divided by its scale: a force (N) and a flux (m^3/s) differ by orders of magnitude
  // and the larger would otherwise decide the secant alone.
  std::vector<double> concatenated;
  for (std::size_t e = 0; e < exchanges_.size(); ++e)
    if (exchanges_[e].relaxed)
      for (double value : last_residuals_[e])
        concatenated.push_back(value / exchanges_[e].scale);
  return concatenated;
}

void CouplingScheme::relax(unsigned int iteration,
                           const std::vector<double>& previous_relaxed_residual,
                           const std::vector<std::vector<double>>& new_values) {
  if (iteration == 1)
    omega_ = parameters_.initial_omega;
  else if (parameters_.relaxation == Relaxation::aitken)
    omega_ = aitken_omega(omega_, previous_relaxed_residual, relaxed_residual(), parameters_);
  for (std::size_t e = 0; e < exchanges_.size(); ++e) {
    if (exchanges_[e].direction != Direction::second_to_first)
      continue;
    if (!exchanges_[e].relaxed) {
      sent_values_[e] = new_values[e];
      continue;
    }
    for (std::size_t i = 0; i < sent_values_[e].size(); ++i)
      sent_values_[e][i] += omega_ * last_residuals_[e][i];
  }
}

void CouplingScheme::solve_both(double length, std::vector<std::vector<double>>& new_values) {
  send(Direction::second_to_first);
  first_.advance(length);
  receive(Direction::first_to_second, new_values);
  for (std::size_t e = 0; e < exchanges_.size(); ++e)
    if (exchanges_[e].direction == Direction::first_to_second)
      sent_values_[e] = new_values[e];
  send(Direction::first_to_second);
  second_.advance(length);
  receive(Direction::second_to_first, new_values);
}

bool CouplingScheme::measure(const std::vector<std::vector<double>>& new_values,
                             WindowReport& report, std::vector<double>& residual_norms,
                             std::vector<double>& magnitudes) const {
  bool converged = true;
  report.residuals.clear();
  for (std::size_t e = 0; e < exchanges_.size(); ++e) {
    residual_norms[e] = norm(last_residuals_[e]);
    magnitudes[e] = magnitude(new_values[e], exchanges_[e].scale);
    const double relative = residual_norms[e] / magnitudes[e];
    report.residuals.push_back({exchanges_[e].field, relative});
    converged = converged && relative < exchanges_[e].tolerance;
  }
  return converged;
}

WindowReport CouplingScheme::advance_window(double dt) {
  if (!ready_)
    throw std::logic_error("CouplingScheme::advance_window before initialize() or restore()");
  WindowReport report;
  report.window_length = window_length(dt);
  const bool rewind = first_.requires_rewind() || second_.requires_rewind();
  if (rewind) {
    first_.write_iteration_checkpoint();
    second_.write_iteration_checkpoint();
  }
  DivergenceMonitor monitor(parameters_);
  std::vector<std::vector<double>> new_values(exchanges_.size());
  std::vector<double> residual_norms(exchanges_.size());
  std::vector<double> magnitudes(exchanges_.size());
  for (unsigned int k = 1; k <= parameters_.max_iterations; ++k) {
    if (k > 1 && rewind) {
      first_.read_iteration_checkpoint();
      second_.read_iteration_checkpoint();
    }
    const std::vector<double> previous_relaxed_residual = relaxed_residual();
    solve_both(report.window_length, new_values);
    report.iterations = k;
    report.converged = measure(new_values, report, residual_norms, magnitudes);
    relax(k, previous_relaxed_residual, new_values);
    report.omega = omega_;
    monitor.record(residual_norms, magnitudes);
    if (report.converged)
      break;
    if (const std::string reason = monitor.reason(); !reason.empty())
      throw_diverged(monitor, reason, report, exchanges_, parameters_, first_.name(),
                     second_.name(), windows_ + 1);
  }
  ++windows_;
  time_ += report.window_length;
  return report;
}

}  // namespace sandbridge::coupling
