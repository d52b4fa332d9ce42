#pragma once
// Quasi-static Biot poroelasticity in u-p form, implicit Euler in time:
//   div(sigma' - alpha (p - p0) I) + div(sigma_0) = 0,
//   (1/M) dp/dt + alpha d(eps_v)/dt - div((k/mu) grad p) = 0,
// on an annulus around a well or a column, 2D plane strain (dim = 2) or 3D. The reference state
// is the in-situ stress sigma_0 and pore pressure p0; displacements are measured from it.
// Taylor-Hood Q2/Q1 by default, Q1/Q1 selectable. The mesh is a distributed triangulation (p4est)
// over MPI_COMM_WORLD and the linear algebra distributed Trilinos: run under mpirun, each rank
// assembles its own cells. Every query (point values, boundary integrals, error norms, plastic
// points) returns the same global answer on every rank; save_state holds this rank's share.
// This header keeps deal.II out (pimpl), so that bridge/ and apps/ stay light to compile.

#include <array>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fem/parameters.h"

namespace sandbridge::fem {

/// Fields at one point. Stresses are compression positive, components xx, yy, zz, xy, xz, yz (zz
/// in 2D is the plane-strain out-of-plane stress). Effective stress is sigma - alpha p I.
struct FieldSample {
  std::array<double, 3> displacement{{0.0, 0.0, 0.0}};                     ///< m
  double pressure = 0.0;                                                   ///< Pa
  std::array<double, 3> pressure_gradient{{0.0, 0.0, 0.0}};                ///< Pa/m
  std::array<double, 6> total_stress{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};      ///< Pa
  std::array<double, 6> effective_stress{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};  ///< Pa
  /// Mohr-Coulomb yield function of the effective stress with the material's c and phi (Pa):
  /// > 0 where an elastic solution overstresses the rock (the yield indicator).
  double yield_function = 0.0;
};

/// Exact fields for error norms: displacement (m) and pressure (Pa) at a point.
struct ExactSolution {
  VectorFunction displacement;
  std::function<double(const std::array<double, 3>&)> pressure;
};

struct ErrorNorms {
  double displacement_l2 = 0.0;        ///< ||u_h - u||_L2
  double displacement_l2_exact = 0.0;  ///< ||u||_L2, for relative errors
  double pressure_l2 = 0.0;
  double pressure_l2_exact = 0.0;
};

/// Solution vector and time, for iterations within a time step: the entries this rank owns, to be
/// restored on the same rank of the same solver.
struct BiotState {
  std::vector<double> solution;
  std::vector<double> old_solution;
  std::vector<double> plastic_stress;  ///< C : eps_p, 6 per quadrature point (plasticity)
  double time = 0.0;
};

/// Cost of the last solve (summed over nonlinear iterations).
struct SolveStatistics {
  double assemble_seconds = 0.0;
  double solve_seconds = 0.0;             ///< factorisation or preconditioner set-up included
  unsigned int linear_iterations = 0;     ///< Krylov iterations (0 for the direct solver)
  unsigned int nonlinear_iterations = 0;  ///< 1 when elastic
};

/// A plastic solve that did not converge within the iteration cap, or diverged. The solver then
/// holds the last iterate, not an equilibrium: restore a saved state before solving on.
class NonlinearSolveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Work of solve_load_path.
struct LoadPathStatistics {
  unsigned int increments = 0;            ///< converged increments
  unsigned int cuts = 0;                  ///< failed increments, each retried at half the size
  unsigned int nonlinear_iterations = 0;  ///< over all increments, failed ones included
  unsigned int linear_iterations = 0;     ///< Krylov iterations (0 for the direct solver)
  double smallest_increment = 1.0;        ///< smallest converged increment / (1 / n_steps)
};

template <int dim>
class BiotSolver {
 public:
  /// Checks the parameters (std::invalid_argument before any assembly) and builds the mesh and
  /// the degrees of freedom.
  explicit BiotSolver(BiotParameters parameters);
  ~BiotSolver();
  BiotSolver(const BiotSolver&) = delete;
  BiotSolver& operator=(const BiotSolver&) = delete;

  /// Replaces the boundary conditions (for loading schedules); checked against the mesh.
  void set_boundary_conditions(const BoundaryConditions& conditions);
  const BiotParameters& parameters() const;

  /// Point forces (N/m in 2D, N in 3D) added to the momentum balance of every later solve, e.g.
  /// the band reaction forces of a hybrid run; replaces any earlier set. Points must lie in the
  /// mesh (std::out_of_range otherwise).
  void set_point_forces(const std::vector<std::array<double, 3>>& points,
                        const std::vector<std::array<double, 3>>& forces);

  /// Interface data given point by point, on a circular boundary of an annulus or quarter
  /// annulus ('well', 'interface' or 'outer'). Layout: points[k] (m) carries values[k]; any
  /// order; only the polar angle theta = atan2(y, x) about the axis places a value (radius and z
  /// are not used, so in 3D the data are uniform along z). Between neighbouring angles the data
  /// are interpolated linearly in theta, periodically around a full annulus, and held at the end
  /// values beyond the first and last angle of a quarter annulus (AngularInterpolant). Every
  /// rank passes the same data. The interpolant becomes that boundary's condition for all later
  /// solves, replacing the boundary's conditions of the same kind (set_boundary_conditions
  /// replaces it in turn). The matrix and its factorisation are kept unless a Dirichlet
  /// condition on the boundary is removed. std::invalid_argument names the argument for another
  /// boundary or geometry, differing sizes, non-finite values or two points at one angle.
  ///
  /// Outward Darcy flux q_n = -(k/mu) grad p . n (m/s, outward positive): the Neumann term
  /// int_G q_n w dA of the mass balance (HydraulicType::flux with flux_function).
  void set_boundary_flux_at_points(BoundaryId boundary,
                                   const std::vector<std::array<double, 3>>& points,
                                   const std::vector<double>& flux);
  /// Normal stress sigma_n (Pa, compression positive) pushing on the boundary, e.g. the pore
  /// pressure of a near field on the interface: total traction -sigma_n n
  /// (MechanicalType::normal_stress with normal_stress_function).
  void set_boundary_normal_stress_at_points(BoundaryId boundary,
                                            const std::vector<std::array<double, 3>>& points,
                                            const std::vector<double>& normal_stress);

  /// Drained steady state: Darcy flow without storage, equilibrium with the steady pressure.
  void solve_steady();
  /// Instantaneous (undrained) response to the current loading, starting from the last state.
  void solve_undrained();
  /// One implicit Euler step of length dt (s).
  void advance(double dt);
  /// Runs parameters().solver: steady, or undrained step then n_time_steps of time_step.
  void run();
  /// A loading path in increments: loading(s) gives the boundary conditions at load level s,
  /// from the current state (s = 0) to the final loading (s = 1), in n_steps equal increments,
  /// each solved drained (solve_steady) or undrained (solve_undrained). An increment whose
  /// plastic solve fails (NonlinearSolveError) is undone (save_state / restore_state) and
  /// retried at half its size, while that stays at least
  /// parameters().solver.min_load_step_fraction of 1/n_steps; after a converged increment the
  /// size doubles again, up to 1/n_steps. When no smaller increment is allowed, throws
  /// NonlinearSolveError naming the load level reached and the one that failed; the solver is
  /// left at the last converged level.
  LoadPathStatistics solve_load_path(const std::function<BoundaryConditions(double)>& loading,
                                     unsigned int n_steps, bool undrained);

  double time() const;
  std::size_t n_dofs() const;
  std::size_t n_displacement_dofs() const;
  std::size_t n_cells() const;

  /// Fields at many points (m); a point outside the mesh throws std::out_of_range.
  std::vector<FieldSample> evaluate(const std::vector<std::array<double, 3>>& points) const;
  /// Pore pressure (Pa) at many points (m): evaluate()'s pressure without the stresses and
  /// gradients; a point outside the mesh throws std::out_of_range.
  std::vector<double> pressure_at(const std::vector<std::array<double, 3>>& points) const;
  /// Outward Darcy flux density q_n = -(k/mu) grad p . n (m/s, outward positive) at points (m)
  /// on a named boundary, as the coupling compares it with the near field's. Computed from the
  /// residual of the mass balance, like boundary_flux: at each pressure node i of the boundary
  ///   q_i = ( int (q_s - (1/M) dp/dt - alpha d(eps_v)/dt) w_i - int (k/mu) grad p . grad w_i )
  ///         / int_G w_i dA,
  /// w_i its Q1 shape function, q_s the fluid source, the rates over the last time step (none
  /// after a steady or undrained solve); q_n is the Q1 trace of the q_i. It reproduces a
  /// prescribed flux (up to the linear solver's tolerance) and converges faster than the
  /// pressure gradient at the boundary, which is first order for Q1 pressures. Points must lie
  /// on the boundary, within 1e-6 times the outer radius (a column: its larger side), and are
  /// moved onto it along its normal; else std::out_of_range. std::invalid_argument for a
  /// boundary the mesh does not have.
  std::vector<double> boundary_flux_density_at(
      BoundaryId boundary, const std::vector<std::array<double, 3>>& points) const;
  /// Pressure at every pressure node, with node coordinates, sorted as stored.
  void pressure_nodes(std::vector<std::array<double, 3>>& points,
                      std::vector<double>& pressures) const;
  /// Integral of the outward Darcy flux -(k/mu) grad p . n over a named boundary. Units: m^2/s
  /// per unit thickness in 2D, m^3/s in 3D.
  double boundary_flux(BoundaryId boundary) const;
  /// Integral of the total traction over a named boundary (N/m in 2D, N in 3D), tension positive.
  std::array<double, 3> boundary_force(BoundaryId boundary) const;
  ErrorNorms errors(const ExactSolution& exact) const;

  /// Quadrature points and their equivalent plastic strain |eps_p| (plasticity only, else empty).
  void plastic_points(std::vector<std::array<double, 3>>& points,
                      std::vector<double>& plastic_strain) const;
  /// Iterations of the last solve (1 when elastic): Newton steps, or fixed-point iterations.
  unsigned int last_nonlinear_iterations() const;
  /// Newton (plasticity): the l2 norm of the displacement rows of the residual (N/m in 2D, N in
  /// 3D) before each Newton step of the last solve and at its end; empty otherwise.
  std::vector<double> last_nonlinear_residuals() const;
  SolveStatistics last_statistics() const;

  /// VTU of displacement, pressure, total and effective stress (compression positive): the
  /// cells of this rank (all cells on one rank).
  std::string vtu() const;
  /// PVTU record naming the pieces basename.<rank>.vtu of all ranks (write it from rank 0).
  std::string pvtu(const std::string& basename) const;
  unsigned int n_ranks() const;
  unsigned int rank() const;

  BiotState save_state() const;
  void restore_state(const BiotState& state);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  /// VTU of this rank's cells, or with a basename the PVTU record of all pieces.
  std::string output(const std::string& record_basename) const;
};

extern template class BiotSolver<2>;
extern template class BiotSolver<3>;

}  // namespace sandbridge::fem
