#include "dem/verify/impact.h"

#include <algorithm>
#include <cmath>

#include "dem/core/simulation.h"

namespace sandbridge::dem {

ImpactMeasurement run_impact(const ImpactSetup& q) {
  Simulation sim;
  sim.contact() = q.contact;
  sim.integration().local_damping = 0.0;
  sim.integration().gravity = {0, 0, 0};
  sim.integration().time_step = q.time_step;
  const double r = q.radius;
  double v_before;
  if (q.against_wall) {
    sim.add_particle({r, 0, 0}, r, q.density);
    sim.particles().set_velocity(0, {-q.normal_speed, q.tangential_speed, 0});
    Wall w = Wall::plane({0, 0, 0}, {1, 0, 0}, 1.0);
    w.stiffness = q.wall_stiffness;
    w.friction = q.wall_friction;
    w.young_modulus = 0.0;  // rigid for Hertz
    sim.walls().push_back(w);
    v_before = q.normal_speed;
  } else {
    sim.add_particle({-r, 0, 0}, r, q.density);
    sim.add_particle({r, 0, 0}, r, q.density);
    sim.particles().set_velocity(0, {0.5 * q.normal_speed, 0, 0});
    sim.particles().set_velocity(1, {-0.5 * q.normal_speed, 0, 0});
    v_before = 0.5 * q.normal_speed;
  }
  sim.setup();
  auto overlap = [&]() {
    const ParticleSystem& p = sim.particles();
    return q.against_wall ? r - p.x[0] : 2.0 * r - (p.x[1] - p.x[0]);
  };
  ImpactMeasurement m;
  m.mass = sim.particles().mass[0];
  double t_prev = 0.0, d_prev = overlap();
  bool started = false;
  for (long k = 0; k < 10000000; ++k) {
    const double d = overlap();
    const double t = sim.time();
    if (d > 0.0)
      started = true;
    if (started && d <= 0.0) {
      m.duration = t_prev + (t - t_prev) * d_prev / (d_prev - d);
      break;
    }
    m.peak_overlap = std::max(m.peak_overlap, d);
    t_prev = t;
    d_prev = d;
    sim.step(1);
    m.peak_force = std::max(m.peak_force, std::abs(sim.particles().fx[0]));
  }
  sim.step(5);  // free flight after separation
  const Vec3 v = sim.particles().velocity(0);
  m.normal_restitution = std::abs(v.x) / v_before;
  if (q.tangential_speed != 0.0)
    m.tangential_velocity_ratio = v.y / q.tangential_speed;
  m.spin_after = norm(sim.particles().spin(0));
  return m;
}

}  // namespace sandbridge::dem
