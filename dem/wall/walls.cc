#include "dem/wall/walls.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sandbridge::dem {

namespace {
Vec3 unit(const Vec3& v) {
  const double l = norm(v);
  if (!(l > 0.0))
    throw InputError("Wall/direction", "zero vector", "a non-zero direction");
  return (1.0 / l) * v;
}
}  // namespace

Wall Wall::plane(const Vec3& point, const Vec3& inward_normal, double area) {
  Wall w;
  w.shape = WallShape::plane;
  w.point = point;
  w.direction = unit(inward_normal);
  w.area = area;
  return w;
}

Wall Wall::cylinder(const Vec3& axis_point, const Vec3& axis, double radius, double height,
                    bool particles_inside) {
  if (!(radius > 0.0))
    throw InputError("Wall/radius", dem::format_number(radius), "> 0 m");
  Wall w;
  w.shape = particles_inside ? WallShape::cylinder_inside : WallShape::cylinder_outside;
  w.point = axis_point;
  w.direction = unit(axis);
  w.radius = radius;
  w.height = height;
  return w;
}

double Wall::stress() const {
  const double a = shape == WallShape::plane ? area : 2.0 * M_PI * radius * height;
  return a > 0.0 ? normal_force / a : 0.0;
}

WallContactGeometry Wall::contact(const Vec3& x, double r) const {
  WallContactGeometry g;
  if (shape == WallShape::plane) {
    const double d = dot(x - point, direction);
    g.overlap = r - d;
    g.normal = -direction;
    g.wall_velocity = velocity;
    return g;
  }
  const Vec3 rel = x - point;
  const Vec3 radial = rel - dot(rel, direction) * direction;
  const double rho = norm(radial);
  if (!(rho > 0.0)) {
    // On the axis: only an outside-face cylinder can touch it, from any side.
    g.overlap = shape == WallShape::cylinder_outside ? r + radius : -1.0;
    g.normal = {1, 0, 0};
    return g;
  }
  const Vec3 er = (1.0 / rho) * radial;
  if (shape == WallShape::cylinder_inside) {
    g.overlap = r - (radius - rho);
    g.normal = er;
  } else {
    g.overlap = r - (rho - radius);
    g.normal = -er;
  }
  g.wall_velocity = velocity + radial_velocity * er;
  return g;
}

void Wall::update_servo(double dt) {
  if (!servo)
    return;
  const double a = shape == WallShape::plane ? area : 2.0 * M_PI * radius * height;
  const double k = std::max(stiffness_sum, 1.0e-30);
  const double gain = servo_gain_factor * a / (k * dt);
  double v = gain * (stress() - target_stress);
  v = std::clamp(v, -servo_max_velocity, servo_max_velocity);
  // Positive v moves the wall away from the particles.
  if (shape == WallShape::plane) {
    velocity = -v * direction;
  } else {
    radial_velocity = shape == WallShape::cylinder_inside ? v : -v;
  }
}

void Wall::advance(double dt) {
  point += dt * velocity;
  if (shape != WallShape::plane)
    radius += dt * radial_velocity;
}

void Wall::declare_parameters(ParameterSchema& s) {
  s.declare_real("stiffness", 1.0e8, 0.0, 1.0e15, "N/m",
                 "Wall normal stiffness, in series with the particle's; 0 means rigid.");
  s.declare_real("shear to normal stiffness ratio", 1.0, 0.0, 10.0, "1",
                 "Ratio of tangential to normal stiffness at wall contacts.");
  s.declare_real("friction", 0.0, 0.0, 10.0, "1", "Coulomb friction coefficient at the wall.");
  s.declare_real("servo gain factor", 0.5, 0.0, 1.0, "1",
                 "alpha in the servo gain G = alpha A / (k_total dt).");
  s.declare_real("servo max velocity", 1.0, 0.0, 1.0e3, "m/s",
                 "Largest wall speed the servo may command.");
}

void Wall::parse_parameters(const ParameterValues& v) {
  stiffness = v.get_real("stiffness");
  shear_normal_ratio = v.get_real("shear to normal stiffness ratio");
  friction = v.get_real("friction");
  servo_gain_factor = v.get_real("servo gain factor");
  servo_max_velocity = v.get_real("servo max velocity");
  if (stiffness < 0.0)
    throw InputError(v.full_path("stiffness"), dem::format_number(stiffness), ">= 0 N/m");
}

}  // namespace sandbridge::dem
