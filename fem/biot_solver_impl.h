#pragma once
// Private to fem/*.cc: the state of BiotSolver<dim> (its Impl) and the helpers that more than one
// of its units use. BiotSolver's members are defined across these units:
//   biot_solver.cc         construction, loading, time stepping, state, statistics
//   biot_mesh.cc           annulus, quarter annulus and column meshes; named boundary ids
//   biot_dofs.cc           finite element, dof numbering, constraints, sparsity patterns
//   biot_assembly.cc       the poroelastic system
//   biot_linear_solver.cc  MUMPS direct solve; FGMRES with the block AMG preconditioner
//   biot_plasticity.cc     Mohr-Coulomb return and linearisation at a quadrature point, the
//                          iterations (initial stress, Newton), load-step cutting
//   biot_locate.cc         points to cells and to boundary faces, over all ranks
//   biot_interface.cc      point forces, interface data point by point, boundary flux density
//   biot_postprocess.cc    field samples, boundary flux and force, error norms, plastic points
//   biot_output.cc         VTU and PVTU
// Including this header pulls in deal.II: bridge/ and apps/ include fem/biot_solver.h only.

#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_tools_cache.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_block_sparse_matrix.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fem/biot_solver.h"
#include "fem/material/mohr_coulomb.h"
#include "fem/parameters.h"

/// Explicit instantiation for both space dimensions. Each unit defines
/// SANDBRIDGE_BIOT_INSTANTIATE(dim) as the instantiations of the members it defines, passes it
/// here and undefines it, so that every member is instantiated once, in the unit that defines it.
#define SANDBRIDGE_BIOT_FOR_EACH_DIM(INSTANTIATE) INSTANTIATE(2) INSTANTIATE(3)

namespace sandbridge::fem {

namespace detail {

using TrilinosVector = dealii::TrilinosWrappers::MPI::Vector;

/// Axis of the outward normal on an axis-aligned named boundary, or -1 (biot_mesh.cc).
int normal_axis(BoundaryId id, int dim);
/// Sign of the outward normal along normal_axis (biot_mesh.cc).
double normal_sign(BoundaryId id);

/// The mesh of the parameters, its manifolds and named boundary ids set, globally refined
/// (biot_mesh.cc).
void make_mesh(const MeshParameters& m, dealii::Triangulation<2>& tria);
void make_mesh(const MeshParameters& m, dealii::Triangulation<3>& tria);

template <int dim>
std::array<double, 3> to_array(const dealii::Point<dim>& p) {
  std::array<double, 3> a{{0.0, 0.0, 0.0}};
  for (int d = 0; d < dim; ++d) {
    a[d] = p[d];
  }
  return a;
}

/// Locally owned entries of a Trilinos vector, in the order of their global indices: with the
/// component-wise numbering, first this rank's displacement dofs, then its pressure dofs.
inline double* local_values(TrilinosVector& v) {
  return v.begin();
}
inline const double* local_values(const TrilinosVector& v) {
  return v.begin();
}

/// Total stress (tension positive) from strain and pressure; zz is filled in 2D plane strain.
struct StressState {
  double s[3][3];
};

/// tau = C : eps_p (Pa, tension positive, Voigt xx yy zz xy xz yz) is subtracted when given.
template <int dim>
StressState total_stress(const dealii::Tensor<2, dim>& grad_u, double p,
                         const MaterialParameters& mat, const InitialState& init,
                         const Voigt* tau = nullptr) {
  const double lambda = mat.lame_lambda();
  const double shear = mat.shear_modulus();
  const double alpha = mat.biot_coefficient;
  double trace = 0.0;
  for (int d = 0; d < dim; ++d) {
    trace += grad_u[d][d];
  }
  StressState st{};
  const double s0[3] = {-init.sigma_H, -init.sigma_h, -init.sigma_v};
  const double dp = p - init.pore_pressure;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double eps = 0.0;
      if (i < dim && j < dim) {
        eps = 0.5 * (grad_u[i][j] + grad_u[j][i]);
      }
      st.s[i][j] = 2.0 * shear * eps;
      if (i == j) {
        st.s[i][j] += s0[i] + lambda * trace - alpha * dp;
      }
    }
  }
  if (tau != nullptr) {
    const int ij[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (int k = 0; k < 6; ++k) {
      st.s[ij[k][0]][ij[k][1]] -= (*tau)[k];
      if (k >= 3) {
        st.s[ij[k][1]][ij[k][0]] -= (*tau)[k];
      }
    }
  }
  return st;
}

/// Compression-positive Voigt arrays (xx yy zz xy xz yz): total and effective (sigma - alpha p).
inline void to_voigt(const StressState& st, double p, double alpha, std::array<double, 6>& total,
                     std::array<double, 6>& effective) {
  const int ij[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 6; ++k) {
    total[k] = -st.s[ij[k][0]][ij[k][1]];
    effective[k] = total[k] - (k < 3 ? alpha * p : 0.0);
  }
}

/// The Mohr-Coulomb constants of the material, angles in radians.
inline MohrCoulombProperties mohr_coulomb_properties(const MaterialParameters& mat) {
  MohrCoulombProperties m;
  m.bulk_modulus = mat.bulk_modulus();
  m.shear_modulus = mat.shear_modulus();
  m.cohesion = mat.cohesion;
  m.friction_angle = mat.friction_angle * M_PI / 180.0;
  m.dilation_angle = mat.dilation_angle * M_PI / 180.0;
  return m;
}

/// What the plastic strain at one quadrature point puts into the system (plastic_contribution).
struct PlasticContribution {
  /// Stress on the right-hand side (Pa, tension positive): tau = C : eps_p, or under Newton at a
  /// yielding point tau_N = D eps_k + sigma'_0 - sigma'(eps_k).
  Voigt stress{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  /// Newton at a yielding point: the consistent tangent D takes the place of C in the matrix.
  bool consistent_tangent = false;
  VoigtMatrix tangent{};
};

}  // namespace detail

template <int dim>
struct BiotSolver<dim>::Impl {
  using TrilinosVector = detail::TrilinosVector;

  BiotParameters prm;
  MPI_Comm comm = MPI_COMM_WORLD;
  dealii::parallel::distributed::Triangulation<dim> tria{MPI_COMM_WORLD};
  std::unique_ptr<dealii::MappingQ<dim>> mapping;
  std::unique_ptr<dealii::FESystem<dim>> fe;
  dealii::DoFHandler<dim> dof_handler;
  unsigned int degree_u = 2;
  std::size_t n_u = 0;  ///< displacement dofs (global); they are numbered before the pressure
  dealii::IndexSet owned, relevant;
  std::vector<dealii::IndexSet> owned_blocks, relevant_blocks;  ///< displacement, pressure
  dealii::AffineConstraints<double> constraints;
  dealii::TrilinosWrappers::SparseMatrix matrix;
  TrilinosVector rhs;
  TrilinosVector owned_solution;          ///< locally owned entries of the solution
  TrilinosVector solution, old_solution;  ///< ghosted: locally relevant entries, for evaluation
  dealii::SolverControl direct_control;
  std::unique_ptr<dealii::TrilinosWrappers::SolverDirect> direct;
  dealii::TrilinosWrappers::BlockSparseMatrix precond_matrix;  ///< iterative: [A 0; 0 S]
  std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg_u, amg_p;
  std::vector<double> rigid_body_modes;  ///< near null space of A_uu, mode-major, owned rows
  TrilinosVector scaling;                ///< D = diag(P)^(-1/2), balances the two equations
  SolveStatistics stats;
  bool factorized = false;
  std::array<double, 3> matrix_key{{-1.0, -1.0, -1.0}};
  /// Rigid platens: master dof and the normal force on it (on the rank that owns the master).
  std::vector<std::pair<dealii::types::global_dof_index, double>> platen_forces;
  /// Point forces on this rank's cells: the cell's dofs and the load on each.
  std::vector<std::pair<std::vector<dealii::types::global_dof_index>, dealii::Vector<double>>>
      point_loads;
  double time = 0.0;
  double last_dt = 0.0;  ///< 0 after a steady or undrained solve
  /// Plasticity: tau = C : eps_p at every quadrature point (cell-major, indexed by the local
  /// active cell index; only locally owned cells are kept current), committed and current.
  unsigned int n_q_cell = 0;
  std::vector<Voigt> tau_committed, tau_iter;
  unsigned int last_iterations = 0;
  /// Newton: displacement residual norms of the last solve (last_nonlinear_residuals).
  std::vector<double> last_residuals;
  /// assemble(): the consistent tangent as the matrix and the right-hand side of the Newton
  /// step, instead of the elastic matrix and the initial-stress right-hand side.
  bool newton_assembly = false;
  mutable std::unique_ptr<dealii::GridTools::Cache<dim>> cache;

  explicit Impl(BiotParameters p) : prm(std::move(p)) {}

  // biot_solver.cc
  /// One solve with the weights of the storage, coupling and flow terms of the mass balance:
  /// linear when elastic, else the nonlinear iteration of parameters().solver.
  void step(double c_storage, double c_coupling, double c_flow);
  unsigned int rank() const { return dealii::Utilities::MPI::this_mpi_process(comm); }

  // biot_mesh.cc
  /// Length scale of the mesh: the outer radius, or the column's larger side (m).
  double mesh_scale() const {
    return prm.mesh.geometry == Geometry::column ? std::max(prm.mesh.width, prm.mesh.height)
                                                 : prm.mesh.outer_radius;
  }
  /// Throws unless the mesh has the boundary (std::invalid_argument naming `what`).
  void require_boundary(BoundaryId boundary, const std::string& what) const;
  /// Throws unless the boundary is a circle of an annulus or quarter annulus.
  void require_circular_boundary(BoundaryId boundary, const std::string& what) const;

  // biot_dofs.cc
  void setup();
  void setup_constraints();
  /// u = 0 in one component at three outer points (BoundaryConditions::pin_rigid_body_modes).
  void pin_rigid_body_modes();
  /// The system matrix (and the iterative solver's block preconditioner matrix) on the sparsity
  /// pattern of the current constraints; releases the factorisation or AMG built on the old one.
  void reinit_matrices();

  // biot_assembly.cc
  void assemble(double c_storage, double c_coupling, double c_flow);

  // biot_linear_solver.cc
  void solve_linear();
  void initialize_elasticity_amg();

  // biot_plasticity.cc
  /// The return at quadrature point `point` (cell-major index into tau_committed) for the strain
  /// eps_k of the iterate, with the Lame constants there, the Mohr-Coulomb constants and the
  /// effective in-situ stress: updates tau_iter[point] and gives the point's share of assemble(),
  /// with the consistent tangent under Newton.
  detail::PlasticContribution plastic_contribution(std::size_t point, const Voigt& eps_k,
                                                   double lambda, double shear,
                                                   const MohrCoulombProperties& mc,
                                                   const Voigt& s0_eff, bool newton);
  void step_fixed_point(double c_storage, double c_coupling, double c_flow);
  void step_newton(double c_storage, double c_coupling, double c_flow);

  // biot_locate.cc
  /// This rank's locally owned cell that contains x and the reference coordinates of x in it, or
  /// an end iterator when the point is not in a cell this rank owns.
  std::pair<typename dealii::DoFHandler<dim>::active_cell_iterator, dealii::Point<dim>> locate(
      const dealii::Point<dim>& x) const;
  /// A point's evaluating rank and, on that rank, its cell and reference coordinates.
  struct Located {
    unsigned int owner = 0;
    typename dealii::DoFHandler<dim>::active_cell_iterator cell;
    dealii::Point<dim> unit;
  };
  /// For every point the rank that evaluates it (the lowest rank owning a cell around it) and,
  /// on that rank, the cell. Throws std::out_of_range on every rank if a point lies in no cell.
  std::vector<Located> locate_points(const std::vector<dealii::Point<dim>>& points,
                                     const char* what) const;
  /// locate_points() for points on a named boundary: each is moved onto the boundary along its
  /// normal (it must lie within 1e-6 mesh_scale() of it, else std::out_of_range names it) and
  /// found in a cell with a face on the boundary, its reference coordinates placed on that face.
  std::vector<Located> locate_on_boundary(BoundaryId boundary,
                                          const std::vector<std::array<double, 3>>& points,
                                          const char* what) const;
  /// The pressure component (Q1) of a ghosted vector at located points, on every rank. Shape
  /// values at a reference point need no mapping: v = sum_i v_i N_i(unit).
  std::vector<double> pressure_component_at(const TrilinosVector& field,
                                            const std::vector<Located>& located) const;

  // biot_interface.cc
  /// Nodal outward flux densities q_i at the pressure nodes of a boundary (zero elsewhere),
  /// ghosted (boundary_flux_density_at).
  TrilinosVector nodal_boundary_flux_density(BoundaryId boundary) const;
};

}  // namespace sandbridge::fem
