// BiotSolver<dim>: construction, boundary conditions, the solves in time (steady, undrained,
// implicit Euler), state save and restore, and statistics. The explicit instantiation of the
// class here also instantiates the Impl and its members defined in biot_solver_impl.h.

#include "fem/biot_solver_impl.h"

#include <deal.II/base/mpi.h>

#include <mpi.h>
#include <p4est.h>
#include <sc.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

namespace {

/// Trilinos and p4est need MPI. A program that did not initialise it (a test, a serial tool) gets
/// MPI and p4est initialised here and MPI finalised at exit. (deal.II's MPI_InitFinalize is not
/// used as a function static: its destructor would run after deal.II's own vector pools are gone.)
void ensure_mpi_initialized() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    MPI_Init(nullptr, nullptr);
    sc_init(MPI_COMM_WORLD, 0, 0, nullptr, SC_LP_SILENT);
    p4est_init(nullptr, SC_LP_SILENT);
    std::atexit([] {
      int finalized = 0;
      MPI_Finalized(&finalized);
      if (!finalized) {
        MPI_Finalize();
      }
    });
  }
}

}  // namespace

template <int dim>
BiotSolver<dim>::BiotSolver(BiotParameters parameters) {
  // Before any Trilinos object exists: their constructors query MPI.
  ensure_mpi_initialized();
  impl_ = std::make_unique<Impl>(std::move(parameters));
  impl_->prm.check(dim);
  impl_->setup();
}

template <int dim>
BiotSolver<dim>::~BiotSolver() = default;

template <int dim>
void BiotSolver<dim>::set_boundary_conditions(const BoundaryConditions& conditions) {
  conditions.check(impl_->prm.mesh, dim);
  impl_->prm.boundary = conditions;
  impl_->setup_constraints();
}

template <int dim>
const BiotParameters& BiotSolver<dim>::parameters() const {
  return impl_->prm;
}

template <int dim>
void BiotSolver<dim>::Impl::step(double c_storage, double c_coupling, double c_flow) {
  stats = SolveStatistics();
  old_solution = solution;
  if (!prm.material.plasticity) {
    assemble(c_storage, c_coupling, c_flow);
    solve_linear();
    last_iterations = 1;
    return;
  }
  last_residuals.clear();
  if (prm.solver.nonlinear_solver == NonlinearSolver::newton) {
    step_newton(c_storage, c_coupling, c_flow);
  } else {
    step_fixed_point(c_storage, c_coupling, c_flow);
  }
}

template <int dim>
void BiotSolver<dim>::solve_steady() {
  bool has_pressure = false;
  for (const auto& c : impl_->prm.boundary.hydraulic) {
    has_pressure = has_pressure || c.type == HydraulicType::pressure;
  }
  if (!has_pressure) {
    throw std::invalid_argument(not_allowed("FEM boundary conditions/Hydraulic", "",
                                            "a steady solve needs a pressure condition on at "
                                            "least one boundary"));
  }
  impl_->step(0.0, 0.0, 1.0);
  impl_->last_dt = 0.0;
}

template <int dim>
void BiotSolver<dim>::solve_undrained() {
  impl_->step(1.0, 1.0, 0.0);
  impl_->last_dt = 0.0;
}

template <int dim>
void BiotSolver<dim>::advance(double dt) {
  if (!(dt > 0.0)) {
    throw std::invalid_argument(
        not_allowed("FEM solver/Time step", std::to_string(dt), "the time step must be positive"));
  }
  impl_->step(1.0, 1.0, dt);
  impl_->time += dt;
  impl_->last_dt = dt;
}

template <int dim>
void BiotSolver<dim>::run() {
  const auto& s = impl_->prm.solver;
  if (s.mode == Mode::steady) {
    solve_steady();
    return;
  }
  if (s.undrained_initial_step) {
    solve_undrained();
  }
  for (unsigned int n = 0; n < s.n_time_steps; ++n) {
    advance(s.time_step);
  }
}

template <int dim>
double BiotSolver<dim>::time() const {
  return impl_->time;
}
template <int dim>
std::size_t BiotSolver<dim>::n_dofs() const {
  return impl_->dof_handler.n_dofs();
}
template <int dim>
std::size_t BiotSolver<dim>::n_displacement_dofs() const {
  return impl_->n_u;
}
template <int dim>
std::size_t BiotSolver<dim>::n_cells() const {
  return impl_->tria.n_global_active_cells();
}

template <int dim>
unsigned int BiotSolver<dim>::n_ranks() const {
  return Utilities::MPI::n_mpi_processes(impl_->comm);
}

template <int dim>
unsigned int BiotSolver<dim>::rank() const {
  return impl_->rank();
}

template <int dim>
unsigned int BiotSolver<dim>::last_nonlinear_iterations() const {
  return impl_->last_iterations;
}

template <int dim>
std::vector<double> BiotSolver<dim>::last_nonlinear_residuals() const {
  return impl_->last_residuals;
}

template <int dim>
SolveStatistics BiotSolver<dim>::last_statistics() const {
  SolveStatistics s = impl_->stats;
  s.nonlinear_iterations = impl_->last_iterations;
  return s;
}

template <int dim>
BiotState BiotSolver<dim>::save_state() const {
  const auto& im = *impl_;
  BiotState s;
  TrilinosVector old_owned(im.owned, im.comm);
  old_owned = im.old_solution;
  s.solution.assign(im.owned_solution.begin(), im.owned_solution.end());
  s.old_solution.assign(old_owned.begin(), old_owned.end());
  s.time = im.time;
  s.plastic_stress.reserve(6 * im.tau_committed.size());
  for (const auto& t : im.tau_committed) {
    s.plastic_stress.insert(s.plastic_stress.end(), t.begin(), t.end());
  }
  return s;
}

template <int dim>
void BiotSolver<dim>::restore_state(const BiotState& state) {
  auto& im = *impl_;
  if (state.solution.size() != im.owned.n_elements() ||
      state.old_solution.size() != im.owned.n_elements()) {
    throw std::invalid_argument("BiotSolver::restore_state: state has the wrong size");
  }
  std::copy(state.solution.begin(), state.solution.end(), im.owned_solution.begin());
  im.solution = im.owned_solution;
  TrilinosVector old_owned(im.owned, im.comm);
  std::copy(state.old_solution.begin(), state.old_solution.end(), old_owned.begin());
  im.old_solution = old_owned;
  im.time = state.time;
  if (state.plastic_stress.size() == 6 * im.tau_committed.size()) {
    for (std::size_t i = 0; i < im.tau_committed.size(); ++i) {
      std::copy(state.plastic_stress.begin() + 6 * i, state.plastic_stress.begin() + 6 * i + 6,
                im.tau_committed[i].begin());
    }
  }
}

template class BiotSolver<2>;
template class BiotSolver<3>;

}  // namespace sandbridge::fem
