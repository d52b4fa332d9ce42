// Assembly of the poroelastic system of BiotSolver: the momentum balance and the mass balance
// (its sign flipped, for a positive pressure block) with the weights of storage, coupling and
// flow that select a steady, undrained or implicit Euler solve; boundary tractions and fluxes,
// body force, fluid source, point forces and platen forces; for the iterative solver the
// block-diagonal preconditioner matrix; and with plasticity each quadrature point's stress on the
// right-hand side and, under Newton, its consistent tangent (plastic_contribution).

#include "fem/biot_solver_impl.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>

#include <array>
#include <chrono>
#include <vector>

#include "fem/material/linear_poroelastic.h"
#include "fem/material/mohr_coulomb.h"

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

namespace {

/// Effective in-situ stress sigma_0 + alpha p0 I, tension positive.
Voigt effective_in_situ(const MaterialParameters& mat, const InitialState& init) {
  const double ap = mat.biot_coefficient * init.pore_pressure;
  return {{-init.sigma_H + ap, -init.sigma_h + ap, -init.sigma_v + ap, 0.0, 0.0, 0.0}};
}

template <int dim>
Voigt strain_voigt(const SymmetricTensor<2, dim>& e) {
  Voigt v{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  v[0] = e[0][0];
  v[1] = e[1][1];
  v[3] = e[0][1];
  if (dim == 3) {
    v[2] = e[dim - 1][dim - 1];
    v[4] = e[0][dim - 1];
    v[5] = e[1][dim - 1];
  }
  return v;
}

/// A stress in Voigt order as a symmetric tensor: its in-plane part in 2D.
template <int dim>
SymmetricTensor<2, dim> stress_tensor(const Voigt& v) {
  SymmetricTensor<2, dim> t;
  t[0][0] = v[0];
  t[1][1] = v[1];
  t[0][1] = v[3];
  if (dim == 3) {
    t[dim - 1][dim - 1] = v[2];
    t[0][dim - 1] = v[4];
    t[1][dim - 1] = v[5];
  }
  return t;
}

/// a : D : b for strains in Voigt order (tensor shear components): the shear entries count twice
/// in the double contraction a : (D b).
double voigt_contract(const Voigt& a, const VoigtMatrix& d, const Voigt& b) {
  double out = 0.0;
  for (int k = 0; k < 6; ++k) {
    if (a[k] == 0.0) {
      continue;
    }
    double db = 0.0;
    for (int l = 0; l < 6; ++l) {
      db += d[k][l] * b[l];
    }
    out += (k < 3 ? 1.0 : 2.0) * a[k] * db;
  }
  return out;
}

/// The boundary conditions on face f of a cell, added to its right-hand side: the traction
/// (normal stress, in-situ stress or traction vector) on the momentum balance, and the outward
/// flux on the mass balance, weighted like the flow term.
template <int dim>
void add_boundary_terms(const BoundaryConditions& boundary,
                        const typename DoFHandler<dim>::active_cell_iterator& cell,
                        const unsigned int f, const SymmetricTensor<2, dim>& sigma0,
                        const double c_flow, FEFaceValues<dim>& fe_face_values,
                        Vector<double>& cell_rhs) {
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);
  const unsigned int dofs_per_cell = fe_face_values.dofs_per_cell;
  const unsigned int n_fq = fe_face_values.n_quadrature_points;
  const auto bid = static_cast<BoundaryId>(cell->face(f)->boundary_id());
  for (const auto& c : boundary.mechanical) {
    if (c.boundary != bid ||
        (c.type != MechanicalType::normal_stress && c.type != MechanicalType::in_situ &&
         c.type != MechanicalType::traction)) {
      continue;
    }
    fe_face_values.reinit(cell, f);
    for (unsigned int q = 0; q < n_fq; ++q) {
      const Tensor<1, dim> n = fe_face_values.normal_vector(q);
      Tensor<1, dim> t;
      if (c.type == MechanicalType::normal_stress) {
        const double sigma_n =
            c.normal_stress_function
                ? c.normal_stress_function(to_array(fe_face_values.quadrature_point(q)))
                : c.value;
        t = -sigma_n * n;
      } else if (c.type == MechanicalType::in_situ) {
        t = sigma0 * n;
      } else if (c.traction_function) {
        const auto v = c.traction_function(to_array(fe_face_values.quadrature_point(q)));
        for (int d = 0; d < dim; ++d) {
          t[d] = v[d];
        }
      } else {
        for (int d = 0; d < dim; ++d) {
          t[d] = c.vector[d];
        }
      }
      for (unsigned int i = 0; i < dofs_per_cell; ++i) {
        cell_rhs(i) += (t * fe_face_values[u_ex].value(i, q)) * fe_face_values.JxW(q);
      }
    }
  }
  for (const auto& c : boundary.hydraulic) {
    if (c.boundary != bid || c.type != HydraulicType::flux) {
      continue;
    }
    // Outward flux q_n: the boundary term int_G q_n w of the (sign-flipped) mass balance.
    fe_face_values.reinit(cell, f);
    for (unsigned int q = 0; q < n_fq; ++q) {
      const double q_n =
          c.flux_function ? c.flux_function(to_array(fe_face_values.quadrature_point(q))) : c.value;
      for (unsigned int i = 0; i < dofs_per_cell; ++i) {
        cell_rhs(i) -= c_flow * q_n * fe_face_values[p_ex].value(i, q) * fe_face_values.JxW(q);
      }
    }
  }
}

}  // namespace

template <int dim>
void BiotSolver<dim>::Impl::assemble(double c_storage, double c_coupling, double c_flow) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::array<double, 3> key{{c_storage, c_coupling, c_flow}};
  const bool plastic = prm.material.plasticity;
  const bool newton = plastic && newton_assembly;
  // The tangent changes with the iterate: Newton assembles (and factorises) every iteration.
  const bool assemble_matrix = !factorized || key != matrix_key || newton;
  const bool iterative = prm.solver.linear_solver == LinearSolver::iterative;
  if (assemble_matrix) {
    matrix = 0.0;
    if (iterative) {
      precond_matrix = 0.0;
    }
  }
  FullMatrix<double> cell_precond(fe->n_dofs_per_cell(), fe->n_dofs_per_cell());
  rhs = 0.0;
  const QGauss<dim> quadrature(degree_u + 1);
  const QGauss<dim - 1> face_quadrature(degree_u + 1);
  FEValues<dim> fe_values(*mapping, *fe, quadrature,
                          update_values | update_gradients | update_JxW_values);
  FEFaceValues<dim> fe_face_values(
      *mapping, *fe, face_quadrature,
      update_values | update_normal_vectors | update_quadrature_points | update_JxW_values);
  const unsigned int dofs_per_cell = fe->n_dofs_per_cell();
  const unsigned int n_q = quadrature.size();
  FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
  Vector<double> cell_rhs(dofs_per_cell);
  std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);

  std::vector<SymmetricTensor<2, dim>> eps(dofs_per_cell);
  std::vector<double> div(dofs_per_cell), phi_p(dofs_per_cell);
  std::vector<Tensor<1, dim>> grad_p(dofs_per_cell), phi_u(dofs_per_cell);
  std::vector<double> old_div(n_q), old_p(n_q);
  Tensor<1, dim> body_force;
  for (int d = 0; d < dim; ++d) {
    body_force[d] = prm.sources.body_force[d];
  }
  const double fluid_source = prm.sources.fluid_source;
  std::vector<SymmetricTensor<2, dim>> eps_now(n_q);
  std::vector<Voigt> eps_voigt(dofs_per_cell);
  const MohrCoulombProperties mc = mohr_coulomb_properties(prm.material);
  const Voigt s0_eff = effective_in_situ(prm.material, prm.initial);
  PoroelasticCoefficients coef;
  evaluate_linear_poroelastic(prm.material, n_q, coef);

  SymmetricTensor<2, dim> sigma0;
  const double s0[3] = {-prm.initial.sigma_H, -prm.initial.sigma_h, -prm.initial.sigma_v};
  for (int d = 0; d < dim; ++d) {
    sigma0[d][d] = s0[d];
  }
  const double p0 = prm.initial.pore_pressure;

  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    fe_values.reinit(cell);
    cell_matrix = 0.0;
    cell_precond = 0.0;
    cell_rhs = 0.0;
    fe_values[u_ex].get_function_divergences(old_solution, old_div);
    fe_values[p_ex].get_function_values(old_solution, old_p);
    if (plastic) {
      fe_values[u_ex].get_function_symmetric_gradients(solution, eps_now);
    }
    for (unsigned int q = 0; q < n_q; ++q) {
      // Plasticity: the stress that the plastic strain puts on the right-hand side and, under
      // Newton at a yielding point, the consistent tangent D in place of C (plastic_contribution).
      SymmetricTensor<2, dim> tau_q;
      bool tangent_q = false;
      VoigtMatrix tangent{};
      if (plastic) {
        const PlasticContribution point =
            plastic_contribution(cell->active_cell_index() * n_q + q, strain_voigt<dim>(eps_now[q]),
                                 coef.lame_lambda[q], coef.shear_modulus[q], mc, s0_eff, newton);
        tau_q = stress_tensor<dim>(point.stress);
        tangent_q = point.consistent_tangent;
        tangent = point.tangent;
      }
      for (unsigned int k = 0; k < dofs_per_cell; ++k) {
        eps[k] = fe_values[u_ex].symmetric_gradient(k, q);
        div[k] = fe_values[u_ex].divergence(k, q);
        phi_p[k] = fe_values[p_ex].value(k, q);
        phi_u[k] = fe_values[u_ex].value(k, q);
        grad_p[k] = fe_values[p_ex].gradient(k, q);
        if (tangent_q) {
          eps_voigt[k] = strain_voigt<dim>(eps[k]);
        }
      }
      const double lambda = coef.lame_lambda[q];
      const double two_g = 2.0 * coef.shear_modulus[q];
      const double alpha = coef.biot_coefficient[q];
      const double storage = c_storage * coef.inverse_biot_modulus[q];
      const double coupling = c_coupling * alpha;
      const double flow = c_flow * coef.mobility[q];
      const double jxw = fe_values.JxW(q);
      for (unsigned int i = 0; i < dofs_per_cell; ++i) {
        // The cell matrix is needed even when the global matrix is kept: inhomogeneous
        // constraints enter the right-hand side through it.
        for (unsigned int j = 0; j < dofs_per_cell; ++j) {
          // The mass balance enters with a positive pressure block (its sign flipped), so that
          // the Schur complement and its fixed-stress approximation are positive definite.
          const double skeleton = tangent_q ? voigt_contract(eps_voigt[i], tangent, eps_voigt[j])
                                            : two_g * (eps[i] * eps[j]) + lambda * div[i] * div[j];
          cell_matrix(i, j) +=
              (skeleton - alpha * div[i] * phi_p[j] + coupling * phi_p[i] * div[j] +
               storage * phi_p[i] * phi_p[j] + flow * (grad_p[i] * grad_p[j])) *
              jxw;
        }
        if (iterative && assemble_matrix) {
          // Fixed-stress Schur complement: storage plus alpha^2/(lambda + 2G/dim).
          const double fixed_stress =
              storage + coupling * alpha / (lambda + two_g / static_cast<double>(dim));
          for (unsigned int j = 0; j < dofs_per_cell; ++j) {
            cell_precond(i, j) +=
                (two_g * (eps[i] * eps[j]) + lambda * div[i] * div[j] +
                 fixed_stress * phi_p[i] * phi_p[j] + flow * (grad_p[i] * grad_p[j])) *
                jxw;
          }
        }
        // Body force f on the displacement test functions; the fluid source q enters the mass
        // balance scaled like the flow term (dt in a transient step, none when undrained).
        cell_rhs(i) += (-(sigma0 * eps[i]) + (tau_q * eps[i]) - alpha * p0 * div[i] +
                        body_force * phi_u[i] + c_flow * fluid_source * phi_p[i] +
                        coupling * old_div[q] * phi_p[i] + storage * old_p[q] * phi_p[i]) *
                       jxw;
      }
    }
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) {
        continue;
      }
      add_boundary_terms(prm.boundary, cell, f, sigma0, c_flow, fe_face_values, cell_rhs);
    }
    cell->get_dof_indices(dof_indices);
    if (assemble_matrix) {
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dof_indices, matrix, rhs);
      if (iterative) {
        constraints.distribute_local_to_global(cell_precond, dof_indices, precond_matrix);
      }
    } else {
      constraints.distribute_local_to_global(cell_rhs, dof_indices, rhs, cell_matrix);
    }
  }
  for (const auto& [dofs, load] : point_loads) {
    constraints.distribute_local_to_global(load, dofs, rhs);
  }
  for (const auto& [dof, force] : platen_forces) {
    rhs(dof) += force;
  }
  rhs.compress(VectorOperation::add);
  if (assemble_matrix) {
    matrix.compress(VectorOperation::add);
    if (iterative) {
      precond_matrix.compress(VectorOperation::add);
    }
  }
  if (assemble_matrix) {
    matrix_key = key;
    factorized = false;
  }
  stats.assemble_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

#define SANDBRIDGE_BIOT_INSTANTIATE(dim) \
  template void BiotSolver<dim>::Impl::assemble(double, double, double);
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
