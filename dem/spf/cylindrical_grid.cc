#include "dem/spf/cylindrical_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sandbridge::spf {

void GridParameters::declare_parameters(dem::ParameterSchema& s) {
  s.enter_subsection("SPF");
  s.enter_subsection("Flow grid");
  s.declare_real("inner radius", 0.008, 0.0, 1.0e3, "m",
                 "Well radius R_i: inner edge of the grid.");
  s.declare_real("outer radius", 0.08, 0.0, 1.0e4, "m", "Outer radius R_0 of the grid.");
  s.declare_real("bottom", 0.0, -1.0e4, 1.0e4, "m", "z of the lower platen.");
  s.declare_real("height", 0.015, 0.0, 1.0e4, "m", "Distance between the platens h.");
  s.declare_real("centre x", 0.0, -1.0e4, 1.0e4, "m", "x of the well axis.");
  s.declare_real("centre y", 0.0, -1.0e4, 1.0e4, "m", "y of the well axis.");
  s.declare_integer("blocks r", 9, 1, 10000, "Number of blocks along the radius.");
  s.declare_integer("blocks theta", 18, 3, 10000, "Number of blocks around the circle.");
  s.declare_integer("blocks z", 2, 1, 10000, "Number of blocks between the platens.");
  s.declare_selection("radial spacing", "geometric", {"uniform", "geometric"},
                      "uniform: equal Delta r; geometric: equal r_{i+1}/r_i (blocks grow with r).");
  s.leave_subsection();
  s.leave_subsection();
}

void GridParameters::parse_parameters(const dem::ParameterValues& v_in) {
  dem::ParameterValues v = v_in;
  v.enter_subsection("SPF");
  v.enter_subsection("Flow grid");
  inner_radius = v.get_real("inner radius");
  outer_radius = v.get_real("outer radius");
  bottom = v.get_real("bottom");
  height = v.get_real("height");
  centre_x = v.get_real("centre x");
  centre_y = v.get_real("centre y");
  n_r = static_cast<int>(v.get_integer("blocks r"));
  n_theta = static_cast<int>(v.get_integer("blocks theta"));
  n_z = static_cast<int>(v.get_integer("blocks z"));
  const std::string s = v.get_text("radial spacing");
  if (s == "uniform")
    spacing = RadialSpacing::uniform;
  else if (s == "geometric")
    spacing = RadialSpacing::geometric;
  else
    throw dem::InputError("SPF/Flow grid/radial spacing", s, "uniform or geometric");
  check();
}

void GridParameters::check() const {
  const std::string sec = "SPF/Flow grid/";
  if (!(inner_radius > 0.0))
    throw dem::InputError(sec + "inner radius", dem::format_number(inner_radius), "> 0 m");
  if (!(outer_radius > inner_radius))
    throw dem::InputError(sec + "outer radius", dem::format_number(outer_radius),
                          "> inner radius (" + dem::format_number(inner_radius) + " m)");
  if (!(height > 0.0))
    throw dem::InputError(sec + "height", dem::format_number(height), "> 0 m");
  if (n_r < 1)
    throw dem::InputError(sec + "blocks r", std::to_string(n_r), ">= 1");
  if (n_theta < 3)
    throw dem::InputError(sec + "blocks theta", std::to_string(n_theta), ">= 3");
  if (n_z < 1)
    throw dem::InputError(sec + "blocks z", std::to_string(n_z), ">= 1");
}

CylindricalGrid::CylindricalGrid(const GridParameters& p) : p_(p) {
  p_.check();
  r_.resize(n_r() + 1);
  const double n = static_cast<double>(p_.n_r);
  for (std::size_t i = 0; i <= n_r(); ++i) {
    const double f = static_cast<double>(i) / n;
    if (p_.spacing == RadialSpacing::uniform)
      r_[i] = p_.inner_radius + f * (p_.outer_radius - p_.inner_radius);
    else
      r_[i] = p_.inner_radius * std::pow(p_.outer_radius / p_.inner_radius, f);
  }
  r_.back() = p_.outer_radius;
  d_theta_ = 2.0 * M_PI / static_cast<double>(p_.n_theta);
  dz_ = p_.height / static_cast<double>(p_.n_z);
}

std::array<std::size_t, 3> CylindricalGrid::node_ijk(std::size_t n) const {
  const std::size_t i = n % (n_r() + 1);
  const std::size_t jk = n / (n_r() + 1);
  return {i, jk % n_theta(), jk / n_theta()};
}

std::array<std::size_t, 3> CylindricalGrid::block_ijk(std::size_t b) const {
  const std::size_t i = b % n_r();
  const std::size_t jk = b / n_r();
  return {i, jk % n_theta(), jk / n_theta()};
}

dem::Vec3 CylindricalGrid::node_position(std::size_t n) const {
  const auto [i, j, k] = node_ijk(n);
  const double t = theta(j);
  return {p_.centre_x + r_[i] * std::cos(t), p_.centre_y + r_[i] * std::sin(t), z(k)};
}

dem::Vec3 CylindricalGrid::block_centre(std::size_t b) const {
  const auto [i, j, k] = block_ijk(b);
  const double rc = 0.5 * (r_[i] + r_[i + 1]);
  const double t = (static_cast<double>(j) + 0.5) * d_theta_;
  return {p_.centre_x + rc * std::cos(t), p_.centre_y + rc * std::sin(t), z(k) + 0.5 * dz_};
}

double CylindricalGrid::block_volume(std::size_t b) const {
  const std::size_t i = block_ijk(b)[0];
  return 0.5 * (r_[i + 1] * r_[i + 1] - r_[i] * r_[i]) * d_theta_ * dz_;
}

std::array<std::size_t, 8> CylindricalGrid::block_nodes(std::size_t i, std::size_t j,
                                                        std::size_t k) const {
  return {
      node(i, j, k),     node(i + 1, j, k),     node(i + 1, j + 1, k),     node(i, j + 1, k),
      node(i, j, k + 1), node(i + 1, j, k + 1), node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)};
}

BlockLocation CylindricalGrid::locate(const dem::Vec3& x) const {
  BlockLocation loc;
  const double dx = x.x - p_.centre_x, dy = x.y - p_.centre_y;
  loc.r = std::hypot(dx, dy);
  double t = std::atan2(dy, dx);
  if (t < 0.0)
    t += 2.0 * M_PI;
  loc.theta = t;
  if (loc.r > 0.0) {
    loc.cos_theta = dx / loc.r;
    loc.sin_theta = dy / loc.r;
  }
  // Radial block: the last node not above r, clamped to the grid.
  const auto it = std::upper_bound(r_.begin(), r_.end(), loc.r);
  const std::ptrdiff_t ir = (it - r_.begin()) - 1;
  loc.i = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(ir, 0, p_.n_r - 1));
  const double tj = std::floor(t / d_theta_);
  loc.j = static_cast<std::size_t>(std::clamp(tj, 0.0, static_cast<double>(p_.n_theta - 1)));
  const double zk = std::floor((x.z - p_.bottom) / dz_);
  loc.k = static_cast<std::size_t>(std::clamp(zk, 0.0, static_cast<double>(p_.n_z - 1)));
  loc.xi = (loc.r - r_[loc.i]) / (r_[loc.i + 1] - r_[loc.i]);
  loc.eta = (t - theta(loc.j)) / d_theta_;
  loc.zeta = (x.z - z(loc.k)) / dz_;
  return loc;
}

std::array<double, 8> CylindricalGrid::shape_functions(double xi, double eta, double zeta) {
  // Eq. 3.13 (N8 carries the factor (z - z1)/(z2 - z1), as N5..N7 do).
  const double a0 = 1.0 - xi, b0 = 1.0 - eta, c0 = 1.0 - zeta;
  return {a0 * b0 * c0,   xi * b0 * c0,   xi * eta * c0,   a0 * eta * c0,
          a0 * b0 * zeta, xi * b0 * zeta, xi * eta * zeta, a0 * eta * zeta};
}

double CylindricalGrid::interpolate(const std::vector<double>& nodal, const dem::Vec3& x) const {
  const BlockLocation loc = locate(x);
  const auto nodes = block_nodes(loc.i, loc.j, loc.k);
  const auto n = shape_functions(loc.xi, loc.eta, loc.zeta);
  double p = 0.0;  // Eq. 3.11: P = N d_e
  for (int a = 0; a < 8; ++a)
    p += n[a] * nodal[nodes[a]];
  return p;
}

dem::Vec3 CylindricalGrid::gradient(const std::vector<double>& nodal, const dem::Vec3& x) const {
  const BlockLocation loc = locate(x);
  const auto nd = block_nodes(loc.i, loc.j, loc.k);
  double p[8];
  for (int a = 0; a < 8; ++a)
    p[a] = nodal[nd[a]];
  const double xi = loc.xi, eta = loc.eta, zeta = loc.zeta;
  const double a0 = 1.0 - xi, b0 = 1.0 - eta, c0 = 1.0 - zeta;
  // Derivatives of Eq. 3.13 with respect to the local coordinates.
  const double d_xi = b0 * c0 * (p[1] - p[0]) + eta * c0 * (p[2] - p[3]) +
                      b0 * zeta * (p[5] - p[4]) + eta * zeta * (p[6] - p[7]);
  const double d_eta = a0 * c0 * (p[3] - p[0]) + xi * c0 * (p[2] - p[1]) +
                       a0 * zeta * (p[7] - p[4]) + xi * zeta * (p[6] - p[5]);
  const double d_zeta = a0 * b0 * (p[4] - p[0]) + xi * b0 * (p[5] - p[1]) +
                        xi * eta * (p[6] - p[2]) + a0 * eta * (p[7] - p[3]);
  const double dp_dr = d_xi / (r_[loc.i + 1] - r_[loc.i]);
  const double r_safe = std::max(loc.r, 1.0e-3 * p_.inner_radius);
  const double dp_dt = d_eta / (d_theta_ * r_safe);  // (1/r) dP/dtheta
  const double dp_dz = d_zeta / dz_;
  const double c = loc.cos_theta, s = loc.sin_theta;
  return {c * dp_dr - s * dp_dt, s * dp_dr + c * dp_dt, dp_dz};
}

}  // namespace sandbridge::spf
