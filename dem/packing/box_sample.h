#pragma once
// Sample preparation in a box: random sequential addition of spheres with a uniform radius
// distribution (seeded, reproducible), six plane walls, and servo consolidation of the walls to
// a target stress until the unbalanced-force ratio is below a tolerance (1 % as the thesis).

#include <array>
#include <cstdint>
#include <string>

#include "dem/core/parameters.h"
#include "dem/core/vec3.h"
#include "dem/packing/equilibrium_parameters.h"

namespace sandbridge::dem {

class Simulation;

struct BoxSampleRequest {
  Vec3 lower{0, 0, 0}, upper{0.01, 0.01, 0.01};  ///< m
  std::size_t n_particles = 1000;
  double radius_min = 0.5e-3, radius_max = 0.5e-3;  ///< m, uniform distribution
  double density = 2650.0;                          ///< kg/m^3
  std::uint64_t seed = 1;
};

/// Parameters of a servo-consolidated box sample (the dem-box-consolidation scene): Sample,
/// Walls, Consolidation and the Equilibrium controls of the consolidation.
struct BoxConsolidationParameters {
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);

  BoxSampleRequest sample;
  double wall_stiffness = 1.0e6;  ///< N/m
  double wall_friction = 0.0;
  Vec3 target_stress{2.0e5, 2.0e5, 2.0e5};  ///< Pa
  /// Tolerances, step limit and servo speed of the consolidation (and the hold's servo); a
  /// box built in code keeps its slower servo of 0.2 m/s.
  EquilibriumParameters equilibrium{0.01, 0.01, 200000, 0.2};
};

/// Solid fraction that the random close packing of spheres reaches (about 0.64, Scott & Kilgour
/// 1969); random sequential placement without overlap jams well below it (0.38 for equal spheres,
/// Torquato, Uche & Stillinger 2006), so a request above it can never be placed.
constexpr double kRandomCloseSolidFraction = 0.64;

/// Solid fraction the request's grains would fill in the box, from the mean of r^3 of the
/// uniform radius distribution.
double expected_solid_fraction(const BoxSampleRequest& request);

/// Throws InputError before any work when the request cannot be placed: a radius range that is
/// not one, more grain volume than random close packing holds (count_parameter named), or more
/// grains than the available memory holds (memory_estimate.h).
void check_box_sample(const BoxSampleRequest& request, const std::string& count_parameter);

/// Adds n non-overlapping spheres inside the box; throws InputError naming the fraction reached
/// when they do not fit.
void add_random_spheres_in_box(Simulation& sim, const BoxSampleRequest& request);

/// Adds six plane walls on the faces of the box (x-, x+, y-, y+, z-, z+), returns the index of
/// the first.
std::size_t add_box_walls(Simulation& sim, const Vec3& lower, const Vec3& upper, double stiffness,
                          double friction);

struct ConsolidationResult {
  bool converged = false;
  long steps = 0;
  double unbalanced_force_ratio = 0.0;
  std::array<double, 6> wall_stress{};  ///< Pa, compression positive
};

/// Servo-controls the six box walls starting at `first_wall` toward the principal stresses
/// (sx, sy, sz) (Pa), cycling until every wall stress is within stress_tolerance of its target
/// and the unbalanced-force ratio is below force_tolerance, or max_steps.
ConsolidationResult consolidate_box(Simulation& sim, std::size_t first_wall,
                                    const Vec3& target_stress, double stress_tolerance,
                                    double force_tolerance, long max_steps);

}  // namespace sandbridge::dem
