// The ring profile's geometry and its two plastic-radius measures on profiles whose answers are
// known in closed form: graded ring edges, the vertex of a parabola sampled at uneven radii, and
// the Mohr-Coulomb envelope crossing of Risnes's yield condition.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bridge/scenes/wellbore_profile.h"

using namespace sandbridge::bridge;

namespace {

/// A profile sampled at the centres of the rings between `edges`, with its ring widths.
Profile rings_at(const std::vector<double>& edges) {
  Profile p;
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    p.r.push_back(0.5 * (edges[k] + edges[k + 1]));
    p.width.push_back(edges[k + 1] - edges[k]);
  }
  return p;
}

}  // namespace

TEST(WellboreProfile, GradedRingsSpanTheProfileAndGrowByTheirRatio) {
  const std::vector<double> uniform = ring_edges(0.008, 0.080, 18, 1.0);
  ASSERT_EQ(uniform.size(), 19u);
  for (std::size_t k = 0; k + 1 < uniform.size(); ++k)
    EXPECT_NEAR(uniform[k + 1] - uniform[k], 0.004, 1e-15);
  const std::vector<double> graded = ring_edges(0.008, 0.080, 18, 1.2);
  ASSERT_EQ(graded.size(), 19u);
  EXPECT_DOUBLE_EQ(graded.front(), 0.008);
  EXPECT_DOUBLE_EQ(graded.back(), 0.080);
  // w_0 = L (g - 1) / (g^n - 1): 0.14 of the uniform ring at g = 1.2, n = 18.
  const double first = 0.072 * 0.2 / (std::pow(1.2, 18) - 1.0);
  EXPECT_NEAR(graded[1] - graded[0], first, 1e-15);
  for (std::size_t k = 1; k + 1 < graded.size(); ++k)
    EXPECT_NEAR((graded[k + 1] - graded[k]) / (graded[k] - graded[k - 1]), 1.2, 1e-9) << k;
}

TEST(WellboreProfile, PeakRadiusIsTheVertexOfTheParabolaAtUnevenRadii) {
  // sigma_theta = 50 MPa - 4e11 (r - 11.3 mm)^2 sampled at the centres of graded rings: the
  // parabola through the peak ring and its neighbours is this one, so its vertex is exact.
  const std::vector<double> edges = ring_edges(0.008, 0.040, 10, 1.25);
  Profile p = rings_at(edges);
  for (const double r : p.r)
    p.sigma_theta.push_back(50e6 - 4e11 * (r - 0.0113) * (r - 0.0113));
  EXPECT_NEAR(peak_radius(p), 0.0113, 1e-12);
  // The vertex formula for equal spacing, with the spacing outside the peak, misses it on these
  // radii by more than a tenth of a millimetre: graded rings need the uneven form.
  std::size_t k = 0;
  while (p.sigma_theta[k + 1] > p.sigma_theta[k])
    ++k;
  const double y0 = p.sigma_theta[k - 1], y1 = p.sigma_theta[k], y2 = p.sigma_theta[k + 1];
  const double equal_spacing =
      p.r[k] + 0.5 * (p.r[k + 1] - p.r[k]) * (y0 - y2) / (y0 - 2.0 * y1 + y2);
  EXPECT_GT(std::abs(equal_spacing - 0.0113), 1e-4);
}

TEST(WellboreProfile, EnvelopeRadiusInterpolatesTheYieldExcessAndHalfTheLocalSpacing) {
  // f = sigma_theta - (q sigma_r + C_0) linear in r, zero at 12 mm: with q and C_0 of c = 1 MPa,
  // phi = 30 deg, sigma_r = 5 MPa everywhere and sigma_theta chosen to make f = -1e9 (r - 12 mm).
  const double phi = 30.0 * M_PI / 180.0, c = 1e6;
  const double q = std::pow(std::tan(0.25 * M_PI + 0.5 * phi), 2);
  const double c0 = 2.0 * c * std::sqrt(q);
  const std::vector<double> edges = ring_edges(0.008, 0.040, 8, 1.3);
  Profile p = rings_at(edges);
  for (const double r : p.r) {
    p.sigma_r.push_back(5e6);
    p.sigma_theta.push_back(q * 5e6 + c0 - 1e9 * (r - 0.012));
  }
  const EnvelopeRadius e = envelope_radius(p, 0.008, c, phi);
  EXPECT_FALSE(e.beyond_profile);
  EXPECT_NEAR(e.radius, 0.012, 1e-9);
  std::size_t outer = 0;
  while (p.r[outer] < 0.012)
    ++outer;
  EXPECT_NEAR(e.uncertainty, 0.5 * (p.r[outer] - p.r[outer - 1]), 1e-15);
}
