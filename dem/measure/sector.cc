#include "dem/measure/sector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "dem/core/parameters.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {

namespace {

constexpr double two_pi = 2.0 * M_PI;

/// Angle in [0, 2 pi).
double wrap(double t) {
  t = std::fmod(t, two_pi);
  return t < 0.0 ? t + two_pi : t;
}

bool full_turn(const CylindricalSector& s) {
  return s.theta_end - s.theta_begin >= two_pi * (1.0 - 1e-15);
}

/// Whether a point (relative to the axis) lies in the annular wedge.
bool in_annular_wedge(const CylindricalSector& s, double x, double y) {
  const double rho2 = x * x + y * y;
  if (rho2 > s.r_outer * s.r_outer || rho2 < s.r_inner * s.r_inner)
    return false;
  return full_turn(s) || wrap(std::atan2(y, x) - s.theta_begin) <= s.theta_end - s.theta_begin;
}

/// Points where the circle (cx, cy, a) meets the origin-centred circle of radius r, appended as
/// (x, y).
void circle_circle(double cx, double cy, double a, double r,
                   std::vector<std::array<double, 2>>& out) {
  const double d = std::hypot(cx, cy);
  if (!(d > 0.0) || d >= a + r || d <= std::abs(a - r))
    return;
  // Along the line of centres from the origin: foot at l, half chord h.
  const double l = (d * d + r * r - a * a) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, r * r - l * l));
  const double ux = cx / d, uy = cy / d;
  out.push_back({l * ux - h * uy, l * uy + h * ux});
  out.push_back({l * ux + h * uy, l * uy - h * ux});
}

/// Points where the circle (cx, cy, a) meets the line through the origin at angle t.
void circle_line(double cx, double cy, double a, double t,
                 std::vector<std::array<double, 2>>& out) {
  const double ux = std::cos(t), uy = std::sin(t);
  // |rho u - c|^2 = a^2: rho^2 - 2 rho (u.c) + |c|^2 - a^2 = 0.
  const double b = ux * cx + uy * cy;
  const double disc = b * b - (cx * cx + cy * cy - a * a);
  if (disc <= 0.0)
    return;
  const double q = std::sqrt(disc);
  for (double rho : {b - q, b + q})
    out.push_back({rho * ux, rho * uy});
}

/// Sum over the pieces of a circle between consecutive split angles whose mid-angle passes
/// `keep`, of `integral(alpha, beta)`.
template <class Keep, class Integral>
double sum_arcs(std::vector<double> angles, Keep keep, Integral integral) {
  if (angles.empty()) {
    return keep(0.0) ? integral(0.0, two_pi) : 0.0;
  }
  for (double& t : angles)
    t = wrap(t);
  std::sort(angles.begin(), angles.end());
  double total = 0.0;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const double alpha = angles[k];
    const double beta = k + 1 < angles.size() ? angles[k + 1] : angles.front() + two_pi;
    if (beta - alpha <= 0.0)
      continue;
    if (keep(0.5 * (alpha + beta)))
      total += integral(alpha, beta);
  }
  return total;
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the three-term recurrence).
struct GaussLegendre {
  static constexpr int n = 10;
  std::array<double, n> x{}, w{};
  GaussLegendre() {
    for (int i = 0; i < n; ++i) {
      double t = std::cos(M_PI * (i + 0.75) / (n + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = t;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (t * p1 - p0) / (t * t - 1.0);
        const double step = p1 / dp;
        t -= step;
        if (std::abs(step) < 1e-16)
          break;
      }
      x[static_cast<std::size_t>(i)] = t;
      w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - t * t) * dp * dp);
    }
  }
};

}  // namespace

double CylindricalSector::volume() const {
  return 0.5 * (theta_end - theta_begin) * (r_outer * r_outer - r_inner * r_inner) *
         (z_top - z_bottom);
}

bool CylindricalSector::contains(const Vec3& x) const {
  return x.z >= z_bottom && x.z <= z_top && in_annular_wedge(*this, x.x - origin.x, x.y - origin.y);
}

void CylindricalSector::check() const {
  if (!(r_inner >= 0.0))
    throw InputError("sector inner radius", format_number(r_inner), ">= 0 m");
  if (!(r_outer > r_inner))
    throw InputError("sector outer radius", format_number(r_outer),
                     "> the inner radius " + format_number(r_inner) + " m");
  if (!(theta_end > theta_begin && theta_end - theta_begin <= two_pi * (1.0 + 1e-15)))
    throw InputError("sector angles",
                     format_number(theta_begin) + " .. " + format_number(theta_end),
                     "begin < end <= begin + 2 pi rad");
  if (!(z_top > z_bottom))
    throw InputError("sector top", format_number(z_top),
                     "> the bottom " + format_number(z_bottom) + " m");
}

double disc_sector_area(const CylindricalSector& s, double cx, double cy, double a) {
  if (!(a > 0.0))
    return 0.0;
  // Green's theorem: area = 1/2 of the contour integral of (x dy - y dx) over the boundary of
  // the intersection, which is made of arcs of the disc's circle inside the annular wedge, arcs
  // of the outer circle inside the disc and the wedge (counter-clockwise), and arcs of the inner
  // circle inside them (clockwise). The radial edges lie on lines through the origin, where
  // x dy - y dx vanishes, so they contribute nothing; their ends only split the arcs.
  const bool wedge = !full_turn(s);
  const auto in_wedge = [&](double x, double y) {
    return !wedge || wrap(std::atan2(y, x) - s.theta_begin) <= s.theta_end - s.theta_begin;
  };
  const auto in_disc = [&](double x, double y) {
    return (x - cx) * (x - cx) + (y - cy) * (y - cy) <= a * a;
  };

  // The disc's own circle.
  std::vector<std::array<double, 2>> points;
  circle_circle(cx, cy, a, s.r_outer, points);
  if (s.r_inner > 0.0)
    circle_circle(cx, cy, a, s.r_inner, points);
  if (wedge) {
    circle_line(cx, cy, a, s.theta_begin, points);
    circle_line(cx, cy, a, s.theta_end, points);
  }
  std::vector<double> angles;
  for (const auto& q : points)
    angles.push_back(std::atan2(q[1] - cy, q[0] - cx));
  double area = sum_arcs(
      angles,
      [&](double t) { return in_annular_wedge(s, cx + a * std::cos(t), cy + a * std::sin(t)); },
      [&](double alpha, double beta) {
        // x = cx + a cos t, y = cy + a sin t: x dy - y dx = (a^2 + a cx cos t + a cy sin t) dt.
        return 0.5 * (a * a * (beta - alpha) + a * cx * (std::sin(beta) - std::sin(alpha)) -
                      a * cy * (std::cos(beta) - std::cos(alpha)));
      });

  // The outer and inner circles of the annulus.
  const auto annulus_circle = [&](double r, double sign) {
    std::vector<std::array<double, 2>> q;
    circle_circle(cx, cy, a, r, q);
    std::vector<double> t;
    for (const auto& pt : q)
      t.push_back(std::atan2(pt[1], pt[0]));
    if (wedge) {
      t.push_back(s.theta_begin);
      t.push_back(s.theta_end);
    }
    return sign * sum_arcs(
                      t,
                      [&](double u) {
                        const double x = r * std::cos(u), y = r * std::sin(u);
                        return in_disc(x, y) && in_wedge(x, y);
                      },
                      [&](double alpha, double beta) { return 0.5 * r * r * (beta - alpha); });
  };
  area += annulus_circle(s.r_outer, 1.0);
  if (s.r_inner > 0.0)
    area += annulus_circle(s.r_inner, -1.0);
  return std::max(0.0, area);
}

double sphere_sector_volume(const CylindricalSector& s, const Vec3& centre, double radius) {
  const double z_lo = std::max(s.z_bottom, centre.z - radius);
  const double z_hi = std::min(s.z_top, centre.z + radius);
  if (!(z_hi > z_lo) || !(radius > 0.0))
    return 0.0;
  const double cx = centre.x - s.origin.x, cy = centre.y - s.origin.y;
  const double d = std::hypot(cx, cy);
  if (d - radius >= s.r_outer || d + radius <= s.r_inner)
    return 0.0;
  // Slices z = z_c + R sin(u) have radius a = R cos(u) and dz = R cos(u) du: the square-root
  // ends of the sphere become smooth. The slice area has kinks where the slice circle touches
  // a boundary of the wedge: there the u range is split.
  const double u_lo = std::asin(std::clamp((z_lo - centre.z) / radius, -1.0, 1.0));
  const double u_hi = std::asin(std::clamp((z_hi - centre.z) / radius, -1.0, 1.0));
  std::vector<double> breaks = {u_lo, u_hi};
  std::vector<double> touching = {std::abs(d - s.r_outer), d + s.r_outer, d};
  if (s.r_inner > 0.0) {
    touching.push_back(std::abs(d - s.r_inner));
    touching.push_back(d + s.r_inner);
  }
  if (!full_turn(s))
    for (double t : {s.theta_begin, s.theta_end}) {
      const double ux = std::cos(t), uy = std::sin(t);
      touching.push_back(std::abs(ux * cy - uy * cx));  // distance to the edge's line
      for (double r : {s.r_inner, s.r_outer})
        touching.push_back(std::hypot(cx - r * ux, cy - r * uy));  // to the sector's corners
    }
  for (double a_touch : touching) {
    if (!(a_touch < radius))
      continue;
    const double u = std::acos(a_touch / radius);
    for (double b : {u, -u})
      if (b > u_lo && b < u_hi)
        breaks.push_back(b);
  }
  std::sort(breaks.begin(), breaks.end());
  static const GaussLegendre gauss;
  // On each panel u = b0 + (b1 - b0) phi(t), phi(t) = 3 t^2 - 2 t^3: where the slice touches a
  // boundary the area grows like (distance)^(3/2), a half-integer power that phi turns into a
  // polynomial in t, so that Gauss-Legendre converges fast on both ends of every panel.
  const int sub_panels = 2;
  double volume = 0.0;
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
    const double span = breaks[k + 1] - breaks[k];
    if (!(span > 0.0))
      continue;
    for (int m = 0; m < sub_panels; ++m) {
      const double h = 1.0 / sub_panels, mid = (m + 0.5) * h;
      for (int g = 0; g < GaussLegendre::n; ++g) {
        const double t = mid + 0.5 * h * gauss.x[static_cast<std::size_t>(g)];
        const double u = breaks[k] + span * t * t * (3.0 - 2.0 * t);
        const double du_dt = span * 6.0 * t * (1.0 - t);
        const double a = radius * std::cos(u);
        volume += 0.5 * h * gauss.w[static_cast<std::size_t>(g)] * du_dt *
                  disc_sector_area(s, cx, cy, a) * radius * std::cos(u);
      }
    }
  }
  return volume;
}

Measurement measure(const Simulation& sim, const CylindricalSector& sector) {
  sector.check();
  const ParticleSystem& p = sim.particles();
  Measurement m;
  double solid = 0.0, v_inside = 0.0;
  std::vector<char> inside(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i))
      continue;
    solid += sphere_sector_volume(sector, p.position(i), p.radius[i]);
    if (sector.contains(p.position(i))) {
      inside[i] = 1;
      ++m.n_particles;
      v_inside += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
    }
  }
  m.porosity = 1.0 - solid / sector.volume();
  measure_inside(sim, inside, v_inside, m);
  return m;
}

}  // namespace sandbridge::dem
