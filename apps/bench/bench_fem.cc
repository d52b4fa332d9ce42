#include "apps/bench/bench_fem.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "fem/biot_solver.h"

namespace sandbridge::apps {

namespace {

template <int dim>
fem::BiotParameters wellbore_problem(unsigned int level, fem::LinearSolver solver) {
  fem::BiotParameters p;
  p.mesh.geometry = fem::Geometry::quarter_annulus;
  p.mesh.inner_radius = 0.008;
  p.mesh.outer_radius = 0.08;
  p.mesh.height = 0.015;
  p.mesh.n_radial_cells = 8;
  p.mesh.n_circumferential_cells = 4;
  p.mesh.n_height_cells = 1;
  p.mesh.global_refinements = level;
  p.material.biot_modulus = 1e10;
  p.solver.linear_solver = solver;
  p.initial.sigma_H = p.initial.sigma_h = p.initial.sigma_v = 70e6;
  p.initial.pore_pressure = 10e6;
  auto mech = [](fem::BoundaryId b, fem::MechanicalType t, double v) {
    fem::MechanicalCondition c;
    c.boundary = b;
    c.type = t;
    c.value = v;
    return c;
  };
  auto hyd = [](fem::BoundaryId b, double v) {
    fem::HydraulicCondition c;
    c.boundary = b;
    c.type = fem::HydraulicType::pressure;
    c.value = v;
    return c;
  };
  using fem::BoundaryId;
  using fem::MechanicalType;
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, 0.0),
                           mech(BoundaryId::outer, MechanicalType::in_situ, 0.0),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller, 0.0),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller, 0.0)};
  if (dim == 3) {
    p.boundary.mechanical.push_back(mech(BoundaryId::bottom, MechanicalType::roller, 0.0));
    p.boundary.mechanical.push_back(mech(BoundaryId::top, MechanicalType::roller, 0.0));
  }
  p.boundary.hydraulic = {hyd(BoundaryId::well, 0.0), hyd(BoundaryId::outer, 10e6)};
  return p;
}

/// Times are those of rank 0; only rank 0 prints.
template <int dim>
void run_levels(unsigned int n_levels, const std::vector<fem::LinearSolver>& solvers) {
  bool header = true;
  for (const auto solver : solvers) {
    for (unsigned int level = 0; level <= n_levels; ++level) {
      fem::BiotSolver<dim> s(wellbore_problem<dim>(level, solver));
      s.solve_steady();
      const auto st = s.last_statistics();
      if (s.rank() != 0) {
        continue;
      }
      if (header) {
        std::printf(
            "FEM far field: drained wellbore, Table 3.1 cylinder, quarter annulus, %dD, "
            "Taylor-Hood\n",
            dim);
        std::printf("%-10s %5s %5s %9s %10s %12s %10s %10s\n", "solver", "ranks", "level", "cells",
                    "dofs", "assemble[s]", "solve[s]", "Krylov its");
        header = false;
      }
      std::printf("%-10s %5u %5u %9zu %10zu %12.4f %10.4f %10u\n",
                  solver == fem::LinearSolver::direct ? "direct" : "iterative", s.n_ranks(), level,
                  s.n_cells(), s.n_dofs(), st.assemble_seconds, st.solve_seconds,
                  st.linear_iterations);
      std::fflush(stdout);
    }
  }
}

}  // namespace

namespace {
void print_bench_fem_usage() {
  std::printf(
      "usage: sandbridge bench fem [--refinements L] [--dim 2|3] [--solver direct|iterative|both]"
      " [--ranks 1-4]\n"
      "Assembly and solve times of the Biot wellbore problem on L levels of refinement (default "
      "3),\nin 2D plane strain or 3D (default 2), with the direct solver (MUMPS), the "
      "AMG-preconditioned\niterative one, or both (default); --ranks R runs the same on R MPI "
      "ranks beside one.\n");
}
}  // namespace

int run_bench_fem(int argc, char** argv) {
  unsigned int n_levels = 3;
  int dim = 2;
  int ranks = 0;  // 0: as started (one rank, or the ranks of an enclosing mpirun)
  std::vector<fem::LinearSolver> solvers = {fem::LinearSolver::direct,
                                            fem::LinearSolver::iterative};
  for (int k = 0; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      print_bench_fem_usage();
      return 0;
    }
    if (k + 1 >= argc) {
      std::fprintf(stderr, "sandbridge bench fem: %s needs a value\n", a.c_str());
      return 2;
    }
    const std::string v = argv[++k];
    if (a == "--refinements") {
      n_levels = static_cast<unsigned int>(std::stoul(v));
    } else if (a == "--ranks" && (v == "1" || v == "2" || v == "3" || v == "4")) {
      ranks = std::stoi(v);
    } else if (a == "--dim" && (v == "2" || v == "3")) {
      dim = std::stoi(v);
    } else if (a == "--solver" && (v == "direct" || v == "iterative" || v == "both")) {
      if (v == "direct") {
        solvers = {fem::LinearSolver::direct};
      } else if (v == "iterative") {
        solvers = {fem::LinearSolver::iterative};
      }
    } else {
      std::fprintf(stderr, "sandbridge bench fem: bad argument %s %s\n", a.c_str(), v.c_str());
      return 2;
    }
  }
  if (ranks > 0) {
    // The same benchmark on R ranks: this binary again, under mpirun, without --ranks.
    std::string command = "mpirun --allow-run-as-root --oversubscribe -np " +
                          std::to_string(ranks) + " " +
                          std::filesystem::read_symlink("/proc/self/exe").string() + " bench fem";
    for (int k = 0; k < argc; k += 2) {
      if (std::string(argv[k]) != "--ranks") {
        command += std::string(" ") + argv[k] + " " + argv[k + 1];
      }
    }
    const int status = std::system(command.c_str());
    return status == 0 ? 0 : 1;
  }
  try {
    if (dim == 2) {
      run_levels<2>(n_levels, solvers);
    } else {
      run_levels<3>(n_levels, solvers);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sandbridge bench fem: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace sandbridge::apps
