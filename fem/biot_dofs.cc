// Degrees of freedom of BiotSolver: the Q2/Q1 or Q1/Q1 element, the component-wise numbering
// (displacements before pressures), the constraints of the boundary conditions (Dirichlet,
// rollers, rigid platens, pinned rigid body modes) and the sparsity patterns of the system and,
// for the iterative solver, of its block preconditioner.

#include "fem/biot_solver_impl.h"

#include <deal.II/base/function.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/lac/block_sparsity_pattern.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

template <int dim>
void BiotSolver<dim>::Impl::setup() {
  make_mesh(prm.mesh, tria);
  degree_u = prm.solver.element == Element::taylor_hood ? 2 : 1;
  mapping = std::make_unique<MappingQ<dim>>(prm.mesh.geometry == Geometry::column ? 1 : 2);
  fe = std::make_unique<FESystem<dim>>(FE_Q<dim>(degree_u), dim, FE_Q<dim>(1), 1);
  dof_handler.reinit(tria);
  dof_handler.distribute_dofs(*fe);
  // No bandwidth renumbering: the displacement dofs of one support point stay consecutive, as
  // the elasticity AMG expects (initialize_elasticity_amg). Component-wise numbering puts all
  // displacement dofs before all pressure dofs, each rank owning a contiguous range in each.
  std::vector<unsigned int> block_component(dim + 1, 0);
  block_component[dim] = 1;
  DoFRenumbering::component_wise(dof_handler, block_component);
  const auto per_block = DoFTools::count_dofs_per_fe_block(dof_handler, block_component);
  n_u = per_block[0];
  const auto n = dof_handler.n_dofs();
  owned = dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
  owned_blocks = {owned.get_view(0, n_u), owned.get_view(n_u, n)};
  relevant_blocks = {relevant.get_view(0, n_u), relevant.get_view(n_u, n)};

  owned_solution.reinit(owned, comm);
  rhs.reinit(owned, comm);
  for (const auto i : owned) {
    if (i >= n_u) {
      owned_solution[i] = prm.initial.pore_pressure;
    }
  }
  owned_solution.compress(VectorOperation::insert);
  solution.reinit(owned, relevant, comm);
  solution = owned_solution;
  old_solution = solution;
  n_q_cell = QGauss<dim>(degree_u + 1).size();
  if (prm.material.plasticity) {
    tau_committed.assign(tria.n_active_cells() * n_q_cell, Voigt{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}});
    tau_iter = tau_committed;
  }
  setup_constraints();
}

template <int dim>
void BiotSolver<dim>::Impl::pin_rigid_body_modes() {
  if (dim != 2 || prm.mesh.geometry != Geometry::annulus) {
    throw std::invalid_argument(
        "BiotSolver: pinning the rigid body modes needs a full annulus in 2D");
  }
  // (point on the outer circle, displacement component held there)
  const double r = prm.mesh.outer_radius;
  const std::array<std::pair<Point<dim>, unsigned int>, 3> pins = {
      {{Point<dim>(r, 0.0), 1u}, {Point<dim>(0.0, r), 0u}, {Point<dim>(-r, 0.0), 1u}}};
  const unsigned int per_vertex = fe->n_dofs_per_vertex();
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (cell->is_artificial()) {
      continue;
    }
    for (const unsigned int v : cell->vertex_indices()) {
      for (const auto& [where, component] : pins) {
        if (cell->vertex(v).distance(where) > 1e-9 * r) {
          continue;
        }
        for (unsigned int j = 0; j < per_vertex; ++j) {
          const unsigned int local = v * per_vertex + j;
          if (fe->system_to_component_index(local).first != component) {
            continue;
          }
          const auto dof = cell->vertex_dof_index(v, j);
          if (relevant.is_element(dof) && !constraints.is_constrained(dof)) {
            constraints.add_line(dof);
          }
        }
      }
    }
  }
}

template <int dim>
void BiotSolver<dim>::Impl::setup_constraints() {
  constraints.clear();
  constraints.reinit(relevant);
  const FEValuesExtractors::Vector displacement(0);
  const FEValuesExtractors::Scalar pressure(dim);
  const ComponentMask u_mask = fe->component_mask(displacement);
  const ComponentMask p_mask = fe->component_mask(pressure);
  const std::string mech_entry = "FEM boundary conditions/Mechanical";
  platen_forces.clear();

  for (const auto& c : prm.boundary.mechanical) {
    const auto id = static_cast<types::boundary_id>(c.boundary);
    const int axis = normal_axis(c.boundary, dim);
    if ((c.type == MechanicalType::roller || c.type == MechanicalType::rigid_platen) && axis < 0) {
      throw std::invalid_argument(not_allowed(mech_entry, boundary_name(c.boundary),
                                              "roller and rigid platen need a plane boundary "
                                              "(symmetry, column sides, bottom or top)"));
    }
    if (c.type == MechanicalType::fixed) {
      VectorTools::interpolate_boundary_values(
          *mapping, dof_handler, id, Functions::ZeroFunction<dim>(dim + 1), constraints, u_mask);
    } else if (c.type == MechanicalType::roller || c.type == MechanicalType::displacement) {
      const unsigned int comp =
          c.type == MechanicalType::roller ? static_cast<unsigned int>(axis) : c.component;
      std::vector<double> values(dim + 1, 0.0);
      values[comp] = c.type == MechanicalType::roller ? 0.0 : c.value;
      std::vector<bool> mask(dim + 1, false);
      mask[comp] = true;
      VectorTools::interpolate_boundary_values(*mapping, dof_handler, id,
                                               Functions::ConstantFunction<dim>(values),
                                               constraints, ComponentMask(mask));
    }
  }
  for (const auto& c : prm.boundary.hydraulic) {
    if (c.type == HydraulicType::pressure) {
      std::vector<double> values(dim + 1, 0.0);
      values[dim] = c.value;
      VectorTools::interpolate_boundary_values(
          *mapping, dof_handler, static_cast<types::boundary_id>(c.boundary),
          Functions::ConstantFunction<dim>(values), constraints, p_mask);
    }
  }
  if (prm.boundary.pin_rigid_body_modes) {
    pin_rigid_body_modes();
  }
  // Rigid platens last: every normal displacement on the platen follows one master dof, the
  // lowest unconstrained one over all ranks.
  for (const auto& c : prm.boundary.mechanical) {
    if (c.type != MechanicalType::rigid_platen) {
      continue;
    }
    const int axis = normal_axis(c.boundary, dim);
    std::vector<bool> mask(dim + 1, false);
    mask[axis] = true;
    const IndexSet dofs = DoFTools::extract_boundary_dofs(
        dof_handler, ComponentMask(mask), {static_cast<types::boundary_id>(c.boundary)});
    types::global_dof_index master = numbers::invalid_dof_index;
    for (const auto i : dofs) {
      if (!constraints.is_constrained(i)) {
        master = std::min(master, i);
      }
    }
    master = Utilities::MPI::min(master, comm);
    for (const auto i : dofs) {
      if (i == master || constraints.is_constrained(i)) {
        continue;
      }
      constraints.add_line(i);
      constraints.add_entry(i, master, 1.0);
    }
    if (master != numbers::invalid_dof_index && owned.is_element(master)) {
      // Compression positive: the force pushes against the outward normal.
      platen_forces.emplace_back(master, -c.value * normal_sign(c.boundary));
    }
  }
  constraints.close();
  reinit_matrices();
}

template <int dim>
void BiotSolver<dim>::Impl::reinit_matrices() {
  // The factorisation refers to the matrix: release it before the matrix is rebuilt.
  direct.reset();
  amg_u.reset();
  amg_p.reset();
  DynamicSparsityPattern dsp(relevant);
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, owned, comm, relevant);
  matrix.reinit(owned, owned, dsp, comm);
  if (prm.solver.linear_solver == LinearSolver::iterative) {
    // Diagonal blocks only: displacement-displacement and pressure-pressure.
    Table<2, DoFTools::Coupling> coupling(dim + 1, dim + 1);
    for (int a = 0; a <= dim; ++a) {
      for (int b = 0; b <= dim; ++b) {
        coupling[a][b] = (a < dim) == (b < dim) ? DoFTools::always : DoFTools::none;
      }
    }
    BlockDynamicSparsityPattern bdsp(relevant_blocks);
    DoFTools::make_sparsity_pattern(dof_handler, coupling, bdsp, constraints, false,
                                    Utilities::MPI::this_mpi_process(comm));
    SparsityTools::distribute_sparsity_pattern(bdsp, owned, comm, relevant);
    precond_matrix.reinit(owned_blocks, bdsp, comm);
  }
  factorized = false;
}

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                       \
  template void BiotSolver<dim>::Impl::setup();                \
  template void BiotSolver<dim>::Impl::setup_constraints();    \
  template void BiotSolver<dim>::Impl::pin_rigid_body_modes(); \
  template void BiotSolver<dim>::Impl::reinit_matrices();
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
