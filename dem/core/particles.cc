#include "dem/core/particles.h"

#include <cmath>

namespace sandbridge::dem {

std::size_t ParticleSystem::add(const Vec3& p, double r, double density, double normal_stiffness,
                                std::uint8_t mat) {
  const double m = density * 4.0 / 3.0 * M_PI * r * r * r;
  x.push_back(p.x);
  y.push_back(p.y);
  z.push_back(p.z);
  for (auto* v : {&vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz})
    v->push_back(0.0);
  if (has_external_force())
    for (auto* v : {&efx, &efy, &efz})
      v->push_back(0.0);
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  stiffness.push_back(normal_stiffness);
  material.push_back(mat);
  flags.push_back(0);
  id.push_back(next_id_++);
  return radius.size() - 1;
}

void ParticleSystem::reserve(std::size_t n) {
  for (auto* v : {&x,  &y,  &z,  &vx, &vy, &vz,     &wx,   &wy,       &wz,          &fx,
                  &fy, &fz, &tx, &ty, &tz, &radius, &mass, &inv_mass, &inv_inertia, &stiffness})
    v->reserve(n);
  material.reserve(n);
  flags.reserve(n);
  id.reserve(n);
}

void ParticleSystem::set_position(std::size_t i, const Vec3& p) {
  x[i] = p.x;
  y[i] = p.y;
  z[i] = p.z;
}

void ParticleSystem::set_velocity(std::size_t i, const Vec3& v) {
  vx[i] = v.x;
  vy[i] = v.y;
  vz[i] = v.z;
}

void ParticleSystem::set_spin(std::size_t i, const Vec3& w) {
  wx[i] = w.x;
  wy[i] = w.y;
  wz[i] = w.z;
}

namespace {
template <class Array>
void apply_order(Array& a, const std::vector<std::uint32_t>& order) {
  if (a.empty())
    return;
  Array b(a.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    b[k] = a[order[k]];
  a.swap(b);
}
}  // namespace

void ParticleSystem::permute(const std::vector<std::uint32_t>& order) {
  for (auto* v :
       {&x,  &y,  &z,  &vx,  &vy,  &vz,  &wx,     &wy,   &wz,       &fx,          &fy,       &fz,
        &tx, &ty, &tz, &efx, &efy, &efz, &radius, &mass, &inv_mass, &inv_inertia, &stiffness})
    apply_order(*v, order);
  apply_order(material, order);
  apply_order(flags, order);
  apply_order(id, order);
}

void ParticleSystem::enable_external_force() {
  if (has_external_force())
    return;
  efx.assign(size(), 0.0);
  efy.assign(size(), 0.0);
  efz.assign(size(), 0.0);
}

double ParticleSystem::total_mass() const {
  double m = 0.0;
  for (std::size_t i = 0; i < size(); ++i)
    if (!is_removed(i))
      m += mass[i];
  return m;
}

}  // namespace sandbridge::dem
