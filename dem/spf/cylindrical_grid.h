#pragma once
// Cylindrical grid of flow blocks inside the DEM zone (thesis section 3.2.2, Fig. 3.2 and 3.7):
// n_r x n_theta x n_z blocks between the well radius and the outer radius, full circle in theta
// (periodic), between the two platens in z. Pressures live on the nodes (block corners); inside a
// block they are interpolated with the trilinear shape functions of Eq. 3.11-3.13 written in
// (r, theta, z).
//
// Layout: node (i, j, k), i = 0..n_r, j = 0..n_theta-1, k = 0..n_z, has index
// (k n_theta + j)(n_r + 1) + i; block (i, j, k), i < n_r, k < n_z, has index (k n_theta + j) n_r +
// i.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "dem/core/parameters.h"
#include "dem/core/vec3.h"

namespace sandbridge::spf {

enum class RadialSpacing { uniform, geometric };

struct GridParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);
  /// Throws dem::InputError for an impossible grid.
  void check() const;

  double inner_radius = 0.008;  ///< m, well radius R_i (Table 3.1)
  double outer_radius = 0.08;   ///< m, R_0
  double bottom = 0.0;          ///< m, z of the lower platen
  double height = 0.015;        ///< m, h
  double centre_x = 0.0;        ///< m, well axis
  double centre_y = 0.0;        ///< m
  int n_r = 9;                  ///< blocks along r (section 3.3.2: 9 x 18 x 2)
  int n_theta = 18;
  int n_z = 2;
  RadialSpacing spacing = RadialSpacing::geometric;  ///< exact nodal log profile
};

/// Where a point falls: the block and the local coordinates (0..1 inside, outside when the point
/// lies beyond the grid and the block's polynomial is extrapolated).
struct BlockLocation {
  std::size_t i = 0, j = 0, k = 0;
  double xi = 0.0, eta = 0.0, zeta = 0.0;
  double r = 0.0, theta = 0.0;
  double cos_theta = 1.0, sin_theta = 0.0;
};

class CylindricalGrid {
 public:
  explicit CylindricalGrid(const GridParameters& p);

  const GridParameters& parameters() const { return p_; }
  std::size_t n_r() const { return static_cast<std::size_t>(p_.n_r); }
  std::size_t n_theta() const { return static_cast<std::size_t>(p_.n_theta); }
  std::size_t n_z() const { return static_cast<std::size_t>(p_.n_z); }
  std::size_t n_nodes() const { return (n_r() + 1) * n_theta() * (n_z() + 1); }
  std::size_t n_blocks() const { return n_r() * n_theta() * n_z(); }

  std::size_t node(std::size_t i, std::size_t j, std::size_t k) const {
    return (k * n_theta() + j % n_theta()) * (n_r() + 1) + i;
  }
  std::size_t block(std::size_t i, std::size_t j, std::size_t k) const {
    return (k * n_theta() + j) * n_r() + i;
  }
  /// Indices of a node or block from its flat index.
  std::array<std::size_t, 3> node_ijk(std::size_t n) const;
  std::array<std::size_t, 3> block_ijk(std::size_t b) const;

  double r(std::size_t i) const { return r_[i]; }
  double theta(std::size_t j) const { return static_cast<double>(j) * d_theta_; }
  double z(std::size_t k) const { return p_.bottom + static_cast<double>(k) * dz_; }
  double d_theta() const { return d_theta_; }
  double dz() const { return dz_; }
  const std::vector<double>& radii() const { return r_; }

  dem::Vec3 node_position(std::size_t n) const;
  dem::Vec3 block_centre(std::size_t b) const;
  /// Exact volume of block b: (r2^2 - r1^2)/2 dtheta dz.
  double block_volume(std::size_t b) const;

  /// The eight corner nodes of block (i, j, k) in the order of Eq. 3.13: N1 (r1, t1, z1),
  /// N2 (r2, t1, z1), N3 (r2, t2, z1), N4 (r1, t2, z1), then N5..N8 the same at z2.
  std::array<std::size_t, 8> block_nodes(std::size_t i, std::size_t j, std::size_t k) const;

  /// Block holding the point (nearest block for points outside the grid).
  BlockLocation locate(const dem::Vec3& x) const;

  /// Shape functions of Eq. 3.13 at local coordinates (xi, eta, zeta) in [0, 1]^3.
  static std::array<double, 8> shape_functions(double xi, double eta, double zeta);

  /// Pressure at a point from nodal pressures, Eq. 3.11-3.12.
  double interpolate(const std::vector<double>& nodal, const dem::Vec3& x) const;
  /// Cartesian gradient of the interpolated field at a point: dP/dr, (1/r) dP/dtheta, dP/dz of
  /// the shape functions (Eq. 3.13 differentiated), rotated to x, y.
  dem::Vec3 gradient(const std::vector<double>& nodal, const dem::Vec3& x) const;

 private:
  GridParameters p_;
  std::vector<double> r_;
  double d_theta_ = 0.0;
  double dz_ = 0.0;
};

}  // namespace sandbridge::spf
