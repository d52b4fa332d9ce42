#pragma once
// SDP: the "water element" of thesis chapters 4-5. Every particle carries a water element of the
// same size and position with a normal stiffness only; contact forces then have a solid part
// (effective stress) and a water part (pore pressure). These are the pure kernels: pore pressure
// from void change, Skempton's B, the water stiffness that reproduces a pore pressure, its
// per-particle distribution, its reduction during dissipation, and the bisection that finds the
// reduction factor of an irregular packing. Compression positive.

#include <functional>
#include <vector>

#include "dem/core/parameters.h"

namespace sandbridge::dem::sdp {

// ---- Pore pressure from volumes --------------------------------------------------------------

/// Excess pore pressure from a reduction of the void volume in an undrained sample, Eq. 4.2,
/// 4.13, 4.58: dU = dV_v / (C_f n0 V0). C_f: fluid compressibility [1/Pa].
double pore_pressure_from_void_change(double void_volume_reduction, double fluid_compressibility,
                                      double initial_porosity, double initial_volume);

/// Void volume reduction from the control volume and porosity before and after, Eq. 4.59.
double void_volume_reduction(double volume_before, double porosity_before, double volume_after,
                             double porosity_after);

/// Fluid mass conservation in a closed pore volume without linearisation:
/// p = K_f ln(V_p0 / V_p). Equal to Eq. 4.58 to first order in the volume change.
double pore_pressure_exact(double fluid_bulk_modulus, double void_volume_before,
                           double void_volume_after);

/// Skempton's B with incompressible grains, Eq. 4.52: B = 1 / (1 + n0 C_w / C_s).
double skempton_b(double initial_porosity, double water_compressibility,
                  double skeleton_compressibility);

/// Drained compressibility of the skeleton from a drained increment, Eq. 4.50-4.51:
/// C_s = (dV/V0) / dsigma_mean.
double skeleton_compressibility(double volumetric_strain, double mean_stress_increment);

// ---- Water element stiffness -------------------------------------------------------------------

/// Regular (simple cubic) packing, Eq. 4.14 (and its increment Eq. 4.54): the stiffness of one
/// water element whose contacts carry the pore pressure dU on a wall of side L0 touched by N1
/// particles, with particle-particle overlap dS_bb: k_w = 2 dU L0^2 / (N1 dS_bb).
double regular_packing_water_stiffness(double pore_pressure, double side_length,
                                       long particles_on_wall, double particle_overlap);

/// One contact's share of the Love-Weber sum in Eq. 4.26-4.30: the branch vector from the
/// particle centre to the contact point, the overlap vector D^n (normal overlap times the
/// contact normal) and eta (1/2 particle-particle, alpha/(1+alpha) particle-wall, Eq. 4.29).
struct WaterContact {
  double branch[3];
  double overlap[3];
  double eta;
};

/// Sum over particles and contacts of (x^c - x^p) . eta D^n, the denominator of Eq. 4.30.
double water_contact_sum(const std::vector<WaterContact>& contacts);

/// Irregular packing, Eq. 4.30: the water stiffness whose contact forces average to the pore
/// pressure dU over the control volume: K_w = 3 V dU / sum.
double irregular_packing_water_stiffness(double pore_pressure, double control_volume,
                                         double contact_sum);

/// Pore pressure carried by water elements of stiffness K_w (Eq. 4.28, the inverse of 4.30).
double pore_pressure_from_water_stiffness(double water_stiffness, double control_volume,
                                          double contact_sum);

/// Virtual Young's modulus of water from the average water stiffness, Eq. 4.33, and the
/// per-particle stiffness it gives, Eq. 4.34 (the same rule as the solid, Eq. 4.31-4.32).
double virtual_water_modulus(double average_water_stiffness, double average_radius);
double particle_water_stiffness(double radius, double virtual_water_modulus);

/// Water stiffness after the pore pressure falls to beta times its value while the contact's
/// total force is kept, Eq. 4.46: K_w1 = beta K_w0 / ((1 - beta) K_w0 / K_s + 1). Eq. 4.41 of the
/// regular packing reduces to the same expression once Eq. 4.37-4.40 are substituted (the
/// printed form of 4.41 is not dimensionally consistent; the derivation is followed here).
double dissipated_water_stiffness(double water_stiffness, double solid_stiffness, double beta);

// ---- Dissipation by bisection (irregular packing) -----------------------------------------------

/// Finds the reduction factor beta whose DEM pore pressure equals the target alpha u0, Eq.
/// 4.48-4.49: start at beta = alpha in [0, 1]; each DEM answer u_n(beta) moves one end of the
/// bracket. `pressure_ratio` runs the DEM with beta applied and returns u_n / u0, which must
/// grow with beta.
struct BisectionResult {
  double beta = 0.0;
  double pressure_ratio = 0.0;  ///< u_n / u0 at beta
  int iterations = 0;
};

class DissipationBisection {
 public:
  /// target: alpha in [0, 1]; tolerance: |u_n/u0 - alpha| / alpha (0.005 in the thesis).
  DissipationBisection(double target, double tolerance, int max_iterations = 60);
  BisectionResult solve(const std::function<double(double beta)>& pressure_ratio) const;

 private:
  double target_;
  double tolerance_;
  int max_iterations_;
};

}  // namespace sandbridge::dem::sdp
