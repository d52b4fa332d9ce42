// Verification cases of the SPF flow grid in the DEM zone (thesis chapter 3): the Darcy grid
// against steady radial flow (logarithmic profile and Eq. 3.26, with its convergence order), and
// the seepage forces (Eq. 3.18) against -V grad P for one particle and for a packing. The same
// problems, with more checks, are in tests/spf/.

#include <algorithm>
#include <cmath>
#include <string>

#include "bridge/verify/verification.h"
#include "dem/core/particles.h"
#include "dem/spf/darcy_flow.h"
#include "dem/spf/seepage.h"

namespace sandbridge::bridge {

namespace {

constexpr double kDarcy = 9.869233e-13;

struct RadialResult {
  double pressure_error = 0.0;  // max |P - P_exact| / (P_0 - P_i)
  double rate = 0.0;            // m^3/s into the well
  double rate_exact = 0.0;      // Eq. 3.26
};

RadialResult radial(int n_r, int n_theta, int n_z, spf::RadialSpacing spacing) {
  spf::GridParameters g;  // Table 3.1: R_i = 8 mm, R_0 = 80 mm, h = 15 mm
  g.n_r = n_r;
  g.n_theta = n_theta;
  g.n_z = n_z;
  g.spacing = spacing;
  spf::FlowParameters f;
  f.permeability = 0.6 * kDarcy;  // Table 3.1
  f.viscosity = 1.0e-3;
  f.well_pressure = 0.0;
  f.outer_pressure = 1.0e6;
  spf::DarcyFlow flow(g, f);
  flow.solve_steady();
  const spf::CylindricalGrid& grid = flow.grid();
  const double lnr = std::log(g.outer_radius / g.inner_radius);
  RadialResult res;
  for (std::size_t n = 0; n < grid.n_nodes(); ++n) {
    const double r = grid.r(grid.node_ijk(n)[0]);
    const double exact = f.outer_pressure * std::log(r / g.inner_radius) / lnr;
    res.pressure_error =
        std::max(res.pressure_error, std::abs(flow.pressure()[n] - exact) / f.outer_pressure);
  }
  res.rate = flow.boundary_fluxes().well;
  res.rate_exact = 2.0 * M_PI * f.permeability * g.height * f.outer_pressure / (f.viscosity * lnr);
  return res;
}

std::vector<VerificationRow> radial_darcy() {
  std::vector<VerificationRow> rows;
  const RadialResult thesis = radial(9, 18, 2, spf::RadialSpacing::geometric);
  rows.push_back(absolute_row("nodal pressure error / (P_0 - P_i) [1] (9 x 18 x 2, geometric)",
                              thesis.pressure_error, 0.0, 0.01,
                              "P = P_i + (P_0 - P_i) ln(r/R_i)/ln(R_0/R_i)"));
  rows.push_back(relative_row("well flow rate [cm^3/s] (9 x 18 x 2, geometric)", thesis.rate * 1e6,
                              thesis.rate_exact * 1e6, 0.01, "thesis Eq. 3.26"));
  const RadialResult uniform = radial(18, 18, 2, spf::RadialSpacing::uniform);
  rows.push_back(absolute_row("nodal pressure error / (P_0 - P_i) [1] (18 x 18 x 2, uniform)",
                              uniform.pressure_error, 0.0, 0.01,
                              "P = P_i + (P_0 - P_i) ln(r/R_i)/ln(R_0/R_i)"));
  rows.push_back(relative_row("well flow rate [cm^3/s] (18 x 18 x 2, uniform)", uniform.rate * 1e6,
                              uniform.rate_exact * 1e6, 0.01, "thesis Eq. 3.26"));
  const RadialResult coarse = radial(32, 8, 1, spf::RadialSpacing::uniform);
  const RadialResult fine = radial(64, 8, 1, spf::RadialSpacing::uniform);
  rows.push_back(absolute_row("observed order, nodal pressure (n_r 32 -> 64, uniform) [1]",
                              std::log2(coarse.pressure_error / fine.pressure_error), 2.0, 0.2,
                              "second-order two-point fluxes"));
  const double e_c = std::abs(coarse.rate - coarse.rate_exact) / coarse.rate_exact;
  const double e_f = std::abs(fine.rate - fine.rate_exact) / fine.rate_exact;
  rows.push_back(absolute_row("observed order, flow rate (n_r 32 -> 64, uniform) [1]",
                              std::log2(e_c / e_f), 2.0, 0.2, "second-order two-point fluxes"));
  return rows;
}

std::vector<double> linear_nodal(const spf::CylindricalGrid& grid, const dem::Vec3& g, double p0) {
  std::vector<double> p(grid.n_nodes());
  for (std::size_t n = 0; n < grid.n_nodes(); ++n)
    p[n] = p0 + dot(g, grid.node_position(n));
  return p;
}

std::vector<VerificationRow> seepage_forces() {
  std::vector<VerificationRow> rows;
  const double radius = 0.5e-3, v = 4.0 / 3.0 * M_PI * radius * radius * radius;
  {
    const spf::CylindricalGrid grid{spf::GridParameters{}};
    const dem::Vec3 g{0.0, 0.0, 1.0e8};
    const dem::Vec3 f =
        spf::seepage_force(grid, linear_nodal(grid, g, 1.0e6), {0.03, 0.02, 0.007}, radius);
    rows.push_back(relative_row("one particle, axial gradient: |F| [N]", norm(f), v * 1.0e8, 0.01,
                                "F = -V grad P (thesis Eq. 3.18)"));
  }
  {
    spf::GridParameters gp;
    gp.n_theta = 36;
    const spf::CylindricalGrid grid{gp};
    const dem::Vec3 g{6.0e7, -8.0e7, 0.0};
    const double t = 4.5 * grid.d_theta();
    const dem::Vec3 c{0.04 * std::cos(t), 0.04 * std::sin(t), 0.004};
    const dem::Vec3 f = spf::seepage_force(grid, linear_nodal(grid, g, 1.0e6), c, radius);
    rows.push_back(relative_row("one particle, horizontal gradient (36 sectors): |F| [N]", norm(f),
                                v * 1.0e8, 0.01, "F = -V grad P (thesis Eq. 3.18)"));
  }
  {
    spf::DarcyFlow flow(spf::GridParameters{}, spf::FlowParameters{});
    const dem::Vec3 g{5.0e7, 0.0, 0.0};
    flow.set_pressure(linear_nodal(flow.grid(), g, 1.0e6));
    dem::ParticleSystem ps;
    const double a = 2 * radius;
    for (int ix = 0; ix <= 30; ++ix)
      for (int iy = 0; iy <= 30; ++iy)
        for (int iz = 0; iz <= 14; ++iz)
          ps.add({0.020 + ix * a, -0.015 + iy * a, 0.0005 + iz * a}, radius, 2650.0, 1.0e6);
    spf::SeepageCoupling coupling(flow);
    coupling.apply(ps, 0.0, 1.0e-7);
    const double solid = static_cast<double>(ps.size()) * v;
    rows.push_back(relative_row("simple cubic packing (9 x 18 x 2 grid): total F_x [N]",
                                -coupling.total_force().x, solid * g.x, 0.05,
                                "solid volume x grad P"));
  }
  return rows;
}

}  // namespace

std::vector<VerificationCase> spf_verification_cases() {
  return {
      {"spf-radial-darcy",
       "SPF Darcy grid: steady radial flow between two pressures on the Table 3.1 cylinder; "
       "nodal pressures, well flow rate (Eq. 3.26) and convergence order",
       radial_darcy},
      {"spf-seepage-force",
       "SPF seepage forces (Eq. 3.18) in uniform pressure gradients: one particle and a simple "
       "cubic packing against -V grad P",
       seepage_forces},
  };
}

}  // namespace sandbridge::bridge
