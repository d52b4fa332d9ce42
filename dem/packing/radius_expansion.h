#pragma once
// Sample preparation by radius expansion (Itasca's PFC procedure): grains drawn from a size
// distribution until their volume is (1 - n_target) times the vessel's, placed at random at a
// fraction of their size inside a box, a cylinder or a hollow cylinder (inner and outer radius,
// height, between two platens), then grown in stages while the model cycles, and brought to
// equilibrium. The vessel's walls are then servo-controlled to the consolidation stresses
// (radial and axial for cylinders; sigma_x, sigma_y, sigma_z for a box) until the mean
// unbalanced force ratio is below a tolerance (1 % in the thesis). Everything is seeded and
// reproducible.

#include <cstdint>
#include <string>

#include "dem/core/parameters.h"
#include "dem/core/vec3.h"
#include "dem/packing/size_distribution.h"

namespace sandbridge::dem {

class Simulation;

enum class VesselShape { box, cylinder, hollow_cylinder };

/// The vessel a sample is made in. Cylinders stand on the z axis with their base at z = 0.
struct Vessel {
  VesselShape shape = VesselShape::cylinder;
  Vec3 lower{0, 0, 0}, upper{0.01, 0.01, 0.01};  ///< box corners (m)
  double inner_radius = 0.0;                     ///< m, hollow cylinder only
  double outer_radius = 5.0e-3;                  ///< m, cylinders
  double height = 10.0e-3;                       ///< m, cylinders
  double volume() const;
  /// Throws InputError when the vessel has no room for a grain of radius r_max.
  void check(double r_max) const;
};

/// Where the vessel's walls are in Simulation::walls(). Cylinders: bottom and top platens, the
/// outer cylinder (grains inside) and, for a hollow cylinder, the inner one (grains outside).
/// Box: six planes x-, x+, y-, y+, z-, z+ from `first`.
struct VesselWalls {
  VesselShape shape = VesselShape::cylinder;
  std::size_t first = 0;
  std::size_t bottom = 0, top = 1, outer = 2;
  std::size_t inner = static_cast<std::size_t>(-1);  ///< none unless hollow
  bool has_inner() const { return inner != static_cast<std::size_t>(-1); }
};

struct RadiusExpansionParameters {
  /// Declares the "Packing" subsection (vessel, size distribution, target porosity, expansion).
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);
  /// Grains the packing will hold: the solid volume of the target porosity over the mean grain
  /// volume of the size distribution.
  double expected_particle_count() const;

  Vessel vessel;
  SizeDistribution sizes = SizeDistribution::uniform(0.4e-3, 1.3e-3);
  double density = 2650.0;       ///< kg/m^3
  double target_porosity = 0.4;  ///< 1, from the nominal solid volume sum V_p / V_vessel
  std::uint64_t seed = 1;
  double initial_size_fraction = 0.5;  ///< grains are placed at this fraction of their radius
  int expansion_stages = 10;           ///< growth stages from the initial to the full size
  long steps_per_stage = 500;          ///< cycles after each growth stage
  /// A stage whose mean wall stress exceeds this stops the growth: the target porosity is then
  /// not reachable at this stress (Pa).
  double stress_limit = 1.0e7;
  double friction = 0.0;          ///< grain friction while packing (restored afterwards)
  double wall_stiffness = 0.0;    ///< N/m, 0 means rigid
  double force_tolerance = 0.01;  ///< unbalanced force ratio of the final equilibrium
  long max_equilibrium_steps = 20000;
};

struct PackingResult {
  std::size_t n_particles = 0;
  double target_porosity = 0.0;
  double porosity = 0.0;  ///< reached, 1 - sum V_p / V_vessel
  bool target_reached = false;
  /// Why the target was not reached (empty when it was).
  std::string message;
  double mean_wall_stress = 0.0;  ///< Pa, at the end
  double unbalanced_force_ratio = 0.0;
  long steps = 0;
  VesselWalls walls;
};

/// Draws the grains, adds the vessel's walls, grows the grains and cycles to equilibrium. The
/// simulation's contact and integration parameters are used as set (friction replaced by
/// `friction` while packing).
PackingResult pack_by_radius_expansion(Simulation& sim, const RadiusExpansionParameters& request);

/// Scales every radius by `factor`, with mass, inertia and the linear-law stiffness k = 4 R E_c
/// (Eq. 4.31) following; rebuilds the neighbour list and the time step.
void scale_radii(Simulation& sim, double factor);

/// 1 - sum V_p / V for the grains not removed, V the volume inside the walls now.
double vessel_porosity(const Simulation& sim, const VesselWalls& walls);
/// Volume inside the walls now (m^3).
double vessel_volume(const Simulation& sim, const VesselWalls& walls);

struct CylinderConsolidationResult {
  bool converged = false;
  long steps = 0;
  double unbalanced_force_ratio = 0.0;
  double radial_stress = 0.0;  ///< Pa, outer wall (compression positive)
  double inner_stress = 0.0;   ///< Pa, inner wall of a hollow cylinder
  double axial_stress = 0.0;   ///< Pa, mean of the platens
};

/// Keeps the areas of the walls (platen annulus, cylinder heights) equal to the current vessel.
void update_vessel_wall_areas(Simulation& sim, const VesselWalls& walls);

/// Servo-controls the cylinder walls to `radial_stress` and the platens to `axial_stress` (Pa),
/// cycling until every wall stress is within stress_tolerance of its target and the unbalanced
/// force ratio is below force_tolerance, or max_steps.
CylinderConsolidationResult consolidate_cylinder(Simulation& sim, const VesselWalls& walls,
                                                 double radial_stress, double axial_stress,
                                                 double stress_tolerance, double force_tolerance,
                                                 long max_steps);

/// The same with the platens alone under servo control to `axial_stress`: the cylinder walls
/// stay where they are (one-dimensional compression in a rigid cylinder).
CylinderConsolidationResult compress_cylinder_axially(Simulation& sim, const VesselWalls& walls,
                                                      double axial_stress, double stress_tolerance,
                                                      double force_tolerance, long max_steps);

}  // namespace sandbridge::dem
