#pragma once
// Stress profiles around a drilled hole, measured in rings of cylindrical sectors of a DEM
// sample, compared with Risnes et al. (1982, Eq. 3.24-3.28): the sigma_theta peak as the plastic
// radius (section 3.3.3), the elastic-zone error and the hoop force balance. Written as a CSV
// and a plot.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bridge/analytic/risnes.h"
#include "bridge/scenes/sanding_sample.h"
#include "dem/core/simulation.h"

namespace sandbridge::spf {
class DarcyFlow;
}

namespace sandbridge::bridge {

class RunContext;

/// Radial and tangential stress (Pa, compression positive) from measurement sectors, averaged
/// around each ring: the sector's tensor is rotated to the polar frame at its middle angle.
struct Profile {
  std::vector<double> r, sigma_r, sigma_theta, porosity, pressure;
  std::vector<double> pressure_gradient;  ///< dp/dr at the ring (Pa/m)
  std::vector<std::size_t> particles;
  /// Radial width of each ring (m); empty for a profile sampled at points (the far field's).
  std::vector<double> width;
};

/// The n + 1 ring edges from r0 to r1 (m), each ring `growth` times as wide as the one inside
/// it (1: uniform), so that the rings are finest at the hole, where the plastic zone is a few
/// grains thick: w_k = w_0 g^k, w_0 = (r1 - r0) (g - 1) / (g^n - 1).
std::vector<double> ring_edges(double r0, double r1, int n, double growth);

/// Rings from R_w + margin to `outer_radius` - margin (m), over the sample's height, graded by
/// Sanding test/profile ring growth; pressures from the flow grid when one is given.
Profile measure_profile(const dem::Simulation& sim, const SampleFrame& frame, double outer_radius,
                        const SandingTest& test, const spf::DarcyFlow* flow);

/// Location of the sigma_theta peak (section 3.3.3: the plastic zone reaches from the wall to
/// it), refined by the vertex of the parabola through the peak ring and its neighbours (at
/// their own radii, which graded rings space unevenly).
double peak_radius(const Profile& profile);

/// A second, independent measure of the plastic radius: where the measured effective stresses
/// leave the Mohr-Coulomb envelope of the material (c, phi in radians, the Risnes input),
/// f = sigma'_theta - (q sigma'_r + C_0), q = tan^2(pi/4 + phi/2), C_0 = 2 c sqrt(q) (the
/// yield condition of Risnes et al. 1982, Eq. 3.24's plastic zone; compression positive). The
/// rings from the hole outwards up to the first one with f < 0 are on the envelope; the radius
/// is where f, linear between that ring and the one before, is zero. The uncertainty is half the
/// spacing of the two rings the radius falls between. The hole's radius when the first ring is
/// already inside the envelope; the last ring's radius when no ring is (the plastic zone reaches
/// beyond the profile).
struct EnvelopeRadius {
  double radius = 0.0;       ///< m
  double uncertainty = 0.0;  ///< m, half the spacing of the rings around the radius
  bool beyond_profile = false;
};
EnvelopeRadius envelope_radius(const Profile& profile, double well_radius, double cohesion,
                               double friction_angle);

struct ProfileComparison {
  double plastic_radius_dem = 0.0, plastic_radius_risnes = 0.0;
  double elastic_sigma_theta_max_error = 0.0;  ///< relative, rings beyond the Risnes R_c
  double elastic_sigma_theta_mean_error = 0.0;
  /// Equilibrium of half the ring, a closed form for any material: in compression-positive
  /// effective stresses with the seepage body force (1 - n) grad p of Eq. 3.18 per unit volume,
  /// integral sigma'_theta dr = R_0 sigma'_r(R_0) - R_i sigma'_r(R_i)
  ///                            + integral r (1 - n) dp/dr dr,
  /// with sigma'_r(R_i) = 0 on the open hole. Relative error of the measured profile; negative
  /// when the rings do not span the whole wall.
  double hoop_force_balance_error = -1.0;
};

/// What the outer boundary imposes, for the hoop force balance.
struct RadialLoads {
  double outer_effective = 0.0;  ///< radial effective stress at the outer radius (Pa)
  double inner_radius = 0.0, outer_radius = 0.0;
};

/// Writes <name>.csv (DEM effective and total stresses, Risnes) and its plot; compares.
ProfileComparison report_profile(RunContext& context, const std::string& name,
                                 const std::string& title, const Profile& profile,
                                 const std::optional<RisnesSolution>& risnes,
                                 const std::optional<RadialLoads>& loads);

nlohmann::json to_json(const ProfileComparison& comparison, bool with_reference);

}  // namespace sandbridge::bridge
