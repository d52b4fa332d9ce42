// Parameter handling: declared entries parse into the structs, and physically impossible input is
// rejected with "parameter 'Section/name' = 'value' is not allowed: ..." before any assembly.

#include <deal.II/base/parameter_handler.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "fem/biot_solver.h"
#include "fem/parameters.h"

namespace sandbridge::fem {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

void parse(const std::string& text, BiotParameters& p) {
  dealii::ParameterHandler prm;
  BiotParameters::declare_parameters(prm);
  prm.parse_input_from_string(text);
  p.parse_parameters(prm);
}

TEST(FemParameters, DefaultsParseAndBuildASolver) {
  BiotParameters p;
  parse("", p);
  EXPECT_EQ(p.mesh.geometry, Geometry::quarter_annulus);
  EXPECT_EQ(p.boundary.mechanical.size(), 4u);
  EXPECT_EQ(p.boundary.hydraulic.size(), 2u);
  BiotSolver<2> solver(p);
  solver.solve_steady();
  EXPECT_GT(solver.n_dofs(), 0u);
}

TEST(FemParameters, BoundaryConditionsParse) {
  const auto m = BoundaryConditions::parse_mechanical(
      "top: rigid platen 1e6; left: roller; right: displacement 0 -1e-3; bottom: traction 1 2");
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].type, MechanicalType::rigid_platen);
  EXPECT_DOUBLE_EQ(m[0].value, 1e6);
  EXPECT_EQ(m[2].component, 0u);
  EXPECT_DOUBLE_EQ(m[2].value, -1e-3);
  EXPECT_DOUBLE_EQ(m[3].vector[1], 2.0);
  const auto h = BoundaryConditions::parse_hydraulic("well: pressure 0; outer: flux -1e-6");
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[1].type, HydraulicType::flux);
}

TEST(FemParameters, ImpossibleInputIsRejectedWithItsName) {
  BiotParameters p;
  const auto msg_radius = message_of([&] {
    parse("subsection FEM mesh\n set Inner radius = 0.1\n set Outer radius = 0.05\nend\n", p);
  });
  EXPECT_NE(msg_radius.find("parameter 'FEM mesh/Inner radius' = '0.1' is not allowed:"),
            std::string::npos)
      << msg_radius;
  const auto msg_nu =
      message_of([&] { parse("subsection FEM material\n set Poisson's ratio = 0.5\nend\n", p); });
  EXPECT_NE(msg_nu.find("parameter 'FEM material/Poisson's ratio' = '0.5' is not allowed:"),
            std::string::npos)
      << msg_nu;
  const auto msg_k =
      message_of([&] { parse("subsection FEM material\n set Permeability = 0\nend\n", p); });
  EXPECT_NE(msg_k.find("parameter 'FEM material/Permeability' = '0' is not allowed:"),
            std::string::npos)
      << msg_k;
  const auto msg_mu =
      message_of([&] { parse("subsection FEM material\n set Viscosity = 0\nend\n", p); });
  EXPECT_NE(msg_mu.find("parameter 'FEM material/Viscosity' = '0' is not allowed:"),
            std::string::npos)
      << msg_mu;
  const auto msg_dt =
      message_of([&] { parse("subsection FEM solver\n set Time step = 0\nend\n", p); });
  EXPECT_NE(msg_dt.find("parameter 'FEM solver/Time step' = '0' is not allowed:"),
            std::string::npos)
      << msg_dt;
  const auto msg_name = message_of(
      [&] { parse("subsection FEM boundary conditions\n set Mechanical = sky: fixed\nend\n", p); });
  EXPECT_NE(msg_name.find("parameter 'FEM boundary conditions/Mechanical' = 'sky: fixed' is not "
                          "allowed: unknown boundary 'sky'"),
            std::string::npos)
      << msg_name;
}

TEST(FemParameters, BoundaryMissingFromTheMeshIsRejectedBeforeAssembly) {
  BiotParameters p;
  parse("subsection FEM mesh\n set Geometry = column\nend\n", p);  // default BCs name 'well'
  const auto msg = message_of([&] { BiotSolver<2> solver(p); });
  EXPECT_NE(msg.find("parameter 'FEM boundary conditions/Mechanical' = 'well' is not allowed: "
                     "boundary 'well' does not exist on this mesh"),
            std::string::npos)
      << msg;
}

TEST(FemParameters, MaterialIdentities) {
  MaterialParameters m;
  m.youngs_modulus = 6e9;
  m.poisson_ratio = 0.2;
  m.biot_coefficient = 0.8;
  m.biot_modulus = 0.0;
  m.fluid_bulk_modulus = 2.2e9;
  m.porosity = 0.25;
  const double k = m.bulk_modulus();
  const double inv_m = 0.25 / 2.2e9 + (0.8 - 0.25) * (1 - 0.8) / k;
  EXPECT_NEAR(m.inverse_biot_modulus() * 1e9, inv_m * 1e9, 1e-12);
  EXPECT_NEAR(m.undrained_bulk_modulus(), k + 0.64 / inv_m, 1e-3);
  EXPECT_NEAR(m.skempton_b(), 0.8 / inv_m / m.undrained_bulk_modulus(), 1e-12);
  EXPECT_GT(m.undrained_poisson_ratio(), m.poisson_ratio);
  EXPECT_LT(m.undrained_poisson_ratio(), 0.5);
}

}  // namespace
}  // namespace sandbridge::fem
