// One problem, 1 and 2 MPI ranks: the same answer within solver tolerance.
//
// ctest runs this binary twice. On one rank (FEM_MPI_MODE=write) it writes every value it
// measures to the file FEM_MPI_REFERENCE; under `mpirun -np 2` (FEM_MPI_MODE=compare) it measures
// the same values on the distributed mesh and compares them with the file. Either way every rank
// must return the same values (they are broadcast from rank 0 and compared).
// Cases: Kirsch with radial flow (steady, direct and iterative solver), Terzaghi consolidation
// (undrained step and implicit Euler steps), and the Mohr-Coulomb wellbore.

#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "fem/biot_solver.h"
#include "tests/fem/fem_test_util.h"

namespace sandbridge::fem {
namespace {

using namespace testing;

/// Named values measured in one run.
using Measurements = std::vector<std::pair<std::string, double>>;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? std::string() : std::string(v);
}

/// Every rank holds the same values: rank 0's, broadcast, equal to its own to the last bit.
void expect_same_on_every_rank(const Measurements& m) {
  std::vector<double> mine, root;
  for (const auto& [name, v] : m) {
    mine.push_back(v);
  }
  root = mine;
  MPI_Bcast(root.data(), static_cast<int>(root.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  for (std::size_t k = 0; k < m.size(); ++k) {
    EXPECT_EQ(mine[k], root[k]) << m[k].first << " differs between ranks";
  }
}

/// Writes (one rank) or compares (two ranks) the measurements of a case. relative_tolerance is
/// applied to max(|value|, scale) so that values near zero are judged against the field scale.
void write_or_compare(const std::string& case_name, const Measurements& m, double scale,
                      double relative_tolerance) {
  expect_same_on_every_rank(m);
  const std::string file = env("FEM_MPI_REFERENCE");
  const std::string mode = env("FEM_MPI_MODE");
  int n_ranks = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (file.empty() || mode.empty()) {
    GTEST_SKIP() << "FEM_MPI_REFERENCE and FEM_MPI_MODE not set (ctest sets them)";
  }
  const std::string path = file + "." + case_name;
  if (mode == "write") {
    ASSERT_EQ(n_ranks, 1) << "the reference is written on one rank";
    std::ofstream out(path);
    for (const auto& [name, v] : m) {
      char line[128];
      std::snprintf(line, sizeof line, "%.17g", v);
      out << name << ' ' << line << '\n';
    }
    ASSERT_TRUE(out.good()) << "cannot write " << path;
    return;
  }
  ASSERT_EQ(mode, "compare");
  ASSERT_GE(n_ranks, 2) << "the comparison runs on several ranks";
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << "missing reference " << path << " (the one-rank test writes it)";
  std::map<std::string, double> reference;
  std::string name;
  double v = 0.0;
  while (in >> name >> v) {
    reference[name] = v;
  }
  ASSERT_EQ(reference.size(), m.size());
  double worst = 0.0;
  std::string worst_name;
  for (const auto& [key, value] : m) {
    ASSERT_EQ(reference.count(key), 1u) << key;
    const double ref = reference.at(key);
    const double err = std::abs(value - ref) / std::max(std::abs(ref), scale);
    if (err >= worst) {
      worst = err;
      worst_name = key;
    }
    EXPECT_LE(err, relative_tolerance)
        << key << ": " << value << " on " << n_ranks << " ranks, " << ref << " on one";
  }
  if (rank == 0) {
    std::printf("%s: %zu values, largest 1 vs %d rank difference %.3e (%s), tolerance %.1e\n",
                case_name.c_str(), m.size(), n_ranks, worst, worst_name.c_str(),
                relative_tolerance);
  }
}

void add_sample(Measurements& m, const std::string& where, const FieldSample& s, double p_scale,
                double u_scale, double s_scale) {
  m.push_back({where + ".p", s.pressure / p_scale});
  m.push_back({where + ".ux", s.displacement[0] / u_scale});
  m.push_back({where + ".uy", s.displacement[1] / u_scale});
  m.push_back({where + ".sxx", s.total_stress[0] / s_scale});
  m.push_back({where + ".syy", s.total_stress[1] / s_scale});
  m.push_back({where + ".sxy", s.total_stress[3] / s_scale});
}

constexpr double kRi = 0.008, kRo = 0.08, kPw = 0.0, kPo = 10e6;

BiotParameters kirsch_with_flow(LinearSolver solver) {
  auto p = quarter_annulus(kRi, kRo, 8, 4, 2, Element::taylor_hood);
  p.initial.sigma_H = 80e6;
  p.initial.sigma_h = 60e6;
  p.initial.sigma_v = 70e6;
  p.initial.pore_pressure = kPo;
  p.solver.linear_solver = solver;
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, 5e6),
                           mech(BoundaryId::outer, MechanicalType::in_situ),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, kPw),
                          hyd(BoundaryId::outer, HydraulicType::pressure, kPo)};
  return p;
}

Measurements measure_kirsch(LinearSolver linear_solver) {
  BiotSolver<2> solver(kirsch_with_flow(linear_solver));
  solver.solve_steady();
  Measurements m;
  const std::vector<std::array<double, 3>> points = {
      {kRi * std::cos(0.1), kRi * std::sin(0.1), 0.0},  // on the well
      {0.012, 0.012, 0.0},
      {0.03, 0.005, 0.0},
      {0.0, 0.05, 0.0},  // on the symmetry plane x = 0
      {0.05, 0.05, 0.0}};
  const auto s = solver.evaluate(points);
  for (std::size_t k = 0; k < points.size(); ++k) {
    add_sample(m, "point" + std::to_string(k), s[k], kPo, 1e-4, 1e8);
  }
  m.push_back({"well.flux", solver.boundary_flux(BoundaryId::well) / 1e-3});
  m.push_back({"outer.flux", solver.boundary_flux(BoundaryId::outer) / 1e-3});
  const auto f = solver.boundary_force(BoundaryId::well);
  m.push_back({"well.force_x", f[0] / 1e5});
  m.push_back({"well.force_y", f[1] / 1e5});
  std::vector<std::array<double, 3>> nodes;
  std::vector<double> p;
  solver.pressure_nodes(nodes, p);
  double sum = 0.0;
  for (const double v : p) {
    sum += v;
  }
  m.push_back({"pressure_nodes.count", static_cast<double>(p.size())});
  m.push_back({"pressure_nodes.mean", sum / static_cast<double>(p.size()) / kPo});
  return m;
}

TEST(FemMpi, KirschWithFlowDirect) {
  write_or_compare("kirsch_direct", measure_kirsch(LinearSolver::direct), 1e-3, 1e-9);
}

TEST(FemMpi, KirschWithFlowIterative) {
  // The iterative solver stops at a relative residual of 1e-10, and its AMG hierarchy depends on
  // the partition: agreement to 1e-7 of the field scale.
  write_or_compare("kirsch_iterative", measure_kirsch(LinearSolver::iterative), 1e-3, 1e-7);
}

TEST(FemMpi, TerzaghiConsolidation) {
  BiotParameters p;
  p.mesh.geometry = Geometry::column;
  p.mesh.width = 0.1;
  p.mesh.height = 1.0;
  p.mesh.n_width_cells = 2;
  p.mesh.n_height_cells = 32;
  p.material.youngs_modulus = 1.0e9;
  p.material.poisson_ratio = 0.25;
  p.material.biot_modulus = 1.0e10;
  p.material.permeability = 1.0e-13;
  p.solver.mode = Mode::transient;
  p.boundary.mechanical = {mech(BoundaryId::top, MechanicalType::normal_stress, 1e6),
                           mech(BoundaryId::bottom, MechanicalType::roller),
                           mech(BoundaryId::left, MechanicalType::roller),
                           mech(BoundaryId::right, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::top, HydraulicType::pressure, 0.0)};
  BiotSolver<2> solver(p);
  solver.solve_undrained();
  const double dt = 0.01 / solver.parameters().material.consolidation_coefficient();
  Measurements m;
  for (int step = 1; step <= 10; ++step) {
    solver.advance(dt);
    if (step % 5 != 0) {
      continue;
    }
    for (const double z : {0.0, 0.3, 0.6, 0.9}) {
      add_sample(m, "step" + std::to_string(step) + ".z" + std::to_string(z),
                 solver.evaluate({{0.05, z, 0.0}})[0], 1e6, 1e-4, 1e6);
    }
    m.push_back({"step" + std::to_string(step) + ".top_flux",
                 solver.boundary_flux(BoundaryId::top) / 1e-7});
  }
  write_or_compare("terzaghi", m, 1e-3, 1e-9);
}

TEST(FemMpi, MohrCoulombWellbore) {
  auto p = quarter_annulus(kRi, kRo, 16, 8, 0, Element::taylor_hood);
  p.material.plasticity = true;
  p.initial.sigma_H = p.initial.sigma_h = p.initial.sigma_v = 60e6;
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, 0.0),
                           mech(BoundaryId::outer, MechanicalType::in_situ),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::outer, HydraulicType::pressure, 0.0)};
  BiotSolver<2> solver(p);
  solver.solve_steady();
  Measurements m;
  for (const double r : {0.0085, 0.0095, 0.011, 0.02}) {
    add_sample(m, "r" + std::to_string(r), solver.evaluate({{r * 0.8, r * 0.6, 0.0}})[0], 1e6, 1e-4,
               1e8);
  }
  std::vector<std::array<double, 3>> qp;
  std::vector<double> eps_p;
  solver.plastic_points(qp, eps_p);
  double plastic_radius = kRi, total = 0.0;
  for (std::size_t i = 0; i < qp.size(); ++i) {
    total += eps_p[i];
    if (eps_p[i] > 1e-7) {
      plastic_radius = std::max(plastic_radius, std::hypot(qp[i][0], qp[i][1]));
    }
  }
  m.push_back({"plastic_points", static_cast<double>(qp.size())});
  m.push_back({"plastic_radius", plastic_radius / kRi});
  m.push_back({"plastic_strain_sum", total});
  // The fixed-point iteration stops at a relative change of 1e-8.
  write_or_compare("mohr_coulomb", m, 1e-3, 1e-6);
}

}  // namespace
}  // namespace sandbridge::fem
