#pragma once
// The flow across the interface of a hybrid run, as two coupling participants that a scene joins
// with its own CouplingScheme, beside the mechanical one (Dirichlet-Neumann, as the mechanics):
//
//   far field (FEM, first):  reads the flux across the interface, solves the steady Darcy flow of
//                            the Biot far field with it (a Neumann condition on 'interface'),
//                            writes its pressure along the interface;
//   near field (SPF, second): takes that pressure as the outer condition of its flow grid, node
//                            by node (a Dirichlet condition at R_0 = R_b1), solves and writes the
//                            flux its outer nodes pass, which goes back to the far field, relaxed.
//
// The interface is the circle r = R_b1 where the flow grid ends and the far field begins; its
// points are the grid's outer node columns, theta_j = j dtheta (j = 0 .. n_theta - 1), at the
// mid-plane. The far field's data between them are interpolated linearly in theta
// (fem::AngularInterpolant), whose integral around the circle is the sum of the nodal values
// times R dtheta: the flux one model passes is the flux the other receives.
//
// Fields (one value per interface point):
//   "interface pressure"  Pa,  pore pressure at the point, from the far field
//   "interface flux"      m/s, Darcy flux density across the interface towards the well (out of
//                              the far field, into the near field), averaged over the point's
//                              column of outer faces: q_j = -Q_out,j / (h R_b1 dtheta), Q_out,j
//                              the outflow of the grid's outer nodes of column j (m^3/s).
//
// In the steady state the pressure does not depend on the deformation, so the flow converges on
// its own and the mechanical coupling then runs with its pressures (the interface's fluid
// pressure pushing on the far field, the seepage forces on the grains).
#include <array>
#include <string>
#include <vector>

#include "bridge/coupling/fem_participant.h"
#include "bridge/coupling/participant.h"
#include "dem/spf/darcy_flow.h"

namespace sandbridge::coupling {

inline constexpr const char* kInterfacePressure = "interface pressure";
inline constexpr const char* kInterfaceFlux = "interface flux";

/// The interface points of a flow grid: its outer node columns at the mid-plane (m).
std::vector<std::array<double, 3>> interface_points(const spf::CylindricalGrid& grid);

/// The far field's flow: shares the solver of a FemParticipant (initialized before this one).
class FarFieldFlow : public Participant {
 public:
  FarFieldFlow(FemParticipant& far, std::vector<std::array<double, 3>> points);
  std::string name() const override { return "FEM far-field flow"; }
  std::vector<FieldInfo> written_fields() const override;
  std::vector<FieldInfo> read_fields() const override;
  /// Reads the far field's pressure along the interface (the solver must exist).
  void initialize() override;
  /// Steady flow with the interface flux given point by point; the pressure at the points.
  void advance(double dt) override;
  std::vector<double> field(const std::string& name) const override;
  void set_field(const std::string& name, const std::vector<double>& values) override;
  const std::vector<std::array<double, 3>>& points() const { return points_; }

 private:
  FemParticipant& far_;
  std::vector<std::array<double, 3>> points_;
  std::vector<double> flux_, pressure_;
};

/// The near field's flow grid (SPF): the interface pressure is its outer condition.
class NearFieldFlow : public Participant {
 public:
  /// The flow outlives this; its outer face must carry a given pressure.
  explicit NearFieldFlow(spf::DarcyFlow& flow);
  std::string name() const override { return "SPF near-field flow"; }
  std::vector<FieldInfo> written_fields() const override;
  std::vector<FieldInfo> read_fields() const override;
  /// Solves the steady flow with the outer pressure the grid has, for the first flux.
  void initialize() override;
  /// Steady flow with the interface pressure on the outer nodes (uniform along z).
  void advance(double dt) override;
  std::vector<double> field(const std::string& name) const override;
  void set_field(const std::string& name, const std::vector<double>& values) override;

 private:
  void read_flux();
  spf::DarcyFlow& flow_;
  std::vector<double> pressure_, flux_;
};

}  // namespace sandbridge::coupling
