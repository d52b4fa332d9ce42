// The linear solves of BiotSolver: MUMPS (through Amesos) on the distributed matrix, factorised
// once per matrix; or flexible GMRES on the diagonally scaled system, preconditioned by block
// upper triangular AMG cycles on the elastic block and the fixed-stress Schur complement.

#include "fem/biot_solver_impl.h"

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

namespace {

/// D A D for the Krylov solver: the scaled system has O(1) rows in both equations.
class ScaledOperator {
 public:
  ScaledOperator(const TrilinosWrappers::SparseMatrix& a, const TrilinosVector& d) : a_(a), d_(d) {}
  void vmult(TrilinosVector& dst, const TrilinosVector& src) const {
    TrilinosVector tmp(src);
    tmp.scale(d_);
    a_.vmult(dst, tmp);
    dst.scale(d_);
  }

 private:
  const TrilinosWrappers::SparseMatrix& a_;
  const TrilinosVector& d_;
};

/// (D P D)^(-1) with the block upper triangular P = [A_uu  A_up; 0  S]: one AMG cycle on the
/// elastic block A_uu and one on the fixed-stress approximation S of the (positive) Schur
/// complement. With exact block solves, P^(-1) K differs from the identity only through S minus
/// the true Schur complement, so the Krylov count does not grow with the mesh once the AMG cycles
/// are mesh independent. All work is on locally owned entries; the product with A_up goes
/// through the distributed system matrix.
class BlockPreconditioner {
 public:
  BlockPreconditioner(const TrilinosWrappers::SparseMatrix& system,
                      const TrilinosWrappers::PreconditionAMG& amg_u,
                      const TrilinosWrappers::PreconditionAMG& amg_p,
                      const std::vector<IndexSet>& owned_blocks, const TrilinosVector& d,
                      MPI_Comm comm)
      : system_(system),
        amg_u_(amg_u),
        amg_p_(amg_p),
        owned_blocks_(owned_blocks),
        d_(d),
        comm_(comm) {}
  void vmult(TrilinosVector& dst, const TrilinosVector& src) const {
    const std::size_t n_u = owned_blocks_[0].n_elements(), n_p = owned_blocks_[1].n_elements();
    TrilinosVector su(owned_blocks_[0], comm_), yu(owned_blocks_[0], comm_);
    TrilinosVector sp(owned_blocks_[1], comm_), yp(owned_blocks_[1], comm_);
    TrilinosVector x(src), ax(src);
    const double* s = local_values(src);
    const double* d = local_values(d_);
    double* sp_v = local_values(sp);
    for (std::size_t k = 0; k < n_p; ++k) {
      sp_v[k] = s[n_u + k] / d[n_u + k];
    }
    amg_p_.vmult(yp, sp);
    // r_u - A_up y_p.
    x = 0.0;
    double* x_v = local_values(x);
    const double* yp_v = local_values(yp);
    for (std::size_t k = 0; k < n_p; ++k) {
      x_v[n_u + k] = yp_v[k];
    }
    system_.vmult(ax, x);
    const double* ax_v = local_values(ax);
    double* su_v = local_values(su);
    for (std::size_t k = 0; k < n_u; ++k) {
      su_v[k] = s[k] / d[k] - ax_v[k];
    }
    amg_u_.vmult(yu, su);
    const double* yu_v = local_values(yu);
    double* out = local_values(dst);
    for (std::size_t k = 0; k < n_u; ++k) {
      out[k] = yu_v[k] / d[k];
    }
    for (std::size_t k = 0; k < n_p; ++k) {
      out[n_u + k] = yp_v[k] / d[n_u + k];
    }
  }

 private:
  const TrilinosWrappers::SparseMatrix& system_;
  const TrilinosWrappers::PreconditionAMG& amg_u_;
  const TrilinosWrappers::PreconditionAMG& amg_p_;
  const std::vector<IndexSet>& owned_blocks_;
  const TrilinosVector& d_;
  MPI_Comm comm_;
};

}  // namespace

template <int dim>
void BiotSolver<dim>::Impl::initialize_elasticity_amg() {
  // Smoothed aggregation for elasticity needs the rigid body modes as its near null space:
  // dim translations and dim (dim - 1) / 2 rotations about the origin. The translations alone
  // (deal.II's constant modes) leave the rotations to be resolved by the smoother, and the cycle
  // then degrades as the mesh is refined. The displacement dofs of one support point are
  // consecutive (x, y[, z]), which "PDE equations" = dim relies on to amalgamate them into nodes.
  const unsigned int n_modes = dim == 2 ? 3 : 6;
  const IndexSet& rows = owned_blocks[0];
  const std::size_t n_rows = rows.n_elements();
  rigid_body_modes.assign(n_modes * n_rows, 0.0);
  std::map<types::global_dof_index, Point<dim>> support;
  DoFTools::map_dofs_to_support_points(*mapping, dof_handler, support);
  for (int d = 0; d < dim; ++d) {
    const IndexSet component =
        DoFTools::extract_dofs(dof_handler, fe->component_mask(FEValuesExtractors::Scalar(d)));
    for (const auto i : component) {
      if (!rows.is_element(i)) {
        continue;
      }
      const std::size_t row = rows.index_within_set(i);
      const Point<dim>& x = support.at(i);
      rigid_body_modes[d * n_rows + row] = 1.0;
      // Rotation about the axis normal to the plane (a, b): u_a = -x_b, u_b = x_a.
      const int pairs[3][2] = {{0, 1}, {1, 2}, {0, 2}};
      const unsigned int n_rot = dim == 2 ? 1 : 3;
      for (unsigned int r = 0; r < n_rot; ++r) {
        const int a = pairs[r][0], b = pairs[r][1];
        double value = 0.0;
        if (d == a) {
          value = -x[b];
        } else if (d == b) {
          value = x[a];
        }
        rigid_body_modes[(dim + r) * n_rows + row] = value;
      }
    }
  }
  TrilinosWrappers::PreconditionAMG::AdditionalData data;
  data.elliptic = true;
  data.higher_order_elements = degree_u > 1;
  data.smoother_sweeps = 2;
  // Aggregate along every matrix connection: on the radially graded annulus a positive drop
  // threshold removes the weak tangential couplings of the stretched cells, and the count grew
  // from 20 to 37 over three refinements (bench fem); with 0 it stays at 21-25.
  data.aggregation_threshold = 0.0;
  Teuchos::ParameterList list;
  std::unique_ptr<Epetra_MultiVector> unused_modes;
  data.set_parameters(list, unused_modes, precond_matrix.block(0, 0));
  list.set("PDE equations", dim);
  list.set("null space: type", "pre-computed");
  list.set("null space: dimension", static_cast<int>(n_modes));
  list.set("null space: vectors", rigid_body_modes.data());
  amg_u = std::make_unique<TrilinosWrappers::PreconditionAMG>();
  amg_u->initialize(precond_matrix.block(0, 0), list);
}

template <int dim>
void BiotSolver<dim>::Impl::solve_linear() {
  const auto t0 = std::chrono::steady_clock::now();
  if (prm.solver.linear_solver == LinearSolver::direct) {
    // MUMPS through Amesos: works on the distributed matrix; factorised once per matrix.
    if (!factorized) {
      direct.reset();
      direct = std::make_unique<TrilinosWrappers::SolverDirect>(
          direct_control, TrilinosWrappers::SolverDirect::AdditionalData(false, "Amesos_Mumps"));
      direct->initialize(matrix);
      factorized = true;
    }
    direct->solve(owned_solution, rhs);
  } else {
    if (!factorized) {
      scaling.reinit(owned, comm);
      double* d = local_values(scaling);
      std::size_t k = 0;
      for (const auto i : owned) {
        const double diag = i < n_u ? precond_matrix.block(0, 0).diag_element(i)
                                    : precond_matrix.block(1, 1).diag_element(i - n_u);
        d[k++] = 1.0 / std::sqrt(std::abs(diag));
      }
      initialize_elasticity_amg();
      TrilinosWrappers::PreconditionAMG::AdditionalData data_p;
      data_p.elliptic = true;
      data_p.smoother_sweeps = 2;
      data_p.aggregation_threshold = 0.02;
      amg_p = std::make_unique<TrilinosWrappers::PreconditionAMG>();
      amg_p->initialize(precond_matrix.block(1, 1), data_p);
      factorized = true;
    }
    // Solve (D A D) y = D b, x = D y: the residual of both equations counts equally.
    TrilinosVector b_scaled(rhs), y(owned_solution);
    b_scaled.scale(scaling);
    {
      double* yv = local_values(y);
      const double* d = local_values(scaling);
      for (unsigned int k = 0; k < owned.n_elements(); ++k) {
        yv[k] /= d[k];
      }
    }
    const ScaledOperator op(matrix, scaling);
    const BlockPreconditioner prec(matrix, *amg_u, *amg_p, owned_blocks, scaling, comm);
    SolverControl control(10000, prm.solver.linear_tolerance * b_scaled.l2_norm());
    // Flexible GMRES: the preconditioner contains a matrix product and two AMG cycles, and FGMRES
    // stays correct should any of them vary between applications.
    SolverFGMRES<TrilinosVector> gmres(control, SolverFGMRES<TrilinosVector>::AdditionalData(200));
    gmres.solve(op, y, b_scaled, prec);
    y.scale(scaling);
    owned_solution = y;
    stats.linear_iterations += control.last_step();
  }
  constraints.distribute(owned_solution);
  solution = owned_solution;
  stats.solve_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                            \
  template void BiotSolver<dim>::Impl::initialize_elasticity_amg(); \
  template void BiotSolver<dim>::Impl::solve_linear();
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
