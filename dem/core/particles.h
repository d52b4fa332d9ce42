#pragma once
// Particle state in structure-of-arrays layout: one contiguous array per component so that the
// integration and contact loops stream through memory and vectorise.

#include <cstdint>
#include <vector>

#include "dem/core/staggered_allocator.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem {

class SectionWriter;
class SectionReader;

/// Bits of ParticleSystem::flags.
enum ParticleFlag : std::uint8_t {
  flag_fixed = 1,    ///< velocity and spin prescribed, not integrated
  flag_removed = 2,  ///< taken out of the model (produced sand, drilled hole); no forces
  flag_band = 4,     ///< lies in the DEM/FEM overlap band
};

/// One per-particle array; see StaggeredAllocator for why the starts are staggered.
template <class T>
using ParticleArray = std::vector<T, StaggeredAllocator<T>>;

/// Spheres. Arrays are indexed by the current index, which may change on reordering; `id` is the
/// stable identity that survives it.
class ParticleSystem {
 public:
  /// Appends a sphere at rest; returns its index. Mass and inertia from radius and density.
  /// `normal_stiffness` is the per-particle normal stiffness of the linear law (N/m).
  std::size_t add(const Vec3& position, double radius, double density, double normal_stiffness,
                  std::uint8_t material = 0);
  void reserve(std::size_t n);
  std::size_t size() const { return radius.size(); }

  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 spin(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
  Vec3 force(std::size_t i) const { return {fx[i], fy[i], fz[i]}; }
  Vec3 torque(std::size_t i) const { return {tx[i], ty[i], tz[i]}; }
  void set_position(std::size_t i, const Vec3& p);
  void set_velocity(std::size_t i, const Vec3& v);
  void set_spin(std::size_t i, const Vec3& w);
  bool is_fixed(std::size_t i) const { return (flags[i] & flag_fixed) != 0; }
  bool is_removed(std::size_t i) const { return (flags[i] & flag_removed) != 0; }

  /// External force per particle (N), added to the contact forces every step and kept until
  /// changed: the hook through which fluid couplings act. Allocated on first use.
  void enable_external_force();
  bool has_external_force() const { return !efx.empty(); }

  double total_mass() const;

  /// Reorders every array: the particle now at index k is the one that was at order[k].
  void permute(const std::vector<std::uint32_t>& order);

  /// Every array and the next stable id, for checkpoints (core/state_checkpoint.cc).
  void save_checkpoint(SectionWriter& out) const;
  void load_checkpoint(const SectionReader& in);

  // Kinematics (m, m/s, rad/s).
  ParticleArray<double> x, y, z;
  ParticleArray<double> vx, vy, vz;
  ParticleArray<double> wx, wy, wz;
  // Resultant force (N) and torque (N m) of the current step.
  ParticleArray<double> fx, fy, fz;
  ParticleArray<double> tx, ty, tz;
  // External forces (N), empty until enable_external_force().
  ParticleArray<double> efx, efy, efz;
  // Properties.
  ParticleArray<double> radius;       ///< m
  ParticleArray<double> mass;         ///< kg
  ParticleArray<double> inv_mass;     ///< 1/kg
  ParticleArray<double> inv_inertia;  ///< 1/(kg m^2), solid sphere I = 2/5 m R^2
  ParticleArray<double> stiffness;    ///< per-particle normal stiffness k (N/m), Eq. 4.31
  std::vector<std::uint8_t> material;
  std::vector<std::uint8_t> flags;
  std::vector<std::uint32_t> id;

 private:
  std::uint32_t next_id_ = 0;
};

}  // namespace sandbridge::dem
