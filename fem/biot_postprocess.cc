// Postprocessing of BiotSolver: fields and stresses at points (with the Mohr-Coulomb yield
// indicator), the pressure nodes, the consistent boundary flux, boundary forces, error norms
// against exact solutions, and the plastic strain at the quadrature points. Each rank works on
// its own cells; every answer is the same on every rank.

#include "fem/biot_solver_impl.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "fem/material/linear_poroelastic.h"
#include "fem/material/mohr_coulomb.h"

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

template <int dim>
std::vector<FieldSample> BiotSolver<dim>::evaluate(
    const std::vector<std::array<double, 3>>& points) const {
  auto& im = *impl_;
  std::vector<Point<dim>> xs(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (int d = 0; d < dim; ++d) {
      xs[k][d] = points[k][d];
    }
  }
  const auto located = im.locate_points(xs, "FEM evaluate");
  std::vector<FieldSample> out(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (located[k].owner != im.rank()) {
      continue;
    }
    const Point<dim>& x = xs[k];
    const auto& cell = located[k].cell;
    const Quadrature<dim> unit(located[k].unit);
    FEValues<dim> fe_values(*im.mapping, *im.fe, unit, update_values | update_gradients);
    fe_values.reinit(cell);
    std::vector<Vector<double>> values(1, Vector<double>(dim + 1));
    std::vector<std::vector<Tensor<1, dim>>> grads(1, std::vector<Tensor<1, dim>>(dim + 1));
    fe_values.get_function_values(im.solution, values);
    fe_values.get_function_gradients(im.solution, grads);
    Tensor<2, dim> grad_u;
    for (int d = 0; d < dim; ++d) {
      out[k].displacement[d] = values[0][d];
      grad_u[d] = grads[0][d];
      out[k].pressure_gradient[d] = grads[0][dim][d];
    }
    out[k].pressure = values[0][dim];
    const Voigt* tau = nullptr;
    if (im.prm.material.plasticity) {
      // Plastic stress of the nearest quadrature point of the cell.
      const QGauss<dim> cell_quadrature(im.degree_u + 1);
      FEValues<dim> qv(*im.mapping, *im.fe, cell_quadrature, update_quadrature_points);
      qv.reinit(cell);
      unsigned int nearest = 0;
      for (unsigned int q = 1; q < cell_quadrature.size(); ++q) {
        if (qv.quadrature_point(q).distance(x) < qv.quadrature_point(nearest).distance(x)) {
          nearest = q;
        }
      }
      tau = &im.tau_committed[cell->active_cell_index() * im.n_q_cell + nearest];
    }
    to_voigt(total_stress<dim>(grad_u, out[k].pressure, im.prm.material, im.prm.initial, tau),
             out[k].pressure, im.prm.material.biot_coefficient, out[k].total_stress,
             out[k].effective_stress);
    Voigt eff_tension;
    for (int c = 0; c < 6; ++c) {
      eff_tension[c] = -out[k].effective_stress[c];
    }
    out[k].yield_function =
        mohr_coulomb_yield(eff_tension, mohr_coulomb_properties(im.prm.material));
  }
  if (Utilities::MPI::n_mpi_processes(im.comm) == 1) {
    return out;
  }
  // Every rank returns every sample: the owner's values, summed with zeros elsewhere.
  constexpr std::size_t n_fields = 20;
  std::vector<double> flat(n_fields * out.size(), 0.0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    double* f = &flat[n_fields * k];
    const FieldSample& s = out[k];
    std::copy(s.displacement.begin(), s.displacement.end(), f);
    f[3] = s.pressure;
    std::copy(s.pressure_gradient.begin(), s.pressure_gradient.end(), f + 4);
    std::copy(s.total_stress.begin(), s.total_stress.end(), f + 7);
    std::copy(s.effective_stress.begin(), s.effective_stress.end(), f + 13);
    f[19] = s.yield_function;
  }
  Utilities::MPI::sum(flat, im.comm, flat);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double* f = &flat[n_fields * k];
    FieldSample& s = out[k];
    std::copy(f, f + 3, s.displacement.begin());
    s.pressure = f[3];
    std::copy(f + 4, f + 7, s.pressure_gradient.begin());
    std::copy(f + 7, f + 13, s.total_stress.begin());
    std::copy(f + 13, f + 19, s.effective_stress.begin());
    s.yield_function = f[19];
  }
  return out;
}

template <int dim>
void BiotSolver<dim>::pressure_nodes(std::vector<std::array<double, 3>>& points,
                                     std::vector<double>& pressures) const {
  const auto& im = *impl_;
  std::map<types::global_dof_index, Point<dim>> support;
  DoFTools::map_dofs_to_support_points(*im.mapping, im.dof_handler, support);
  // (dof, x, y, z, p) of this rank's pressure dofs, gathered from all ranks, sorted by dof.
  std::vector<double> mine;
  for (const auto& [dof, x] : support) {
    if (dof >= im.n_u && im.owned.is_element(dof)) {
      const auto a = to_array(x);
      mine.insert(mine.end(), {static_cast<double>(dof), a[0], a[1], a[2], im.solution[dof]});
    }
  }
  std::vector<std::array<double, 5>> merged;
  for (const auto& part : Utilities::MPI::all_gather(im.comm, mine)) {
    for (std::size_t k = 0; k + 4 < part.size(); k += 5) {
      merged.push_back({{part[k], part[k + 1], part[k + 2], part[k + 3], part[k + 4]}});
    }
  }
  std::sort(merged.begin(), merged.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  points.clear();
  pressures.clear();
  for (const auto& v : merged) {
    points.push_back({{v[1], v[2], v[3]}});
    pressures.push_back(v[4]);
  }
}

template <int dim>
double BiotSolver<dim>::boundary_flux(BoundaryId boundary) const {
  // Consistent (residual) flux: with w = 1 at the pressure nodes of the boundary and 0 elsewhere,
  // the mass balance gives  int_G q_out w = -int (storage rate) w - int (k/mu) grad p . grad w,
  // which converges faster than the gradient of p evaluated on the boundary. Each rank integrates
  // over its own cells; the parts are added.
  const auto& im = *impl_;
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);
  const IndexSet dofs = DoFTools::extract_boundary_dofs(
      im.dof_handler, im.fe->component_mask(p_ex), {static_cast<types::boundary_id>(boundary)});
  const QGauss<dim> quadrature(im.degree_u + 1);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature,
                   update_values | update_gradients | update_JxW_values);
  const unsigned int n_q = quadrature.size();
  const unsigned int dofs_per_cell = im.fe->n_dofs_per_cell();
  std::vector<types::global_dof_index> cell_dofs(dofs_per_cell);
  std::vector<Tensor<1, dim>> grad_p(n_q);
  std::vector<double> p_new(n_q), p_old(n_q), div_new(n_q), div_old(n_q);
  PoroelasticCoefficients coef;
  evaluate_linear_poroelastic(im.prm.material, n_q, coef);
  const bool transient = im.last_dt > 0.0;
  double flux = 0.0;
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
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
    fv[p_ex].get_function_gradients(im.solution, grad_p);
    if (transient) {
      fv[p_ex].get_function_values(im.solution, p_new);
      fv[p_ex].get_function_values(im.old_solution, p_old);
      fv[u_ex].get_function_divergences(im.solution, div_new);
      fv[u_ex].get_function_divergences(im.old_solution, div_old);
    }
    for (unsigned int q = 0; q < n_q; ++q) {
      double w = 0.0;
      Tensor<1, dim> grad_w;
      for (const unsigned int i : weighted) {
        w += fv[p_ex].value(i, q);
        grad_w += fv[p_ex].gradient(i, q);
      }
      double integrand = -coef.mobility[q] * (grad_p[q] * grad_w);
      if (transient) {
        integrand -= (coef.inverse_biot_modulus[q] * (p_new[q] - p_old[q]) +
                      coef.biot_coefficient[q] * (div_new[q] - div_old[q])) /
                     im.last_dt * w;
      }
      flux += integrand * fv.JxW(q);
    }
  }
  // Prescribed flux on other boundaries sharing nodes with this one is not subtracted: named
  // boundaries with flux conditions should not touch the one measured.
  return Utilities::MPI::sum(flux, im.comm);
}

template <int dim>
std::array<double, 3> BiotSolver<dim>::boundary_force(BoundaryId boundary) const {
  const auto& im = *impl_;
  const QGauss<dim - 1> face_quadrature(im.degree_u + 1);
  FEFaceValues<dim> fv(
      *im.mapping, *im.fe, face_quadrature,
      update_values | update_gradients | update_normal_vectors | update_JxW_values);
  std::vector<Vector<double>> values(face_quadrature.size(), Vector<double>(dim + 1));
  std::vector<std::vector<Tensor<1, dim>>> grads(face_quadrature.size(),
                                                 std::vector<Tensor<1, dim>>(dim + 1));
  std::vector<double> force(3, 0.0);
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() ||
          cell->face(f)->boundary_id() != static_cast<types::boundary_id>(boundary)) {
        continue;
      }
      fv.reinit(cell, f);
      fv.get_function_values(im.solution, values);
      fv.get_function_gradients(im.solution, grads);
      for (unsigned int q = 0; q < face_quadrature.size(); ++q) {
        Tensor<2, dim> grad_u;
        for (int d = 0; d < dim; ++d) {
          grad_u[d] = grads[q][d];
        }
        const auto st = total_stress<dim>(grad_u, values[q][dim], im.prm.material, im.prm.initial);
        const auto n = fv.normal_vector(q);
        for (int i = 0; i < dim; ++i) {
          for (int j = 0; j < dim; ++j) {
            force[i] += st.s[i][j] * n[j] * fv.JxW(q);
          }
        }
      }
    }
  }
  Utilities::MPI::sum(force, im.comm, force);
  return {{force[0], force[1], force[2]}};
}

template <int dim>
ErrorNorms BiotSolver<dim>::errors(const ExactSolution& exact) const {
  const auto& im = *impl_;
  const QGauss<dim> quadrature(im.degree_u + 2);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature,
                   update_values | update_quadrature_points | update_JxW_values);
  std::vector<Vector<double>> values(quadrature.size(), Vector<double>(dim + 1));
  std::vector<double> sq(4, 0.0);  // squared norms, in the order of ErrorNorms
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    fv.reinit(cell);
    fv.get_function_values(im.solution, values);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const auto x = to_array(fv.quadrature_point(q));
      const double w = fv.JxW(q);
      if (exact.displacement) {
        const auto u = exact.displacement(x);
        for (int d = 0; d < dim; ++d) {
          sq[0] += (values[q][d] - u[d]) * (values[q][d] - u[d]) * w;
          sq[1] += u[d] * u[d] * w;
        }
      }
      if (exact.pressure) {
        const double p = exact.pressure(x);
        sq[2] += (values[q][dim] - p) * (values[q][dim] - p) * w;
        sq[3] += p * p * w;
      }
    }
  }
  Utilities::MPI::sum(sq, im.comm, sq);
  ErrorNorms e;
  e.displacement_l2 = std::sqrt(sq[0]);
  e.displacement_l2_exact = std::sqrt(sq[1]);
  e.pressure_l2 = std::sqrt(sq[2]);
  e.pressure_l2_exact = std::sqrt(sq[3]);
  return e;
}

template <int dim>
void BiotSolver<dim>::plastic_points(std::vector<std::array<double, 3>>& points,
                                     std::vector<double>& plastic_strain) const {
  const auto& im = *impl_;
  points.clear();
  plastic_strain.clear();
  if (!im.prm.material.plasticity) {
    return;
  }
  const QGauss<dim> quadrature(im.degree_u + 1);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature, update_quadrature_points);
  const double two_g = 2.0 * im.prm.material.shear_modulus();
  std::vector<double> mine;  // x, y, z, |eps_p| of this rank's quadrature points
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    fv.reinit(cell);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const Voigt& t = im.tau_committed[cell->active_cell_index() * im.n_q_cell + q];
      double norm = 0.0;
      for (int k = 0; k < 6; ++k) {
        norm += t[k] * t[k] * (k < 3 ? 1.0 : 2.0);
      }
      const auto x = to_array(fv.quadrature_point(q));
      mine.insert(mine.end(), {x[0], x[1], x[2], std::sqrt(norm) / two_g});
    }
  }
  for (const auto& part : Utilities::MPI::all_gather(im.comm, mine)) {
    for (std::size_t k = 0; k + 3 < part.size(); k += 4) {
      points.push_back({{part[k], part[k + 1], part[k + 2]}});
      plastic_strain.push_back(part[k + 3]);
    }
  }
}

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                                             \
  template std::vector<FieldSample> BiotSolver<dim>::evaluate(                       \
      const std::vector<std::array<double, 3>>&) const;                              \
  template void BiotSolver<dim>::pressure_nodes(std::vector<std::array<double, 3>>&, \
                                                std::vector<double>&) const;         \
  template double BiotSolver<dim>::boundary_flux(BoundaryId) const;                  \
  template std::array<double, 3> BiotSolver<dim>::boundary_force(BoundaryId) const;  \
  template ErrorNorms BiotSolver<dim>::errors(const ExactSolution&) const;           \
  template void BiotSolver<dim>::plastic_points(std::vector<std::array<double, 3>>&, \
                                                std::vector<double>&) const;
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
