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
// Euler in time (Eq. A.3-A.4, P^{n+1} unknown). Each of the four faces of the grid, the well
// (i = 0), the outer radius (i = n_r) and the two platens (z = bottom, bottom + h), carries
// either a given pressure or no flow (dP/dn = 0, natural in the finite volumes); by default the
// well and outer radius are given and the platens closed, the wellbore of chapter 3. A node on
// two given faces takes the radial face's pressure (well before outer, then the platens). The
// fluxes through the prescribed nodes are recovered from their own balance equations, so that
// storage change plus boundary outflow equals minus the porosity source to round-off.
//
// Storage per node: (phi C_f + m_v) V, where m_v is an optional skeleton compressibility per
// block (zero unless set): the drained storage m_v + n C_w of one-dimensional consolidation
// (Eq. 4.64 with the water's share), or the stabilising term of a fixed-stress split when the
// skeleton's d(phi)/dt is measured elsewhere (the DEM) and handed in as the porosity rate.
//
// Units: SI. k in m^2, mu in Pa s, C_f in 1/Pa, fluxes in m^3/s.

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <utility>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/parameters.h"
#include "dem/spf/cylindrical_grid.h"

namespace sandbridge::spf {

/// What one face of the grid carries.
enum class FlowBoundary { given_pressure, no_flow };

/// The condition on each face; the default is the wellbore's (pressures on both radii, closed
/// platens).
struct FlowBoundaries {
  FlowBoundary well = FlowBoundary::given_pressure;
  FlowBoundary outer = FlowBoundary::given_pressure;
  FlowBoundary bottom = FlowBoundary::no_flow;
  FlowBoundary top = FlowBoundary::no_flow;
};

struct FlowParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);
  void check() const;

  double viscosity = 1.0e-3;                 ///< Pa s (Fluid/viscosity; Table 3.1: 1 cP)
  double compressibility = 4.5e-10;          ///< C_f, 1/Pa (Fluid/compressibility)
  double permeability = 0.6 * 9.869233e-13;  ///< m^2, initial per block (Table 3.1: 0.6 D)
  double porosity = 0.25;                    ///< initial per block (Castlegate)
  double well_pressure = 0.0;                ///< Pa, P_i
  double outer_pressure = 1.0e6;             ///< Pa, P_0 (constant unless set otherwise)
  double bottom_pressure = 0.0;              ///< Pa, on the lower platen when it is given
  double top_pressure = 0.0;                 ///< Pa, on the upper platen when it is given
  FlowBoundaries boundaries;
};

/// Volume rates leaving the grid through each boundary (m^3/s, positive out of the grid).
struct BoundaryFluxes {
  double well = 0.0;    ///< through r = R_i (Eq. 3.26's q when P_0 > P_i)
  double outer = 0.0;   ///< through r = R_0
  double bottom = 0.0;  ///< through the lower platen (zero when closed)
  double top = 0.0;     ///< through the upper platen (zero when closed)
  double total() const { return well + outer + bottom + top; }
};

class DarcyFlow : public dem::Checkpointable {
 public:
  DarcyFlow(const GridParameters& grid, const FlowParameters& flow);

  const CylindricalGrid& grid() const { return grid_; }
  const FlowParameters& parameters() const { return f_; }

  // Block fields, set from outside (DEM measurement spheres, permeability law).
  void set_permeability(std::vector<double> k);  ///< m^2 per block, > 0
  void set_porosity(std::vector<double> phi);    ///< per block, in (0, 1]
  /// d(phi)/dt per block (1/s), the DEM source of Eq. 3.10; zero unless set.
  void set_porosity_rate(std::vector<double> rate);
  /// Skeleton compressibility m_v per block (1/Pa, >= 0), added to the storage phi C_f.
  void set_skeleton_compressibility(std::vector<double> m_v);
  const std::vector<double>& permeability() const { return k_; }
  const std::vector<double>& porosity() const { return phi_; }

  // Boundary pressures.
  void set_well_pressure(double p);
  void set_outer_pressure(double p);
  /// Per outer node, indexed k n_theta + j (size n_theta (n_z + 1)); e.g. from the FEM.
  void set_outer_pressure(std::vector<double> p);
  /// Piecewise linear in time through (t, P) points, constant beyond the ends.
  void set_outer_pressure_schedule(std::vector<std::pair<double, double>> schedule);
  /// Platen pressures, used where the platen carries a given pressure.
  void set_bottom_pressure(double p);
  void set_top_pressure(double p);

  /// Initial state: every node at p.
  void set_uniform_pressure(double p);
  void set_pressure(std::vector<double> p);
  /// Sets the clock; with set_pressure() a step can be repeated from a saved state.
  void set_time(double t) { time_ = t; }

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
  /// Fluid volume change of the last step: sum of (phi C_f + m_v) V (P^{n+1} - P^n) / dt (m^3/s).
  double storage_rate() const { return storage_rate_; }
  /// Integral of d(phi)/dt over the grid (m^3/s).
  double porosity_source() const;
  /// Number of factorisations so far (reuse is checked in tests).
  int n_factorisations() const { return n_factorisations_; }

  /// Section "spf_flow": the block fields, the nodal pressures with those of the step before,
  /// the boundary pressures and the clock, the fluxes of the last solve. The matrix is assembled
  /// and factorised again at the next solve from the restored fields, which gives the same
  /// factors, so a restored flow continues bit-identically. Throws dem::CheckpointError naming
  /// both sizes when the checkpoint's grid is not this one.
  std::string checkpoint_section() const override { return "spf_flow"; }
  void save_checkpoint(dem::SectionWriter& out) const override;
  void load_checkpoint(const dem::SectionReader& in) override;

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
  enum class Face : signed char { none, well, outer, bottom, top };
  /// The given-pressure face a node belongs to (none for a free node).
  Face given_face(std::size_t n) const;

  CylindricalGrid grid_;
  FlowParameters f_;
  std::vector<double> k_, phi_, phi_rate_, skeleton_;
  std::vector<double> p_, p_old_, node_out_;
  std::vector<double> octant_volume_;  // per block x 8 corners (m^3)
  std::vector<double> node_volume_;    // control volume per node (m^3)
  std::vector<Edge> edges_;
  std::vector<double> storage_;  // phi C_f V per node (m^3/Pa)
  std::vector<Face> face_;       // given-pressure face per node
  std::vector<long> unknown_;    // node -> free index or -1
  std::vector<std::size_t> free_nodes_;
  bool assembled_ = false;
  bool factorised_ = false;
  double factor_inv_dt_ = -1.0;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  int n_factorisations_ = 0;

  double time_ = 0.0;
  double well_pressure_ = 0.0;
  double bottom_pressure_ = 0.0, top_pressure_ = 0.0;
  enum class OuterMode { constant, field, schedule } outer_mode_ = OuterMode::constant;
  double outer_constant_ = 0.0;
  std::vector<double> outer_field_;
  std::vector<std::pair<double, double>> outer_schedule_;
  BoundaryFluxes fluxes_;
  double storage_rate_ = 0.0;
};

}  // namespace sandbridge::spf
