#pragma once
// Terzaghi's one-dimensional consolidation (thesis Eq. 4.63-4.67, after Craig 2004): a layer of
// thickness d drained at z = 0 and closed at z = d, with a uniform initial excess pore pressure.
// The series are summed to 20,000 terms, enough for the layer averages at T_v = 0 (their terms
// fall as 1/M^2) and far more than needed later.

namespace sandbridge::dem::sdp {

/// Coefficient of consolidation c_v = k / (m_v gamma_w) (Eq. 4.64); k hydraulic conductivity
/// (m/s), m_v coefficient of volume compressibility (1/Pa), gamma_w unit weight of water (N/m^3).
double consolidation_coefficient(double conductivity, double volume_compressibility,
                                 double water_unit_weight);

/// Time factor T_v = c_v t / d^2 (Eq. 4.64).
double time_factor(double consolidation_coefficient, double time, double drainage_path);

/// u_e / u_i at depth z / d from the drained face, Eq. 4.63.
double terzaghi_pressure_ratio(double depth_ratio, double time_factor);

/// Mean of u_e / u_i over the depths z1 / d .. z2 / d, Eq. 4.63 integrated term by term.
double terzaghi_layer_pressure_ratio(double depth_ratio_top, double depth_ratio_bottom,
                                     double time_factor);

/// Average degree of consolidation U (Eq. 4.67); the settlement since the start of dissipation
/// is U times the final settlement m_v dsigma' H (Eq. 4.65-4.66).
double terzaghi_average_consolidation(double time_factor);

}  // namespace sandbridge::dem::sdp
