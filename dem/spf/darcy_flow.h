#pragma once
// Transient single-phase Darcy flow on the cylindrical block grid (thesis Eq. 3.7-3.10 and
// Appendix A, Eq. A.1-A.4, carried to r, theta and z).
//
//   div((k/mu) grad P) = d(phi)/dt + phi C_f dP/dt                                  (Eq. 3.10)
//
// Discretisation: vertex-centred finite volumes on the nodes of the grid. Each block is cut by its
// three mid-planes into eight octants, one per corner node; a node's control volume is the union
// of the octants around it, and each grid edge exchanges fluid through the mid-plane faces of the
// blocks that share it, with the block's permeability (the two-point fluxes of Eq. A.3-A.4 with
// k taken per block, Delta r the edge length, and the radial face at the mid radius). Implicit
// Euler in time (Eq. A.3-A.4, P^{n+1} unknown). On the well (i = 0) and outer (i = n_r) nodes the
// pressure is given; the platens (z = bottom, bottom + h) are closed. The fluxes through the
// prescribed nodes are recovered from their own balance equations, so that storage change plus
// boundary outflow equals minus the porosity source to round-off.
//
// Units: SI. k in m^2, mu in Pa s, C_f in 1/Pa, fluxes in m^3/s.

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <utility>
#include <vector>

#include "dem/core/parameters.h"
#include "dem/spf/cylindrical_grid.h"

namespace sandbridge::spf {

struct FlowParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);
  void check() const;

  double viscosity = 1.0e-3;                 ///< Pa s (Table 3.1: 1 cP)
  double compressibility = 4.5e-10;          ///< C_f, 1/Pa (water)
  double permeability = 0.6 * 9.869233e-13;  ///< m^2, initial per block (Table 3.1: 0.6 D)
  double porosity = 0.25;                    ///< initial per block (Castlegate)
  double well_pressure = 0.0;                ///< Pa, P_i
  double outer_pressure = 1.0e6;             ///< Pa, P_0 (constant unless set otherwise)
};

/// Volume rates leaving the grid through each boundary (m^3/s, positive out of the grid).
struct BoundaryFluxes {
  double well = 0.0;    ///< through r = R_i (Eq. 3.26's q when P_0 > P_i)
  double outer = 0.0;   ///< through r = R_0
  double bottom = 0.0;  ///< through the lower platen (closed: zero)
  double top = 0.0;     ///< through the upper platen (closed: zero)
  double total() const { return well + outer + bottom + top; }
};

class DarcyFlow {
 public:
  DarcyFlow(const GridParameters& grid, const FlowParameters& flow);

  const CylindricalGrid& grid() const { return grid_; }
  const FlowParameters& parameters() const { return f_; }

  // Block fields, set from outside (DEM measurement spheres, permeability law).
  void set_permeability(std::vector<double> k);  ///< m^2 per block, > 0
  void set_porosity(std::vector<double> phi);    ///< per block, in (0, 1]
  /// d(phi)/dt per block (1/s), the DEM source of Eq. 3.10; zero unless set.
  void set_porosity_rate(std::vector<double> rate);
  const std::vector<double>& permeability() const { return k_; }
  const std::vector<double>& porosity() const { return phi_; }

  // Boundary pressures.
  void set_well_pressure(double p);
  void set_outer_pressure(double p);
  /// Per outer node, indexed k n_theta + j (size n_theta (n_z + 1)); e.g. from the FEM.
  void set_outer_pressure(std::vector<double> p);
  /// Piecewise linear in time through (t, P) points, constant beyond the ends.
  void set_outer_pressure_schedule(std::vector<std::pair<double, double>> schedule);

  /// Initial state: every node at p.
  void set_uniform_pressure(double p);
  void set_pressure(std::vector<double> p);

  /// Steady state (d/dt terms dropped, the porosity rate kept as a source).
  void solve_steady();
  /// One implicit Euler step of length dt (s) from the current state to time() + dt.
  void advance(double dt);

  double time() const { return time_; }
  const std::vector<double>& pressure() const { return p_; }
  /// Boundary fluxes of the last solve.
  const BoundaryFluxes& boundary_fluxes() const { return fluxes_; }
  /// Outflow through each prescribed node (m^3/s) of the last solve, indexed like pressure().
  const std::vector<double>& node_outflow() const { return node_out_; }
  /// Outflow through each outer node (m^3/s), indexed k n_theta + j like set_outer_pressure():
  /// the flux the bridge hands to the FEM at the interface.
  std::vector<double> outer_node_outflow() const;
  /// Fluid volume change of the last step: sum of phi C_f V (P^{n+1} - P^n) / dt (m^3/s).
  double storage_rate() const { return storage_rate_; }
  /// Integral of d(phi)/dt over the grid (m^3/s).
  double porosity_source() const;
  /// Number of factorisations so far (reuse is checked in tests).
  int n_factorisations() const { return n_factorisations_; }

 private:
  struct Edge {
    std::size_t a, b;
    double t;  // transmissibility (m^3/(Pa s))
  };
  void assemble();
  void factorise(double inv_dt);
  void apply_boundary_values();
  void solve(double inv_dt);
  double outer_pressure_at(std::size_t n) const;

  CylindricalGrid grid_;
  FlowParameters f_;
  std::vector<double> k_, phi_, phi_rate_;
  std::vector<double> p_, p_old_, node_out_;
  std::vector<double> octant_volume_;  // per block x 8 corners (m^3)
  std::vector<double> node_volume_;    // control volume per node (m^3)
  std::vector<Edge> edges_;
  std::vector<double> storage_;  // phi C_f V per node (m^3/Pa)
  std::vector<long> unknown_;    // node -> free index or -1
  std::vector<std::size_t> free_nodes_;
  bool assembled_ = false;
  bool factorised_ = false;
  double factor_inv_dt_ = -1.0;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  int n_factorisations_ = 0;

  double time_ = 0.0;
  double well_pressure_ = 0.0;
  enum class OuterMode { constant, field, schedule } outer_mode_ = OuterMode::constant;
  double outer_constant_ = 0.0;
  std::vector<double> outer_field_;
  std::vector<std::pair<double, double>> outer_schedule_;
  BoundaryFluxes fluxes_;
  double storage_rate_ = 0.0;
};

}  // namespace sandbridge::spf
