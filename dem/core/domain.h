#pragma once
// The simulation box: bounds and, per axis, whether it is periodic. Periodic images of a pair are
// addressed by a shift index 0..26 into shift_vector(), computed when the neighbour list is built.

#include <array>
#include <cmath>
#include <cstdint>

#include "dem/core/parameters.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem {

class Domain {
 public:
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);

  /// Sets bounds and periodicity; throws InputError when a periodic length is not positive.
  void set(const Vec3& lower, const Vec3& upper, std::array<bool, 3> periodic);

  const Vec3& lower() const { return lower_; }
  const Vec3& upper() const { return upper_; }
  double length(int axis) const { return axis == 0 ? L_.x : axis == 1 ? L_.y : L_.z; }
  bool periodic(int axis) const { return periodic_[static_cast<std::size_t>(axis)]; }
  bool any_periodic() const { return periodic_[0] || periodic_[1] || periodic_[2]; }
  double volume() const { return L_.x * L_.y * L_.z; }

  /// Shift index of image offsets (sx, sy, sz) in {-1, 0, 1}^3; 13 is no shift.
  static std::uint8_t shift_index(int sx, int sy, int sz) {
    return static_cast<std::uint8_t>((sx + 1) * 9 + (sy + 1) * 3 + (sz + 1));
  }
  const Vec3& shift_vector(std::uint8_t s) const { return shifts_[s]; }

  /// Nearest periodic image of a separation vector.
  Vec3 minimum_image(Vec3 d) const {
    if (periodic_[0])
      d.x = wrap(d.x, L_.x);
    if (periodic_[1])
      d.y = wrap(d.y, L_.y);
    if (periodic_[2])
      d.z = wrap(d.z, L_.z);
    return d;
  }

 private:
  // Separations within one box length of the nearest image (the usual case: positions are
  // wrapped at every neighbour-list build) need a comparison, not a division.
  static double wrap(double d, double L) {
    if (d > 0.5 * L) {
      d -= L;
    } else if (d < -0.5 * L) {
      d += L;
    }
    if (std::abs(d) > 0.5 * L)
      d -= L * std::nearbyint(d / L);
    return d;
  }
  Vec3 lower_{0, 0, 0}, upper_{1, 1, 1}, L_{1, 1, 1};
  std::array<bool, 3> periodic_{false, false, false};
  std::array<Vec3, 27> shifts_{};
};

}  // namespace sandbridge::dem
