#pragma once
// Particle size distributions for sample preparation: a uniform range of radii (PFC's
// `ball generate radius rlo rhi`) or a sieve table of (diameter, cumulative mass fraction), as a
// grain-size analysis reports it. Draws are seeded so that a sample is reproducible.

#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dem/core/parameters.h"

namespace sandbridge::dem {

class SizeDistribution {
 public:
  /// Declares "size distribution", "radius min", "radius max" and "size table" in the current
  /// subsection.
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);

  /// Uniform radius in [r_min, r_max] (m).
  static SizeDistribution uniform(double r_min, double r_max);
  /// Table of (diameter in m, cumulative mass fraction passing), diameters increasing, fractions
  /// non-decreasing from 0 to 1. Within each interval diameters are uniform; the interval is
  /// drawn with probability proportional to its mass fraction over its mean grain volume, so
  /// that the mass (not the count) follows the table.
  static SizeDistribution table(std::vector<std::pair<double, double>> diameter_fraction);

  /// Throws InputError naming `parameter_prefix`/... for an impossible distribution.
  void check(const std::string& parameter_prefix = "") const;
  double sample_radius(std::mt19937_64& rng) const;
  double smallest_radius() const;
  double largest_radius() const;
  /// Mean volume of a drawn grain (m^3): the expected number of grains of a solid volume V is
  /// V over it.
  double mean_grain_volume() const;
  /// Mass fraction (equivalently solid-volume fraction) of grains with diameter below d.
  double cumulative_mass_fraction(double diameter) const;
  bool is_table() const { return !table_.empty(); }

 private:
  double radius_min_ = 0.5e-3, radius_max_ = 0.5e-3;
  std::vector<std::pair<double, double>> table_;
  std::vector<double> interval_probability_;  // cumulative, by count
};

/// Reads "d1:F1, d2:F2, ..." (diameter in m, cumulative mass fraction); throws InputError
/// naming `parameter` and the entry that does not parse.
std::vector<std::pair<double, double>> parse_size_table(const std::string& parameter,
                                                        const std::string& text);

}  // namespace sandbridge::dem
