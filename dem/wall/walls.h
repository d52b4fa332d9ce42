#pragma once
// Rigid walls: planes and cylinders (particles inside or outside). Each wall has its own
// stiffness and friction (linear law, stiffness in series with the particle's, Eq. 4.9) and
// moves with a prescribed velocity or under a servo that drives its normal stress toward a
// target, as PFC's servo: v = G (sigma - sigma_target), G = alpha A / (k_total dt).

#include <string>
#include <vector>

#include "dem/core/parameters.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem {

enum class WallShape { plane, cylinder_inside, cylinder_outside };

/// Contact between a sphere and a wall: overlap (> 0 in contact), unit normal from the sphere
/// toward the wall, and the wall's velocity at the contact point.
struct WallContactGeometry {
  double overlap = -1.0;
  Vec3 normal;
  Vec3 wall_velocity;
};

struct Wall {
  WallShape shape = WallShape::plane;
  std::string name;
  // Plane: a point and the unit normal pointing into the particles' side.
  // Cylinder: a point on the axis, the unit axis, the radius.
  Vec3 point;
  Vec3 direction{0, 0, 1};
  double radius = 0.0;  ///< m (cylinders)
  double height = 0.0;  ///< m, cylinder length over which stress is averaged (cylinders)
  double area = 0.0;    ///< m^2, area over which a plane's normal stress is averaged

  // Contact properties.
  double stiffness = 1.0e8;  ///< wall normal stiffness (N/m); 0 means rigid
  double shear_normal_ratio = 1.0;
  double friction = 0.0;
  double young_modulus = 0.0;  ///< Pa, for Hertz-Mindlin contacts; 0 means rigid
  double poisson_ratio = 0.25;

  // Motion: translation velocity (planes) or radial velocity (cylinders).
  Vec3 velocity;
  double radial_velocity = 0.0;  ///< m/s, positive opening
  bool servo = false;
  double target_stress = 0.0;       ///< Pa, compression positive
  double servo_gain_factor = 0.5;   ///< alpha of G = alpha A / (k dt)
  double servo_max_velocity = 1.0;  ///< m/s

  // Results of the last step.
  Vec3 force;                  ///< total force the particles exert on the wall (N)
  double normal_force = 0.0;   ///< compression positive (N)
  double stiffness_sum = 0.0;  ///< sum of contact stiffnesses (N/m)
  long n_contacts = 0;

  static Wall plane(const Vec3& point, const Vec3& inward_normal, double area);
  static Wall cylinder(const Vec3& axis_point, const Vec3& axis, double radius, double height,
                       bool particles_inside);

  /// Normal stress on the wall (Pa, compression positive).
  double stress() const;
  WallContactGeometry contact(const Vec3& x, double r) const;
  /// Moves the wall over dt and, under servo, updates its velocity from the current stress.
  void advance(double dt);
  void update_servo(double dt);

  /// Declares the contact and servo parameters of a wall family in the current subsection.
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);
};

}  // namespace sandbridge::dem
