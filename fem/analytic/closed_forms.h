#pragma once
// Closed-form solutions the FEM far field is verified against. Pure functions, no deal.II.
// Stresses and pressures are compression positive; displacements are positive outward (radial)
// or along the coordinate axes.

#include <vector>

namespace sandbridge::fem::analytic {

// ---- Terzaghi 1D consolidation (thesis Eq. 4.63-4.67) --------------------------------------
// Column of height H, drained at the top (z = H), impermeable base (z = 0), load q applied at t=0.

/// Initial (undrained) pore pressure p0 = alpha M q / (K + 4G/3 + alpha^2 M), written with 1/M.
double terzaghi_initial_pressure(double load, double alpha, double inverse_m, double oedometric);
/// p(z, t) = (4 p0/pi) sum_k (-1)^k/(2k+1) cos((2k+1) pi z/(2H)) exp(-(2k+1)^2 pi^2 c t/(4H^2)).
double terzaghi_pressure(double z, double t, double height, double p0, double c);
/// Degree of consolidation U = 1 - (8/pi^2) sum_k exp(-(2k+1)^2 pi^2 c t/(4H^2)) / (2k+1)^2.
double terzaghi_degree_of_consolidation(double t, double height, double c);

// ---- Mandel's problem (Cheng & Detournay 1988) ---------------------------------------------
// Slab |x| < a between rigid frictionless platens carrying 2F per unit length, drained at |x| = a.

/// First n roots of tan(a) = (1 - nu)/(nu_u - nu) a.
std::vector<double> mandel_roots(double nu, double nu_u, unsigned int n);
/// p(x, t) = 2 p0 sum sin a_n/(a_n - sin a_n cos a_n) (cos(a_n x/a) - cos a_n) exp(-a_n^2 c t/a^2),
/// p0 = B (1 + nu_u) F/(3a).
double mandel_pressure(double x, double t, double a, double force, double skempton_b, double nu,
                       double nu_u, double c);
/// Undrained centre pressure p0 = B (1 + nu_u) F / (3a).
double mandel_initial_pressure(double a, double force, double skempton_b, double nu_u);
/// Vertical platen displacement at y = b (negative: compression):
/// u_y/b = -F(1-nu)/(2Ga) + F(1-nu_u)/(Ga) sum sin a_n cos a_n/(a_n - sin a_n cos a_n) e^(...).
double mandel_platen_displacement(double b, double t, double a, double force, double shear,
                                  double nu, double nu_u, double c);

// ---- Lame thick-walled cylinder (plane strain) ---------------------------------------------

struct PolarStress {
  double rr = 0.0;
  double tt = 0.0;
  double rt = 0.0;
};

/// Inner pressure p_i at r_i, outer pressure p_o at r_o.
PolarStress lame_stress(double r, double r_i, double r_o, double p_i, double p_o);
/// Radial displacement from a stress-free state, plane strain.
double lame_radial_displacement(double r, double r_i, double r_o, double p_i, double p_o,
                                double shear, double nu);

// ---- Kirsch: hole of radius a under sigma_H (x), sigma_h (y), well pressure p_w -------------

PolarStress kirsch_stress(double r, double theta, double a, double sigma_H, double sigma_h,
                          double p_w);
/// Displacement caused by drilling (from the in-situ state), plane strain: radial and tangential.
void kirsch_displacement(double r, double theta, double a, double sigma_H, double sigma_h,
                         double p_w, double shear, double nu, double& u_r, double& u_theta);

// ---- Steady radial Darcy flow ---------------------------------------------------------------

/// P(r) = P_i + (P_o - P_i) ln(r/R_i)/ln(R_o/R_i).
double radial_darcy_pressure(double r, double r_i, double r_o, double p_i, double p_o);
/// Thesis Eq. 3.26: q = 2 pi k h (P_o - P_i) / (mu ln(R_o/R_i)), toward the well.
double radial_darcy_rate(double k, double h, double mu, double r_i, double r_o, double p_i,
                         double p_o);

// ---- Risnes et al. (1982) elastic zone with radial flow (thesis Eq. 3.27-3.28) -------------
// Total stresses in an elastic annulus R_c < r < R_o with sigma_r(R_c) = sigma_rc, sigma_r(R_o) =
// sigma_ro and the steady logarithmic pressure from P_c to P_o; beta is the Biot coefficient.

PolarStress risnes_elastic_stress(double r, double r_c, double r_o, double sigma_rc,
                                  double sigma_ro, double p_c, double p_o, double nu, double beta);

// ---- Duncan-Fama plastic radius (Mohr-Coulomb, no flow, infinite medium) ------------------
/// R_c = R_w [2(sigma (q-1) + C0) / ((1+q)((q-1) p_w + C0))]^(1/(q-1)), q = (1+sin phi)/(1-sin
/// phi), C0 = 2 c cos phi/(1 - sin phi); returns R_w when the wall does not yield.
double duncan_fama_plastic_radius(double r_w, double sigma, double p_w, double cohesion,
                                  double friction_angle_rad);

}  // namespace sandbridge::fem::analytic
