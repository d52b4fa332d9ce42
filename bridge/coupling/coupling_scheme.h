#pragma once
// Serial implicit coupling of two participants (Gauss-Seidel, Dirichlet-Neumann). Within one
// coupling window the first participant (the FEM far field) solves with the data last sent by
// the second, the second (the DEM near field) solves with the data just written by the first,
// and the data sent back from the second to the first are relaxed, until every exchanged field
// has stopped changing. Iterating within the window makes the coupled answer that of the joint
// problem, which a staggered (explicit) exchange only approaches as the window shrinks.
//
// Residual of exchanged field e in iteration k (Euclidean norms over the n values of the field):
//
//   r_e,k = ||x_new - x_used|| / max(||x_new||, scale_e * sqrt(n))
//
//   second -> first: x_used is what the first participant was given in iteration k (the relaxed
//                    value), x_new what the second participant wrote in response;
//   first -> second: x_used is what the second participant was given in iteration k - 1 (the
//                    value at the end of the previous window for k = 1), x_new its value in
//                    iteration k. The second participant always receives the newest values, so
//                    this field converges when it stops changing between iterations, which it
//                    shows one iteration after the relaxed data have settled.
//
// The floor scale_e * sqrt(n) is the norm of a field whose every value is `scale_e`: it keeps
// the residual of a field that is nearly zero (no displacement yet, no flux) meaningful.
//
// In a hybrid run the FEM far field is the first participant: band displacement and pore
// pressure go first -> second, band force and fluid flux come back second -> first, relaxed.

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bridge/coupling/participant.h"

namespace sandbridge::coupling {

/// How the data sent from the second participant to the first are relaxed between iterations:
/// x_used,k+1 = x_used,k + omega_k (x_new,k - x_used,k).
enum class Relaxation {
  fixed,  ///< omega_k = SchemeParameters::initial_omega in every iteration
  /// Aitken's dynamic omega (coupling_scheme.cc), restarted from initial_omega in every window
  /// and clamped to [aitken_omega_min, aitken_omega_max]
  aitken,
};

/// Which way an exchanged field flows: the sender writes it, the receiver reads it.
enum class Direction { first_to_second, second_to_first };

/// Settings of the scheme (dimensionless). check() is called by the CouplingScheme constructor.
struct SchemeParameters {
  Relaxation relaxation = Relaxation::aitken;  ///< fixed or Aitken relaxation
  /// Relaxation factor of the first iteration of every window (of every iteration when fixed);
  /// 0 < initial_omega <= 1.
  double initial_omega = 0.5;
  /// Iterations per window at most (>= 1); 1 makes the scheme explicit (staggered).
  unsigned int max_iterations = 50;
  /// The scheme throws CouplingDiverged when the largest residual has grown this many
  /// iterations in a row (>= 1) and by at least divergence_streak_factor over them ...
  unsigned int divergence_growth_count = 3;
  /// ... (> 1): a diverging iteration grows geometrically (by |1 - omega (1 + S_near/S_far)| per
  /// iteration), while the residual of a DEM near field that has reached its noise floor wobbles
  /// by some per cent up and down, which is stagnation (the iteration cap reports it as not
  /// converged), not divergence.
  double divergence_streak_factor = 2.0;
  /// ... or when it exceeds its value of the window's first iteration by this factor (> 1).
  double divergence_factor = 1e3;
  /// Range the Aitken factor is clamped to (0 < min <= max). A factor at or below zero would stall
  /// or reverse the iteration; it arises from noise in the residual (DEM fluctuations) rather than
  /// from the interface map. The optimal factor 1 / (1 - g') of a linear map of slope g' exceeds
  /// 2 only for 1/2 < g' < 1, a nearly stagnant iteration better caught by the iteration cap.
  double aitken_omega_min = 1e-4;  ///< lower end of the clamp
  double aitken_omega_max = 2.0;   ///< upper end of the clamp

  /// Throws std::invalid_argument naming the first parameter out of range, its value and the
  /// allowed range.
  void check() const;
};

/// One field passed between the participants in every iteration.
struct Exchange {
  std::string field;  ///< written by the sender, read by the receiver; unique among the exchanges
  Direction direction = Direction::first_to_second;  ///< sender and receiver
  /// Relax this field (only second -> first data are relaxed: they close the Gauss-Seidel loop).
  bool relaxed = false;
  /// The field has converged when its relative residual is below this (> 0).
  double tolerance = 1e-6;
  /// Typical magnitude of one value, in the field's units (P0 for a pressure, the band force of
  /// the in-situ stress for a force); floor of the residual's denominator (> 0).
  double scale = 1.0;
};

/// Relative residual of one exchanged field (dimensionless), see the formula at the top.
struct FieldResidual {
  std::string field;      ///< the exchanged field
  double residual = 0.0;  ///< its relative residual
};

/// What happened in one window.
struct WindowReport {
  unsigned int iterations = 0;  ///< iterations run, 1 ... max_iterations
  /// Every field below its tolerance. False when the iteration cap was reached first: the
  /// scheme does not throw then, the participants hold the last iterate and the caller decides
  /// whether to accept it, retry with a shorter window or stop.
  bool converged = false;
  std::vector<FieldResidual> residuals;  ///< last iteration's residual, in exchange order
  double omega = 0.0;                    ///< relaxation factor of the last iteration
  double window_length = 0.0;            ///< s

  /// Residual of `field`; throws std::out_of_range when no exchange carries it.
  double residual(const std::string& field) const;
};

/// What a checkpoint of a long run keeps of the scheme, so that a resumed run continues
/// bit-identically (the participants checkpoint their own state).
struct SchemeState {
  double omega = 0.0;  ///< relaxation factor of the last iteration
  /// Per exchange, in exchange order: the values last sent (relaxed for relaxed fields; the start
  /// values of the next window) and x_new - x_used of the last iteration (field units).
  std::vector<std::vector<double>> sent_values;
  std::vector<std::vector<double>> last_residuals;
  unsigned long windows = 0;  ///< windows completed
  double time = 0.0;          ///< s, sum of the completed windows' lengths
};

/// Thrown when the coupling iteration diverges within a window.
class CouplingDiverged : public std::runtime_error {
 public:
  CouplingDiverged(const std::string& message, std::string field, unsigned int iteration)
      : std::runtime_error(message), field_(std::move(field)), iteration_(iteration) {}
  /// The field whose residual grew.
  const std::string& field() const { return field_; }
  /// The iteration of the window at which divergence was detected (1-based).
  unsigned int iteration() const { return iteration_; }

 private:
  std::string field_;
  unsigned int iteration_;
};

class CouplingScheme {
 public:
  /// The participants are not owned and must outlive the scheme. Throws std::invalid_argument for
  /// invalid parameters or exchanges (empty or repeated field name, tolerance or scale not
  /// positive, a relaxed first -> second field).
  CouplingScheme(Participant& first, Participant& second, std::vector<Exchange> exchanges,
                 SchemeParameters parameters = {});

  /// Initializes both participants, checks that every exchanged field is written by its sender
  /// and read by its receiver with the same size (std::invalid_argument naming the field
  /// otherwise) and takes the start values of the exchanged data from the participants.
  void initialize();

  /// Runs one coupling window of length min(dt, first.max_time_step(), second.max_time_step())
  /// (s). Rewinds both participants before every repeated iteration when either requires it.
  /// Throws CouplingDiverged when the iteration diverges; the participants then hold the
  /// diverged iterate and the run should stop (a checkpoint from before the window restarts it).
  WindowReport advance_window(double dt);

  /// The scheme's part of a checkpoint (between windows), and its restoration in a fresh scheme
  /// (instead of initialize()) whose participants are already at the state the checkpoint was taken
  /// at. restore() throws std::invalid_argument when the state does not fit the exchanges.
  SchemeState state() const;
  void restore(const SchemeState& state);

  unsigned long windows() const { return windows_; }  ///< windows completed
  double time() const { return time_; }               ///< s, end of the last completed window
  const std::vector<Exchange>& exchanges() const { return exchanges_; }  ///< as constructed
  const SchemeParameters& parameters() const { return parameters_; }     ///< as constructed

 private:
  Participant& sender(const Exchange& exchange) const;
  Participant& receiver(const Exchange& exchange) const;
  void check_exchanges() const;
  /// Throws std::invalid_argument unless every exchanged field is written by its sender and read
  /// by its receiver with equal sizes; returns the sizes.
  std::vector<std::size_t> check_fields() const;
  /// The sender's current values of an exchanged field, checked against its size.
  std::vector<double> written_values(std::size_t exchange, std::size_t expected_size) const;
  double window_length(double dt) const;
  /// Gives the receivers of `direction` the values last sent to them.
  void send(Direction direction);
  /// Reads the senders' new values of `direction` into `new_values` and stores x_new - x_used
  /// (entries of the other direction are left untouched).
  void receive(Direction direction, std::vector<std::vector<double>>& new_values);
  /// One Gauss-Seidel pass over the window: the first participant with the data last sent from
  /// the second, then the second with the first's new data; `new_values` gets both sides' output.
  void solve_both(double length, std::vector<std::vector<double>>& new_values);
  /// Fills the report's residuals and the norms and magnitudes the divergence check needs;
  /// returns whether every field is below its tolerance.
  bool measure(const std::vector<std::vector<double>>& new_values, WindowReport& report,
               std::vector<double>& residual_norms, std::vector<double>& magnitudes) const;
  /// Concatenated x_new - x_used of the relaxed fields, each divided by its scale.
  std::vector<double> relaxed_residual() const;
  /// Updates omega (Aitken from the second iteration on) and the values to send to the first
  /// participant next.
  void relax(unsigned int iteration, const std::vector<double>& previous_relaxed_residual,
             const std::vector<std::vector<double>>& new_values);

  Participant& first_;
  Participant& second_;
  std::vector<Exchange> exchanges_;
  SchemeParameters parameters_;
  std::vector<std::vector<double>> sent_values_;
  std::vector<std::vector<double>> last_residuals_;
  double omega_ = 0.0;
  unsigned long windows_ = 0;
  double time_ = 0.0;
  bool ready_ = false;
};

}  // namespace sandbridge::coupling
