// Mohr-Coulomb plasticity in BiotSolver: at a quadrature point the return of the trial stress
// and its linearisation (plastic_contribution, which assemble() calls); over the mesh the
// initial-stress (fixed-point) iteration with Aitken relaxation and Newton's iteration on the
// consistent tangent; and the loading path whose failed increments are cut in half. The return
// mapping and its derivative themselves are fem/material/mohr_coulomb.

#include "fem/biot_solver_impl.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "fem/material/mohr_coulomb.h"

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

namespace {

/// sigma_0' + C : eps for a 3D strain in Voigt order (tensor shear components).
Voigt elastic_trial(const Voigt& s0_eff, const Voigt& eps, double lambda, double shear) {
  const double tr = eps[0] + eps[1] + eps[2];
  Voigt out;
  for (int k = 0; k < 6; ++k) {
    out[k] = s0_eff[k] + 2.0 * shear * eps[k] + (k < 3 ? lambda * tr : 0.0);
  }
  return out;
}

}  // namespace

template <int dim>
PlasticContribution BiotSolver<dim>::Impl::plastic_contribution(std::size_t point,
                                                                const Voigt& eps_k, double lambda,
                                                                double shear,
                                                                const MohrCoulombProperties& mc,
                                                                const Voigt& s0_eff, bool newton) {
  // Initial-stress iteration: the plastic stress tau = C : eps_p of the current iterate enters
  // the right-hand side; the matrix stays elastic. Newton: the skeleton's stress
  // sigma'(eps) = return(trial) is linearised about the iterate eps_k,
  //   sigma'(eps) ~ sigma'(eps_k) + D (eps - eps_k),  D = d sigma' / d eps (consistent),
  // so the matrix takes D and the right-hand side the stress
  //   tau_N = D eps_k + sigma'_0 - sigma'(eps_k)
  // in place of tau (with D = C, tau_N = tau: an elastic point enters both alike).
  PlasticContribution out;
  const Voigt trial_total = elastic_trial(s0_eff, eps_k, lambda, shear);
  Voigt trial = trial_total;
  for (int c = 0; c < 6; ++c) {
    trial[c] -= tau_committed[point][c];
  }
  Voigt ret;
  if (newton) {
    const MohrCoulombResult r = mohr_coulomb_return_with_tangent(trial, mc);
    ret = r.stress;
    out.consistent_tangent = r.type != MohrCoulombReturnType::elastic;
    if (out.consistent_tangent) {
      out.tangent = mohr_coulomb_algorithmic_tangent(r.dstress_dtrial, lambda, shear);
    }
  } else {
    bool yielded = false;
    ret = mohr_coulomb_return(trial, mc, yielded);
  }
  Voigt& tau = tau_iter[point];
  for (int c = 0; c < 6; ++c) {
    tau[c] = trial_total[c] - ret[c];
  }
  out.stress = tau;
  if (out.consistent_tangent) {
    for (int k = 0; k < 6; ++k) {
      double d_eps = 0.0;
      for (int l = 0; l < 6; ++l) {
        d_eps += out.tangent[k][l] * eps_k[l];
      }
      out.stress[k] = d_eps + s0_eff[k] - ret[k];
    }
  }
  return out;
}

template <int dim>
void BiotSolver<dim>::Impl::step_fixed_point(double c_storage, double c_coupling, double c_flow) {
  // Fixed-point (initial stress) iteration with Aitken relaxation on the displacement block.
  // Sums over the displacement entries run over this rank's share and are added over ranks.
  newton_assembly = false;
  const std::size_t n_u_owned = owned_blocks[0].n_elements();
  const TrilinosVector start(owned_solution);
  TrilinosVector x(owned_solution), r(owned_solution), r_prev(owned_solution);
  double omega = 1.0;
  const auto& s = prm.solver;
  for (unsigned int it = 0; it < s.max_nonlinear_iterations; ++it) {
    solution = x;
    assemble(c_storage, c_coupling, c_flow);
    solve_linear();
    r = owned_solution;
    r -= x;
    const double* rv = local_values(r);
    const double* rp = local_values(r_prev);
    if (it > 0) {
      std::vector<double> sums(2, 0.0);
      for (std::size_t i = 0; i < n_u_owned; ++i) {
        const double d = rv[i] - rp[i];
        sums[0] += rp[i] * d;
        sums[1] += d * d;
      }
      Utilities::MPI::sum(sums, comm, sums);
      if (sums[1] > 0.0) {
        omega = std::clamp(-omega * sums[0] / sums[1], 0.05, 5.0);
      }
    }
    x.add(omega, r);
    std::vector<double> norms(2, 0.0);  // step, total
    const double* xv = local_values(x);
    const double* sv = local_values(start);
    for (std::size_t i = 0; i < n_u_owned; ++i) {
      norms[0] += omega * omega * rv[i] * rv[i];
      norms[1] += (xv[i] - sv[i]) * (xv[i] - sv[i]);
    }
    Utilities::MPI::sum(norms, comm, norms);
    r_prev = r;
    last_iterations = it + 1;
    if (std::sqrt(norms[0]) <= s.nonlinear_tolerance * std::sqrt(norms[1]) || norms[1] == 0.0) {
      // Plastic stress of the accepted iterate.
      solution = x;
      assemble(c_storage, c_coupling, c_flow);
      owned_solution = x;
      solution = x;
      tau_committed = tau_iter;
      return;
    }
  }
  throw NonlinearSolveError("FEM: the Mohr-Coulomb fixed-point iteration did not converge in " +
                            std::to_string(s.max_nonlinear_iterations) +
                            " iterations (Maximum nonlinear iterations)");
}

template <int dim>
void BiotSolver<dim>::Impl::step_newton(double c_storage, double c_coupling, double c_flow) {
  // Newton on the global residual r(x) = b - A(x): assemble() at the iterate x gives the tangent
  // J(x) and the right-hand side b_N = b - A(x) + J(x) x, so r = b_N - J x, and solving
  // J y = b_N gives the next iterate y (inhomogeneous constraints applied as in the linear
  // solves). Norms over the displacement rows that no constraint fixes; the pressure rows are
  // linear and are met by every solve.
  const std::size_t n_u_owned = owned_blocks[0].n_elements();
  const auto& s = prm.solver;
  // A residual this small relative to the right-hand side is at the rounding level of the
  // direct solver, or within the iterative solver's tolerance: it cannot be reduced further.
  const double floor_factor =
      s.linear_solver == LinearSolver::direct ? 1e-11 : 10.0 * s.linear_tolerance;
  // A residual that grows by this factor over the first one is divergence, not the transient
  // growth of a Newton step that changes the active set.
  const double divergence_factor = 1e6;
  TrilinosVector x(owned_solution), r(owned_solution), b(owned_solution);
  double r0 = 0.0;
  newton_assembly = true;
  for (unsigned int it = 0;; ++it) {
    solution = x;
    assemble(c_storage, c_coupling, c_flow);
    matrix.vmult(r, x);
    r.sadd(-1.0, 1.0, rhs);
    b = rhs;
    constraints.set_zero(r);
    constraints.set_zero(b);
    std::vector<double> sums(2, 0.0);  // |r_u|^2, |b_u|^2
    const double* rv = local_values(r);
    const double* bv = local_values(b);
    for (std::size_t i = 0; i < n_u_owned; ++i) {
      sums[0] += rv[i] * rv[i];
      sums[1] += bv[i] * bv[i];
    }
    Utilities::MPI::sum(sums, comm, sums);
    const double norm = std::sqrt(sums[0]), force = std::sqrt(sums[1]);
    if (it == 0) {
      r0 = norm;
    }
    last_residuals.push_back(norm);
    last_iterations = it;
    if (norm <= s.nonlinear_tolerance * r0 || norm <= floor_factor * force) {
      // assemble() at x has left the plastic stress of the accepted iterate in tau_iter.
      newton_assembly = false;
      owned_solution = x;
      solution = x;
      tau_committed = tau_iter;
      return;
    }
    std::ostringstream state;
    state << "displacement residual " << r0 << " at the start, " << norm << " after " << it
          << " Newton iterations, tolerance " << s.nonlinear_tolerance << " relative";
    if (!std::isfinite(norm) || norm > divergence_factor * r0) {
      newton_assembly = false;
      throw NonlinearSolveError("FEM: the Mohr-Coulomb Newton iteration diverged (" + state.str() +
                                ")");
    }
    if (it == s.max_nonlinear_iterations) {
      newton_assembly = false;
      throw NonlinearSolveError("FEM: the Mohr-Coulomb Newton iteration did not converge in " +
                                std::to_string(s.max_nonlinear_iterations) +
                                " iterations (Maximum nonlinear iterations; " + state.str() + ")");
    }
    solve_linear();
    x = owned_solution;
  }
}

template <int dim>
LoadPathStatistics BiotSolver<dim>::solve_load_path(
    const std::function<BoundaryConditions(double)>& loading, unsigned int n_steps,
    bool undrained) {
  if (n_steps == 0) {
    throw std::invalid_argument("BiotSolver::solve_load_path: n_steps must be at least 1");
  }
  const double nominal = 1.0 / n_steps;
  const double min_fraction = impl_->prm.solver.min_load_step_fraction;
  LoadPathStatistics stats;
  double level = 0.0, size = nominal;
  // Levels are compared with a margin of rounding: the last increment ends at exactly 1.
  while (level < 1.0 - 1e-12) {
    const double target = std::min(1.0, level + size);
    const BiotState saved = save_state();
    set_boundary_conditions(loading(target));
    try {
      if (undrained) {
        solve_undrained();
      } else {
        solve_steady();
      }
    } catch (const NonlinearSolveError& e) {
      stats.nonlinear_iterations += last_nonlinear_iterations();
      stats.linear_iterations += last_statistics().linear_iterations;
      restore_state(saved);
      const double fraction = (target - level) / nominal;
      if (0.5 * fraction < min_fraction * (1.0 - 1e-12)) {
        std::ostringstream msg;
        msg << "FEM: the loading stops at load level " << level
            << " (0: the initial state, 1: the final loading): the increment to " << target << ", "
            << fraction
            << " of a load step, failed, and Minimum load step fraction = " << min_fraction
            << " allows no smaller one. " << e.what();
        throw NonlinearSolveError(msg.str());
      }
      ++stats.cuts;
      size = 0.5 * (target - level);
      continue;
    }
    stats.nonlinear_iterations += last_nonlinear_iterations();
    stats.linear_iterations += last_statistics().linear_iterations;
    ++stats.increments;
    stats.smallest_increment = std::min(stats.smallest_increment, (target - level) / nominal);
    level = target;
    size = std::min(nominal, 2.0 * size);
  }
  return stats;
}

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                                                     \
  template PlasticContribution BiotSolver<dim>::Impl::plastic_contribution(                  \
      std::size_t, const Voigt&, double, double, const MohrCoulombProperties&, const Voigt&, \
      bool);                                                                                 \
  template void BiotSolver<dim>::Impl::step_fixed_point(double, double, double);             \
  template void BiotSolver<dim>::Impl::step_newton(double, double, double);                  \
  template LoadPathStatistics BiotSolver<dim>::solve_load_path(                              \
      const std::function<BoundaryConditions(double)>&, unsigned int, bool);
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
