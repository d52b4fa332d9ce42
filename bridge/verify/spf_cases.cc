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
#include "dem/spf/permeability.h"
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

std::vector<VerificationRow> permeability_laws() {
  std::vector<VerificationRow> rows;
  // Eq. 3.19 by hand: (1 - 0.02/0.25)^3 / (1 - 0.02) = 0.778688 / 0.98.
  rows.push_back(relative_row("Eq. 3.19, phi_0 0.25, eps_v -0.02: k/k_0 [1]",
                              spf::kozeny_carman_tortike(1.0, 0.25, -0.02), 0.778688 / 0.98, 1e-12,
                              "thesis Eq. 3.19 (Tortike 1991), by hand"));
  // Eq. 3.22-3.23 by hand: 0.6 D + 99.4 D x (0.55 - 0.25)/(0.85 - 0.25) = 50.3 D; n = 0.6.
  rows.push_back(relative_row("Eq. 3.22, k_0 0.6 D, phi 0.25 -> 0.55: k [D]",
                              spf::sanding_permeability(0.6, 100.0, 0.25, 0.55, 0.85), 50.3, 1e-12,
                              "thesis Eq. 3.22, by hand"));
  rows.push_back(relative_row("Eq. 3.23, n_0 0.25, phi 0.25 -> 0.55: n [1]",
                              spf::sanding_porosity(0.25, 0.95, 0.25, 0.55, 0.85), 0.6, 1e-12,
                              "thesis Eq. 3.23, by hand"));
  return rows;
}

std::vector<VerificationRow> transient_mass_balance() {
  spf::GridParameters g;
  spf::FlowParameters f;
  spf::DarcyFlow flow(g, f);
  const std::size_t nb = flow.grid().n_blocks();
  std::vector<double> k(nb), rate(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    k[b] = f.permeability * (1.0 + 0.5 * std::sin(0.7 * static_cast<double>(b)));
    rate[b] = 1.0e-3 * std::cos(0.3 * static_cast<double>(b));
  }
  flow.set_permeability(k);
  flow.set_porosity_rate(rate);
  flow.set_uniform_pressure(0.0);
  double worst = 0.0;
  for (int s = 0; s < 20; ++s) {
    flow.advance(2.0e-8);
    const spf::BoundaryFluxes& q = flow.boundary_fluxes();
    const double scale = std::abs(q.well) + std::abs(q.outer) + std::abs(flow.storage_rate());
    worst =
        std::max(worst, std::abs(flow.storage_rate() + flow.porosity_source() + q.total()) / scale);
  }
  return {absolute_row("transient mass balance residual / flux scale [1] (9 x 18 x 2, 20 steps)",
                       worst, 0.0, 1e-10, "storage change + outflow = -integral of d(phi)/dt")};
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
      {"spf-permeability-laws",
       "SPF permeability update: Kozeny-Carman after Tortike (Eq. 3.19) and the sanding "
       "interpolation (Eq. 3.22-3.23) against values worked by hand",
       permeability_laws},
      {"spf-transient-mass-balance",
       "SPF Darcy grid, implicit Euler with heterogeneous permeability and porosity sources: "
       "storage change plus boundary outflow equals the porosity source",
       transient_mass_balance},
  };
}

}  // namespace sandbridge::bridge
