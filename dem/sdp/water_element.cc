#include "dem/sdp/water_element.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace sandbridge::dem::sdp {

namespace {
void require(bool ok, const char* what, double value, const char* allowed) {
  if (!ok)
    throw std::invalid_argument(std::string(what) + " = " + dem::format_number(value) +
                                " is not allowed: " + allowed);
}
}  // namespace

double pore_pressure_from_void_change(double void_volume_reduction, double fluid_compressibility,
                                      double initial_porosity, double initial_volume) {
  require(fluid_compressibility > 0, "fluid compressibility", fluid_compressibility, "> 0");
  require(initial_porosity > 0 && initial_porosity < 1, "initial porosity", initial_porosity,
          "in (0, 1)");
  require(initial_volume > 0, "initial volume", initial_volume, "> 0");
  return void_volume_reduction / (fluid_compressibility * initial_porosity * initial_volume);
}

double void_volume_reduction(double volume_before, double porosity_before, double volume_after,
                             double porosity_after) {
  return volume_before * porosity_before - volume_after * porosity_after;
}

double pore_pressure_exact(double fluid_bulk_modulus, double void_volume_before,
                           double void_volume_after) {
  require(void_volume_before > 0 && void_volume_after > 0, "void volume", void_volume_after, "> 0");
  return fluid_bulk_modulus * std::log(void_volume_before / void_volume_after);
}

double skempton_b(double initial_porosity, double water_compressibility,
                  double skeleton_compressibility) {
  require(skeleton_compressibility > 0, "skeleton compressibility", skeleton_compressibility,
          "> 0");
  return 1.0 / (1.0 + initial_porosity * water_compressibility / skeleton_compressibility);
}

double skeleton_compressibility(double volumetric_strain, double mean_stress_increment) {
  require(mean_stress_increment != 0, "mean stress increment", mean_stress_increment, "non-zero");
  return volumetric_strain / mean_stress_increment;
}

double regular_packing_water_stiffness(double pore_pressure, double side_length,
                                       long particles_on_wall, double particle_overlap) {
  require(particle_overlap > 0, "particle overlap", particle_overlap,
          "> 0 (the sample must be compressed)");
  require(particles_on_wall > 0, "particles on the wall", static_cast<double>(particles_on_wall),
          "> 0");
  return 2 * pore_pressure * side_length * side_length / (particles_on_wall * particle_overlap);
}

double water_contact_sum(const std::vector<WaterContact>& contacts) {
  double sum = 0;
  for (const auto& c : contacts)
    sum += c.eta *
           (c.branch[0] * c.overlap[0] + c.branch[1] * c.overlap[1] + c.branch[2] * c.overlap[2]);
  return sum;
}

double irregular_packing_water_stiffness(double pore_pressure, double control_volume,
                                         double contact_sum) {
  require(contact_sum > 0, "water contact sum", contact_sum,
          "> 0 (no compressed contacts to carry the pore pressure)");
  return 3 * control_volume * pore_pressure / contact_sum;
}

double pore_pressure_from_water_stiffness(double water_stiffness, double control_volume,
                                          double contact_sum) {
  require(control_volume > 0, "control volume", control_volume, "> 0");
  return water_stiffness * contact_sum / (3 * control_volume);
}

double virtual_water_modulus(double average_water_stiffness, double average_radius) {
  require(average_radius > 0, "average radius", average_radius, "> 0");
  return average_water_stiffness / (4 * average_radius);
}

double particle_water_stiffness(double radius, double virtual_water_modulus) {
  return 4 * radius * virtual_water_modulus;
}

double dissipated_water_stiffness(double water_stiffness, double solid_stiffness, double beta) {
  require(beta >= 0 && beta <= 1, "dissipation factor beta", beta, "in [0, 1]");
  require(solid_stiffness > 0, "solid stiffness", solid_stiffness, "> 0");
  return beta * water_stiffness / ((1 - beta) * water_stiffness / solid_stiffness + 1);
}

DissipationBisection::DissipationBisection(double target, double tolerance, int max_iterations)
    : target_(target), tolerance_(tolerance), max_iterations_(max_iterations) {
  require(target >= 0 && target <= 1, "dissipation target alpha", target, "in [0, 1]");
  require(tolerance > 0, "bisection tolerance", tolerance, "> 0");
}

BisectionResult DissipationBisection::solve(
    const std::function<double(double beta)>& pressure_ratio) const {
  // Full drainage and no drainage need no search.
  if (target_ == 0 || target_ == 1)
    return {target_, pressure_ratio(target_), 1};
  double left = 0, right = 1;
  double beta = target_;  // the first trial, Eq. 4.48
  BisectionResult result;
  for (int n = 1; n <= max_iterations_; ++n) {
    const double ratio = pressure_ratio(beta);
    result = {beta, ratio, n};
    if (std::abs(ratio - target_) / target_ <= tolerance_)
      return result;                          // Eq. 4.49
    (ratio > target_ ? right : left) = beta;  // Q_n > 0: too much pressure left, lower beta
    beta = 0.5 * (left + right);
  }
  throw std::runtime_error(
      "water-element dissipation: the bisection for beta did not bracket the target pore "
      "pressure ratio " +
      dem::format_number(target_) + " (last beta " + dem::format_number(result.beta) + " gave " +
      dem::format_number(result.pressure_ratio) + " after " + std::to_string(max_iterations_) +
      " iterations); the DEM pore pressure must grow with beta and reach the target in [0, 1]");
}

}  // namespace sandbridge::dem::sdp
