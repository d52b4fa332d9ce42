// The interface of BiotSolver with a near field: point forces in the momentum balance, flux and
// normal stress given point by point on a circular boundary (interpolated in the polar angle),
// and the pore pressure and the outward Darcy flux density at points, as a coupling exchanges
// them.

#include "fem/biot_solver_impl.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "fem/angular_interpolant.h"
#include "fem/material/linear_poroelastic.h"

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

template <int dim>
TrilinosVector BiotSolver<dim>::Impl::nodal_boundary_flux_density(BoundaryId boundary) const {
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);
  const auto id = static_cast<types::boundary_id>(boundary);
  const IndexSet dofs =
      DoFTools::extract_boundary_dofs(dof_handler, fe->component_mask(p_ex), {id});
  const QGauss<dim> quadrature(degree_u + 1);
  const QGauss<dim - 1> face_quadrature(degree_u + 1);
  FEValues<dim> fv(*mapping, *fe, quadrature, update_values | update_gradients | update_JxW_values);
  FEFaceValues<dim> ffv(*mapping, *fe, face_quadrature, update_values | update_JxW_values);
  const unsigned int n_q = quadrature.size();
  const unsigned int dofs_per_cell = fe->n_dofs_per_cell();
  std::vector<types::global_dof_index> cell_dofs(dofs_per_cell);
  std::vector<Tensor<1, dim>> grad_p(n_q);
  std::vector<double> p_new(n_q), p_old(n_q), div_new(n_q), div_old(n_q);
  PoroelasticCoefficients coef;
  evaluate_linear_poroelastic(prm.material, n_q, coef);
  const bool transient = last_dt > 0.0;
  const double source = prm.sources.fluid_source;
  // Residual fluxes F_i and boundary masses m_i = int_G w_i, added over ranks.
  TrilinosVector flux(owned, comm), mass(owned, comm);
  std::vector<types::global_dof_index> rows;
  std::vector<double> f_values, m_values;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    cell->get_dof_indices(cell_dofs);
    std::vector<unsigned int> weighted;
    for (unsigned int i = 0; i < dofs_per_cell; ++i) {
      if (dofs.is_element(cell_dofs[i])) {
        weighted.push_back(i);
      }
    }
    if (weighted.empty()) {
      continue;
    }
    fv.reinit(cell);
    fv[p_ex].get_function_gradients(solution, grad_p);
    if (transient) {
      fv[p_ex].get_function_values(solution, p_new);
      fv[p_ex].get_function_values(old_solution, p_old);
      fv[u_ex].get_function_divergences(solution, div_new);
      fv[u_ex].get_function_divergences(old_solution, div_old);
    }
    rows.clear();
    f_values.assign(weighted.size(), 0.0);
    m_values.assign(weighted.size(), 0.0);
    for (std::size_t j = 0; j < weighted.size(); ++j) {
      const unsigned int i = weighted[j];
      rows.push_back(cell_dofs[i]);
      for (unsigned int q = 0; q < n_q; ++q) {
        const double w = fv[p_ex].value(i, q);
        double integrand = source * w - coef.mobility[q] * (grad_p[q] * fv[p_ex].gradient(i, q));
        if (transient) {
          integrand -= (coef.inverse_biot_modulus[q] * (p_new[q] - p_old[q]) +
                        coef.biot_coefficient[q] * (div_new[q] - div_old[q])) /
                       last_dt * w;
        }
        f_values[j] += integrand * fv.JxW(q);
      }
    }
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() != id) {
        continue;
      }
      ffv.reinit(cell, f);
      for (std::size_t j = 0; j < weighted.size(); ++j) {
        for (unsigned int q = 0; q < face_quadrature.size(); ++q) {
          m_values[j] += ffv[p_ex].value(weighted[j], q) * ffv.JxW(q);
        }
      }
    }
    flux.add(rows, f_values);
    mass.add(rows, m_values);
  }
  flux.compress(VectorOperation::add);
  mass.compress(VectorOperation::add);
  TrilinosVector density(owned, comm);
  for (const auto i : owned) {
    const double m = mass(i);
    if (i >= n_u && m > 0.0) {
      density(i) = flux(i) / m;
    }
  }
  density.compress(VectorOperation::insert);
  TrilinosVector ghosted(owned, relevant, comm);
  ghosted = density;
  return ghosted;
}

template <int dim>
void BiotSolver<dim>::set_point_forces(const std::vector<std::array<double, 3>>& points,
                                       const std::vector<std::array<double, 3>>& forces) {
  if (points.size() != forces.size()) {
    throw std::invalid_argument("BiotSolver::set_point_forces: points and forces differ in size");
  }
  auto& im = *impl_;
  std::vector<Point<dim>> x(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (int d = 0; d < dim; ++d) {
      x[k][d] = points[k][d];
    }
  }
  const auto located = im.locate_points(x, "BiotSolver::set_point_forces");
  im.point_loads.clear();
  const FEValuesExtractors::Vector u_ex(0);
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (located[k].owner != im.rank()) {
      continue;
    }
    Tensor<1, dim> f;
    for (int d = 0; d < dim; ++d) {
      f[d] = forces[k][d];
    }
    const auto& cell = located[k].cell;
    const Point<dim>& unit = located[k].unit;
    FEValues<dim> fv(*im.mapping, *im.fe, Quadrature<dim>(unit), update_values);
    fv.reinit(cell);
    Vector<double> load(im.fe->n_dofs_per_cell());
    for (unsigned int i = 0; i < load.size(); ++i) {
      load[i] = f * fv[u_ex].value(i, 0);
    }
    std::vector<types::global_dof_index> dofs(load.size());
    cell->get_dof_indices(dofs);
    im.point_loads.emplace_back(dofs, load);
  }
}

template <int dim>
void BiotSolver<dim>::set_boundary_flux_at_points(BoundaryId boundary,
                                                  const std::vector<std::array<double, 3>>& points,
                                                  const std::vector<double>& flux) {
  auto& im = *impl_;
  const std::string what = "BiotSolver::set_boundary_flux_at_points";
  im.require_circular_boundary(boundary, what);
  const AngularInterpolant q_n(points, flux, im.prm.mesh.geometry == Geometry::annulus, what);
  auto& conditions = im.prm.boundary.hydraulic;
  bool had_pressure = false;
  for (const auto& c : conditions) {
    had_pressure = had_pressure || (c.boundary == boundary && c.type == HydraulicType::pressure);
  }
  conditions.erase(
      std::remove_if(conditions.begin(), conditions.end(),
                     [&](const HydraulicCondition& c) { return c.boundary == boundary; }),
      conditions.end());
  HydraulicCondition c;
  c.boundary = boundary;
  c.type = HydraulicType::flux;
  c.flux_function = [q_n](const std::array<double, 3>& x) { return q_n(x); };
  conditions.push_back(c);
  if (had_pressure) {
    im.setup_constraints();  // the boundary's pressure nodes are free now
  }
}

template <int dim>
void BiotSolver<dim>::set_boundary_normal_stress_at_points(
    BoundaryId boundary, const std::vector<std::array<double, 3>>& points,
    const std::vector<double>& normal_stress) {
  auto& im = *impl_;
  const std::string what = "BiotSolver::set_boundary_normal_stress_at_points";
  im.require_circular_boundary(boundary, what);
  const AngularInterpolant sigma_n(points, normal_stress, im.prm.mesh.geometry == Geometry::annulus,
                                   what);
  auto& conditions = im.prm.boundary.mechanical;
  bool had_constraint = false;
  for (const auto& c : conditions) {
    had_constraint =
        had_constraint ||
        (c.boundary == boundary &&
         (c.type == MechanicalType::fixed || c.type == MechanicalType::roller ||
          c.type == MechanicalType::displacement || c.type == MechanicalType::rigid_platen));
  }
  conditions.erase(
      std::remove_if(conditions.begin(), conditions.end(),
                     [&](const MechanicalCondition& c) { return c.boundary == boundary; }),
      conditions.end());
  MechanicalCondition c;
  c.boundary = boundary;
  c.type = MechanicalType::normal_stress;
  c.normal_stress_function = [sigma_n](const std::array<double, 3>& x) { return sigma_n(x); };
  conditions.push_back(c);
  if (had_constraint) {
    im.setup_constraints();  // the boundary's displacements are free now
  }
}

template <int dim>
std::vector<double> BiotSolver<dim>::pressure_at(
    const std::vector<std::array<double, 3>>& points) const {
  const auto& im = *impl_;
  std::vector<Point<dim>> xs(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (int d = 0; d < dim; ++d) {
      xs[k][d] = points[k][d];
    }
  }
  const auto located = im.locate_points(xs, "BiotSolver::pressure_at");
  return im.pressure_component_at(im.solution, located);
}

template <int dim>
std::vector<double> BiotSolver<dim>::boundary_flux_density_at(
    BoundaryId boundary, const std::vector<std::array<double, 3>>& points) const {
  const auto& im = *impl_;
  im.require_boundary(boundary, "BiotSolver::boundary_flux_density_at");
  const auto located =
      im.locate_on_boundary(boundary, points, "BiotSolver::boundary_flux_density_at");
  const TrilinosVector density = im.nodal_boundary_flux_density(boundary);
  // The Q1 trace: on a face, the shape functions of the nodes off the face vanish.
  return im.pressure_component_at(density, located);
}

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                                                        \
  template TrilinosVector BiotSolver<dim>::Impl::nodal_boundary_flux_density(BoundaryId) const; \
  template void BiotSolver<dim>::set_point_forces(const std::vector<std::array<double, 3>>&,    \
                                                  const std::vector<std::array<double, 3>>&);   \
  template void BiotSolver<dim>::set_boundary_flux_at_points(                                   \
      BoundaryId, const std::vector<std::array<double, 3>>&, const std::vector<double>&);       \
  template void BiotSolver<dim>::set_boundary_normal_stress_at_points(                          \
      BoundaryId, const std::vector<std::array<double, 3>>&, const std::vector<double>&);       \
  template std::vector<double> BiotSolver<dim>::pressure_at(                                    \
      const std::vector<std::array<double, 3>>&) const;                                         \
  template std::vector<double> BiotSolver<dim>::boundary_flux_density_at(                       \
      BoundaryId, const std::vector<std::array<double, 3>>&) const;
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
