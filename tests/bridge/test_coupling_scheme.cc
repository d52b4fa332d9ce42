// The coupling scheme driving dummy participants whose coupled answers are known in closed form:
// springs in series (a far field loaded by an external force, a near field that pushes back with
// its stiffness), their three-point version, and two first-order relaxations advanced by
// implicit Euler (a transient pair that must be rewound between iterations).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bridge/coupling/coupling_scheme.h"

namespace sandbridge::coupling {
namespace {

using Matrix = std::vector<std::vector<double>>;

const std::string kDisplacement = "band displacement";
const std::string kForce = "band force";

/// Gaussian elimination with partial pivoting, for the dummies' small dense systems.
std::vector<double> solve(Matrix a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t col = 0; col < n; ++col) {
    std::size_t pivot = col;
    for (std::size_t row = col + 1; row < n; ++row)
      if (std::abs(a[row][col]) > std::abs(a[pivot][col]))
        pivot = row;
    std::swap(a[col], a[pivot]);
    std::swap(b[col], b[pivot]);
    for (std::size_t row = col + 1; row < n; ++row) {
      const double factor = a[row][col] / a[col][col];
      for (std::size_t k = col; k < n; ++k)
        a[row][k] -= factor * a[col][k];
      b[row] -= factor * b[col];
    }
  }
  std::vector<double> x(n);
  for (std::size_t row = n; row-- > 0;) {
    double sum = b[row];
    for (std::size_t k = row + 1; k < n; ++k)
      sum -= a[row][k] * x[k];
    x[row] = sum / a[row][row];
  }
  return x;
}

std::vector<double> multiply(const Matrix& a, const std::vector<double>& x) {
  std::vector<double> y(a.size(), 0.0);
  for (std::size_t row = 0; row < a.size(); ++row)
    for (std::size_t col = 0; col < x.size(); ++col)
      y[row] += a[row][col] * x[col];
  return y;
}

Matrix sum(const Matrix& a, const Matrix& b) {
  Matrix c = a;
  for (std::size_t row = 0; row < a.size(); ++row)
    for (std::size_t col = 0; col < a[row].size(); ++col)
      c[row][col] += b[row][col];
  return c;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// "Far field": a linear elastic body loaded by F_ext and by the interface force f it reads,
/// K_A u = F_ext - f (N, m). Keeps every force it was given.
class ElasticFarField : public Participant {
 public:
  ElasticFarField(Matrix stiffness, std::vector<double> load)
      : stiffness_(std::move(stiffness)), load_(std::move(load)) {}

  std::string name() const override { return "far field"; }
  std::vector<FieldInfo> written_fields() const override { return {{kDisplacement, 1, size()}}; }
  std::vector<FieldInfo> read_fields() const override { return {{kForce, 1, size()}}; }
  void initialize() override {
    displacement_.assign(size(), 0.0);
    force_.assign(size(), 0.0);
  }
  void advance(double) override {
    std::vector<double> rhs = load_;
    for (std::size_t i = 0; i < rhs.size(); ++i)
      rhs[i] -= force_[i];
    displacement_ = solve(stiffness_, rhs);
    forces_received.push_back(force_);
  }
  std::vector<double> field(const std::string&) const override { return displacement_; }
  void set_field(const std::string&, const std::vector<double>& values) override {
    force_ = values;
  }

  std::vector<std::vector<double>> forces_received;  ///< one entry per advance()

 private:
  std::size_t size() const { return load_.size(); }
  Matrix stiffness_;
  std::vector<double> load_;
  std::vector<double> displacement_;
  std::vector<double> force_;
};

/// "Near field": a spring bed that answers the displacement it reads with f = K_B u.
class SpringNearField : public Participant {
 public:
  explicit SpringNearField(Matrix stiffness) : stiffness_(std::move(stiffness)) {}

  std::string name() const override { return "near field"; }
  std::vector<FieldInfo> written_fields() const override { return {{kForce, 1, size()}}; }
  std::vector<FieldInfo> read_fields() const override { return {{kDisplacement, 1, size()}}; }
  void initialize() override {
    displacement_.assign(size(), 0.0);
    force_.assign(size(), 0.0);
  }
  void advance(double) override { force_ = multiply(stiffness_, displacement_); }
  std::vector<double> field(const std::string&) const override { return force_; }
  void set_field(const std::string&, const std::vector<double>& values) override {
    displacement_ = values;
  }

 private:
  std::size_t size() const { return stiffness_.size(); }
  Matrix stiffness_;
  std::vector<double> displacement_;
  std::vector<double> force_;
};

/// A value relaxing toward its partner's, dv/dt = -rate (v - w), advanced over a window by
/// implicit Euler with the partner's value w at the window's end:
/// v_end = (v_start + rate dt w) / (1 + rate dt). Transient, so it must be rewound.
class RelaxingParticipant : public Participant {
 public:
  RelaxingParticipant(std::string name, std::string own_field, std::string partner_field,
                      double rate, double value,
                      double max_step = std::numeric_limits<double>::infinity())
      : name_(std::move(name)),
        own_field_(std::move(own_field)),
        partner_field_(std::move(partner_field)),
        rate_(rate),
        value_(value),
        max_step_(max_step) {}

  std::string name() const override { return name_; }
  std::vector<FieldInfo> written_fields() const override { return {{own_field_, 1, 1}}; }
  std::vector<FieldInfo> read_fields() const override { return {{partner_field_, 1, 1}}; }
  void initialize() override {}
  double max_time_step() const override { return max_step_; }
  void advance(double dt) override {
    value_ = (value_ + rate_ * dt * partner_) / (1.0 + rate_ * dt);
    last_dt = dt;
  }
  std::vector<double> field(const std::string&) const override { return {value_}; }
  void set_field(const std::string&, const std::vector<double>& values) override {
    partner_ = values.at(0);
  }
  void write_iteration_checkpoint() override {
    checkpoint_ = value_;
    ++checkpoints_written;
  }
  void read_iteration_checkpoint() override {
    value_ = checkpoint_;
    ++checkpoints_read;
  }
  bool requires_rewind() const override { return true; }

  double value() const { return value_; }
  double last_dt = 0.0;
  unsigned int checkpoints_written = 0;
  unsigned int checkpoints_read = 0;

 private:
  std::string name_, own_field_, partner_field_;
  double rate_, value_, max_step_;
  double partner_ = 0.0;
  double checkpoint_ = 0.0;
};

std::vector<Exchange> spring_exchanges(double tolerance) {
  return {{kDisplacement, Direction::first_to_second, false, tolerance, 1e-3},
          {kForce, Direction::second_to_first, true, tolerance, 1e-3}};
}

std::vector<Exchange> relaxation_exchanges(double tolerance) {
  return {{"x", Direction::first_to_second, false, tolerance, 1e-3},
          {"y", Direction::second_to_first, true, tolerance, 1e-3}};
}

SchemeParameters fixed_relaxation(double omega, unsigned int max_iterations = 200) {
  SchemeParameters parameters;
  parameters.relaxation = Relaxation::fixed;
  parameters.initial_omega = omega;
  parameters.max_iterations = max_iterations;
  return parameters;
}

// Springs in series: k_A = 1 N/m far, k_B = 3 N/m near, F_ext = 1 N, so u* = F/(k_A + k_B) =
// 0.25 m and f* = k_B u* = 0.75 N. The force map is f -> k_B (F - f) / k_A with slope
// -k_B/k_A, so a relaxed step multiplies the force error by 1 - omega (1 + k_B/k_A).
constexpr double kFarStiffness = 1.0, kNearStiffness = 3.0, kLoad = 1.0;
constexpr double kExactDisplacement = kLoad / (kFarStiffness + kNearStiffness);
constexpr double kExactForce = kNearStiffness * kExactDisplacement;

TEST(CouplingScheme, FixedRelaxationContractsTheErrorByTheClosedFormFactor) {
  ElasticFarField far({{kFarStiffness}}, {kLoad});
  SpringNearField near(Matrix{{kNearStiffness}});
  const double omega = 0.4, tolerance = 1e-10;
  CouplingScheme scheme(far, near, spring_exchanges(tolerance), fixed_relaxation(omega));
  scheme.initialize();
  const WindowReport report = scheme.advance_window(1.0);

  const double factor = std::abs(1.0 - omega * (1.0 + kNearStiffness / kFarStiffness));  // 0.6
  ASSERT_GT(far.forces_received.size(), 9u);
  for (std::size_t k = 1; k < 9; ++k) {
    const double error = far.forces_received[k][0] - kExactForce;
    const double previous_error = far.forces_received[k - 1][0] - kExactForce;
    EXPECT_NEAR(std::abs(error / previous_error), factor, 1e-10) << "iteration " << k + 1;
  }
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(report.omega, omega);
  EXPECT_LT(report.residual(kForce), tolerance);
  EXPECT_NEAR(far.field(kDisplacement)[0], kExactDisplacement, tolerance * kExactDisplacement);
}

TEST(CouplingScheme, UnrelaxedIterationDivergesWhenTheNearFieldIsStiffer) {
  ElasticFarField far({{kFarStiffness}}, {kLoad});
  SpringNearField near(Matrix{{kNearStiffness}});
  CouplingScheme scheme(far, near, spring_exchanges(1e-10), fixed_relaxation(1.0));
  scheme.initialize();
  try {
    scheme.advance_window(1.0);
    FAIL() << "omega = 1 with k_B = 3 k_A must diverge";
  } catch (const CouplingDiverged& diverged) {
    // Both residuals grow by k_B/k_A = 3 per iteration from 1 (relative to their first
    // magnitudes): 1, 3, 9, 27 has grown three times in a row at iteration 4. They are equal,
    // so the first exchange in the list is named.
    const std::string message = diverged.what();
    EXPECT_EQ(diverged.iteration(), 4u);
    EXPECT_EQ(diverged.field(), kDisplacement);
    EXPECT_TRUE(contains(message, "'" + kDisplacement + "'")) << message;
    EXPECT_TRUE(contains(message, "1 3 9 27")) << message;
    EXPECT_TRUE(contains(message, "reduce the relaxation factor")) << message;
    EXPECT_TRUE(contains(message, "widen the overlap band")) << message;
    EXPECT_TRUE(contains(message, "run more DEM steps per iteration")) << message;
  }
}

/// "Near field" at its noise floor: writes a scripted force in each advance, whatever it reads.
class ScriptedNearField : public Participant {
 public:
  explicit ScriptedNearField(std::vector<double> forces) : forces_(std::move(forces)) {}
  std::string name() const override { return "noisy near field"; }
  std::vector<FieldInfo> written_fields() const override { return {{kForce, 1, 1}}; }
  std::vector<FieldInfo> read_fields() const override { return {{kDisplacement, 1, 1}}; }
  void initialize() override {}
  void advance(double) override { force_ = forces_.at(calls_++); }
  std::vector<double> field(const std::string&) const override { return {force_}; }
  void set_field(const std::string&, const std::vector<double>&) override {}

 private:
  std::vector<double> forces_;
  std::size_t calls_ = 0;
  double force_ = 0.0;
};

// Unrelaxed (omega = 1), the force residual of iteration k is |f_k - f_(k-1)|: here 2, 1, 0.5,
// 0.25, then a wobble that grows 0.3, 0.33, 0.36, 0.4, 0.44, 0.48 (six in a row, by 1.92 in
// all). That is a plateau, not divergence: the window ends at the cap, not converged.
TEST(CouplingScheme, AResidualWobblingOnItsNoiseFloorIsNotDivergence) {
  ElasticFarField far({{kFarStiffness}}, {kLoad});
  ScriptedNearField near({2.0, 3.0, 2.5, 2.75, 2.45, 2.78, 2.42, 2.82, 2.38, 2.86});
  SchemeParameters parameters = fixed_relaxation(1.0, 10);
  CouplingScheme scheme(far, near, spring_exchanges(1e-6), parameters);
  scheme.initialize();
  WindowReport report;
  ASSERT_NO_THROW(report = scheme.advance_window(1.0));
  EXPECT_FALSE(report.converged);
  EXPECT_EQ(report.iterations, 10u);
  // With a streak factor below the wobble's growth the same history is divergence.
  ElasticFarField far_again({{kFarStiffness}}, {kLoad});
  ScriptedNearField near_again({2.0, 3.0, 2.5, 2.75, 2.45, 2.78, 2.42, 2.82, 2.38, 2.86});
  parameters.divergence_streak_factor = 1.3;
  CouplingScheme strict(far_again, near_again, spring_exchanges(1e-6), parameters);
  strict.initialize();
  EXPECT_THROW(strict.advance_window(1.0), CouplingDiverged);
}

TEST(CouplingScheme, DivergenceFactorAndNonFiniteResidualsThrow) {
  SchemeParameters parameters = fixed_relaxation(1.0);
  parameters.divergence_growth_count = 100;
  parameters.divergence_factor = 10.0;
  {
    // 1, 3, 9, 27: the first value above 10 times the first is at iteration 4.
    ElasticFarField far({{kFarStiffness}}, {kLoad});
    SpringNearField near(Matrix{{kNearStiffness}});
    CouplingScheme scheme(far, near, spring_exchanges(1e-10), parameters);
    scheme.initialize();
    try {
      scheme.advance_window(1.0);
      FAIL() << "the divergence factor must stop the iteration";
    } catch (const CouplingDiverged& diverged) {
      EXPECT_EQ(diverged.iteration(), 4u);
      EXPECT_TRUE(contains(diverged.what(), "divergence factor 10")) << diverged.what();
    }
  }
  {
    ElasticFarField far({{kFarStiffness}}, {kLoad});
    SpringNearField near(Matrix{{std::numeric_limits<double>::quiet_NaN()}});
    CouplingScheme scheme(far, near, spring_exchanges(1e-10), parameters);
    scheme.initialize();
    try {
      scheme.advance_window(1.0);
      FAIL() << "a NaN force must stop the iteration";
    } catch (const CouplingDiverged& diverged) {
      EXPECT_EQ(diverged.iteration(), 1u);
      EXPECT_EQ(diverged.field(), kForce);
      EXPECT_TRUE(contains(diverged.what(), "is not finite")) << diverged.what();
    }
  }
}

TEST(CouplingScheme, IterationCapReportsNotConvergedWithoutThrowing) {
  ElasticFarField far({{kFarStiffness}}, {kLoad});
  SpringNearField near(Matrix{{kNearStiffness}});
  CouplingScheme scheme(far, near, spring_exchanges(1e-10), fixed_relaxation(0.4, 3));
  scheme.initialize();
  const WindowReport report = scheme.advance_window(1.0);
  EXPECT_FALSE(report.converged);
  EXPECT_EQ(report.iterations, 3u);
  EXPECT_GT(report.residual(kForce), 1e-10);
  EXPECT_EQ(scheme.windows(), 1u);
}

TEST(CouplingScheme, AitkenIsExactOnTheThirdIterateOfALinearScalarProblem) {
  // Aitken's factor is the secant method along the last step: for a linear scalar map the secant
  // through two iterates is the map itself, so the third force handed to the far field is f*.
  // The displacement's residual is its change between iterations, so iteration 4 confirms.
  ElasticFarField far({{kFarStiffness}}, {kLoad});
  SpringNearField near(Matrix{{kNearStiffness}});
  SchemeParameters parameters;
  parameters.relaxation = Relaxation::aitken;
  parameters.initial_omega = 0.5;
  const double tolerance = 1e-10;
  CouplingScheme scheme(far, near, spring_exchanges(tolerance), parameters);
  scheme.initialize();
  const WindowReport report = scheme.advance_window(1.0);

  ASSERT_GE(far.forces_received.size(), 3u);
  EXPECT_NEAR(far.forces_received[2][0], kExactForce, 1e-14);
  EXPECT_TRUE(report.converged);
  EXPECT_LE(report.iterations, 4u);
  EXPECT_NEAR(far.field(kDisplacement)[0], kExactDisplacement, 1e-14);
}

TEST(CouplingScheme, AitkenSolvesAThreePointInterfaceExactly) {
  // K_A u = F - f and f = K_B u: the interface solution solves (K_A + K_B) u = F.
  const Matrix far_stiffness = {{4.0, 1.0, 0.0}, {1.0, 3.0, 1.0}, {0.0, 1.0, 2.0}};
  const Matrix near_stiffness = {{3.0, 0.5, 0.0}, {0.5, 2.0, 0.5}, {0.0, 0.5, 5.0}};
  const std::vector<double> load = {1.0, -2.0, 3.0};
  const std::vector<double> exact = solve(sum(far_stiffness, near_stiffness), load);
  ElasticFarField far(far_stiffness, load);
  SpringNearField near(near_stiffness);
  SchemeParameters parameters;
  parameters.max_iterations = 100;
  CouplingScheme scheme(far, near, spring_exchanges(1e-12), parameters);
  scheme.initialize();
  const WindowReport report = scheme.advance_window(1.0);

  EXPECT_TRUE(report.converged);
  const std::vector<double> displacement = far.field(kDisplacement);
  for (std::size_t i = 0; i < exact.size(); ++i)
    EXPECT_NEAR(displacement[i], exact[i], 1e-10) << "point " << i;
  const std::vector<double> expected_force = multiply(near_stiffness, exact);
  const std::vector<double> force = near.field(kForce);
  for (std::size_t i = 0; i < exact.size(); ++i)
    EXPECT_NEAR(force[i], expected_force[i], 1e-10) << "point " << i;
}

TEST(CouplingScheme, WindowIsTheShortestOfDtAndBothStableSteps) {
  RelaxingParticipant first("first", "x", "y", 1.0, 1.0);
  RelaxingParticipant second("second", "y", "x", 1.0, 0.0, 0.25);
  CouplingScheme scheme(first, second, relaxation_exchanges(1e-8));
  scheme.initialize();

  EXPECT_EQ(scheme.advance_window(1.0).window_length, 0.25);
  EXPECT_EQ(first.last_dt, 0.25);
  EXPECT_EQ(second.last_dt, 0.25);
  EXPECT_EQ(scheme.advance_window(0.1).window_length, 0.1);
  EXPECT_EQ(first.last_dt, 0.1);
  EXPECT_DOUBLE_EQ(scheme.time(), 0.35);
  EXPECT_EQ(scheme.windows(), 2u);
}

TEST(CouplingScheme, RewoundIterationsGiveTheMonolithicImplicitEulerSolution) {
  // Implicit Euler of dx/dt = -a (x - y), dy/dt = -b (y - x) over dt, solved jointly:
  //   x1 = ((1 + b dt) x0 + a dt y0) / D,  y1 = (b dt x0 + (1 + a dt) y0) / D,
  //   D = 1 + (a + b) dt.
  // Partitioned iterations reach it only if each starts again from x0 and y0.
  const double a = 2.0, b = 1.0, dt = 0.5;
  double x = 1.0, y = 0.0;
  RelaxingParticipant first("first", "x", "y", a, x);
  RelaxingParticipant second("second", "y", "x", b, y);
  CouplingScheme scheme(first, second, relaxation_exchanges(1e-13));
  scheme.initialize();

  unsigned int repeated_iterations = 0;
  for (int window = 1; window <= 2; ++window) {
    const WindowReport report = scheme.advance_window(dt);
    const double d = 1.0 + (a + b) * dt;
    const double x_next = ((1.0 + b * dt) * x + a * dt * y) / d;
    const double y_next = (b * dt * x + (1.0 + a * dt) * y) / d;
    x = x_next;
    y = y_next;
    ASSERT_TRUE(report.converged);
    EXPECT_GT(report.iterations, 1u);
    EXPECT_NEAR(first.value(), x, 1e-10) << "window " << window;
    EXPECT_NEAR(second.value(), y, 1e-10) << "window " << window;
    repeated_iterations += report.iterations - 1;
  }
  EXPECT_EQ(first.checkpoints_written, 2u);
  EXPECT_EQ(second.checkpoints_written, 2u);
  EXPECT_EQ(first.checkpoints_read, repeated_iterations);
  EXPECT_EQ(second.checkpoints_read, repeated_iterations);
}

std::string invalid_parameter_message(const SchemeParameters& parameters) {
  try {
    parameters.check();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(CouplingScheme, ParameterChecksNameTheParameter) {
  SchemeParameters parameters;
  parameters.initial_omega = 0.0;
  EXPECT_TRUE(contains(invalid_parameter_message(parameters), "initial_omega = 0"));
  parameters.initial_omega = 1.5;
  EXPECT_TRUE(contains(invalid_parameter_message(parameters), "initial_omega = 1.5"));
  parameters = SchemeParameters{};
  parameters.max_iterations = 0;
  EXPECT_TRUE(contains(invalid_parameter_message(parameters), "max_iterations = 0"));
  EXPECT_EQ(invalid_parameter_message(SchemeParameters{}), "");

  ElasticFarField far({{1.0}}, {1.0});
  SpringNearField near(Matrix{{1.0}});
  EXPECT_THROW(
      {
        CouplingScheme rejected(far, near, spring_exchanges(1e-6), parameters);
        (void)rejected;
      },
      std::invalid_argument);
}

TEST(CouplingScheme, MismatchedFieldSizesAreNamedAtInitialize) {
  ElasticFarField far({{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}, {1.0, 1.0, 1.0});
  SpringNearField near(Matrix{{1.0, 0.0}, {0.0, 1.0}});
  CouplingScheme scheme(far, near, spring_exchanges(1e-6));
  try {
    scheme.initialize();
    FAIL() << "3 displacement values against 2 must be refused";
  } catch (const std::invalid_argument& error) {
    EXPECT_TRUE(contains(error.what(), "'" + kDisplacement + "'")) << error.what();
  }
}

TEST(CouplingScheme, RestoredStateContinuesBitIdentically) {
  const double a = 2.0, b = 1.0, dt = 0.3;
  RelaxingParticipant first("first", "x", "y", a, 1.0);
  RelaxingParticipant second("second", "y", "x", b, 0.0);
  CouplingScheme scheme(first, second, relaxation_exchanges(1e-8));
  scheme.initialize();
  scheme.advance_window(dt);
  scheme.advance_window(dt);
  const SchemeState saved = scheme.state();
  const double saved_x = first.value(), saved_y = second.value();
  const WindowReport original = scheme.advance_window(dt);

  RelaxingParticipant resumed_first("first", "x", "y", a, saved_x);
  RelaxingParticipant resumed_second("second", "y", "x", b, saved_y);
  CouplingScheme resumed(resumed_first, resumed_second, relaxation_exchanges(1e-8));
  resumed.restore(saved);
  const WindowReport repeated = resumed.advance_window(dt);

  EXPECT_EQ(repeated.iterations, original.iterations);
  EXPECT_EQ(repeated.converged, original.converged);
  EXPECT_EQ(repeated.omega, original.omega);
  EXPECT_EQ(repeated.window_length, original.window_length);
  ASSERT_EQ(repeated.residuals.size(), original.residuals.size());
  for (std::size_t e = 0; e < original.residuals.size(); ++e)
    EXPECT_EQ(repeated.residuals[e].residual, original.residuals[e].residual);
  EXPECT_EQ(resumed_first.value(), first.value());
  EXPECT_EQ(resumed_second.value(), second.value());
  EXPECT_EQ(resumed.windows(), 3u);
  EXPECT_EQ(resumed.time(), scheme.time());
  EXPECT_EQ(resumed.state().sent_values, scheme.state().sent_values);
  EXPECT_EQ(resumed.state().last_residuals, scheme.state().last_residuals);
}

}  // namespace
}  // namespace sandbridge::coupling
