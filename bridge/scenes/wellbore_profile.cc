// Ring profiles of a DEM sample and their comparison with Risnes.

#include "bridge/scenes/wellbore_profile.h"

#include <algorithm>
#include <cmath>

#include "bridge/run/run_context.h"
#include "bridge/scenes/sanding_output.h"
#include "dem/measure/sector.h"
#include "dem/spf/darcy_flow.h"

namespace sandbridge::bridge {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

std::vector<double> ring_edges(double r0, double r1, int n, double growth) {
  std::vector<double> edges{r0};
  const double first =
      growth == 1.0 ? (r1 - r0) / n : (r1 - r0) * (growth - 1.0) / (std::pow(growth, n) - 1.0);
  double width = first;
  for (int k = 0; k < n; ++k, width *= growth)
    edges.push_back(k + 1 == n ? r1 : edges.back() + width);
  return edges;
}

Profile measure_profile(const dem::Simulation& sim, const SampleFrame& f, double outer_radius,
                        const SandingTest& t, const spf::DarcyFlow* flow) {
  Profile p;
  const std::vector<double> edges =
      ring_edges(t.well_radius + t.profile_margin, outer_radius - t.profile_margin, t.profile_rings,
                 t.profile_ring_growth);
  const double dtheta = 2.0 * kPi / t.profile_sectors;
  for (int ring = 0; ring < t.profile_rings; ++ring) {
    double sr = 0.0, st = 0.0, phi = 0.0;
    std::size_t n = 0;
    for (int k = 0; k < t.profile_sectors; ++k) {
      dem::CylindricalSector s;
      s.origin = {f.axis_x, f.axis_y, 0.0};
      s.r_inner = edges[static_cast<std::size_t>(ring)];
      s.r_outer = edges[static_cast<std::size_t>(ring) + 1];
      s.theta_begin = k * dtheta;
      s.theta_end = s.theta_begin + dtheta;
      s.z_bottom = f.bottom;
      s.z_top = f.bottom + f.height;
      const dem::Measurement m = dem::measure(sim, s);
      const double th = s.theta_begin + 0.5 * dtheta;
      const double c = std::cos(th), sn = std::sin(th);
      const auto& S = m.stress;  // row-major xx xy xz yx yy ...
      sr += c * c * S[0] + 2.0 * c * sn * S[1] + sn * sn * S[4];
      st += sn * sn * S[0] - 2.0 * c * sn * S[1] + c * c * S[4];
      phi += m.porosity;
      n += m.n_particles;
    }
    const double rm =
        0.5 * (edges[static_cast<std::size_t>(ring)] + edges[static_cast<std::size_t>(ring) + 1]);
    p.r.push_back(rm);
    p.width.push_back(edges[static_cast<std::size_t>(ring) + 1] -
                      edges[static_cast<std::size_t>(ring)]);
    p.sigma_r.push_back(sr / t.profile_sectors);
    p.sigma_theta.push_back(st / t.profile_sectors);
    p.porosity.push_back(phi / t.profile_sectors);
    p.particles.push_back(n);
    const dem::Vec3 at{f.axis_x + rm, f.axis_y, f.bottom + 0.5 * f.height};
    p.pressure.push_back(flow ? flow->grid().interpolate(flow->pressure(), at) : 0.0);
    p.pressure_gradient.push_back(flow ? flow->grid().gradient(flow->pressure(), at).x : 0.0);
  }
  return p;
}

double peak_radius(const Profile& p) {
  const auto it = std::max_element(p.sigma_theta.begin(), p.sigma_theta.end());
  const std::size_t k = static_cast<std::size_t>(it - p.sigma_theta.begin());
  if (k == 0 || k + 1 == p.r.size())
    return p.r[k];
  const double x0 = p.r[k - 1], x1 = p.r[k], x2 = p.r[k + 1];
  const double y0 = p.sigma_theta[k - 1], y1 = p.sigma_theta[k], y2 = p.sigma_theta[k + 1];
  // The parabola through the three points, y = a (x - x1)^2 + b (x - x1) + y1: its vertex is at
  // x1 - b / (2 a), a maximum when a < 0.
  const double left = (y1 - y0) / (x1 - x0), right = (y2 - y1) / (x2 - x1);
  const double a = (right - left) / (x2 - x0);
  if (!(a < 0.0))
    return x1;
  const double b = left + a * (x1 - x0);  // the slope at x1
  return x1 - b / (2.0 * a);
}

EnvelopeRadius envelope_radius(const Profile& p, double well_radius, double cohesion,
                               double friction_angle) {
  const double q = std::pow(std::tan(0.25 * M_PI + 0.5 * friction_angle), 2);
  const double c0 = 2.0 * cohesion * std::sqrt(q);
  const auto excess = [&](std::size_t k) { return p.sigma_theta[k] - (q * p.sigma_r[k] + c0); };
  EnvelopeRadius e;
  std::size_t k = 0;
  while (k < p.r.size() && excess(k) >= 0.0)
    ++k;
  if (p.r.size() > 1) {
    const std::size_t outer = std::clamp<std::size_t>(k, 1, p.r.size() - 1);
    e.uncertainty = 0.5 * (p.r[outer] - p.r[outer - 1]);
  }
  if (k == 0) {
    e.radius = well_radius;
  } else if (k == p.r.size()) {
    e.radius = p.r.back();
    e.beyond_profile = true;
  } else {
    const double f0 = excess(k - 1), f1 = excess(k);
    e.radius = p.r[k - 1] + (p.r[k] - p.r[k - 1]) * f0 / (f0 - f1);
  }
  return e;
}

ProfileComparison report_profile(RunContext& context, const std::string& name,
                                 const std::string& title, const Profile& p,
                                 const std::optional<RisnesSolution>& risnes,
                                 const std::optional<RadialLoads>& loads) {
  CsvTable table;
  table.columns = {"r [m]",
                   "sigma_r DEM [Pa]",
                   "sigma_theta DEM [Pa]",
                   "pressure [Pa]",
                   "sigma_r total DEM [Pa]",
                   "sigma_theta total DEM [Pa]",
                   "sigma_r Risnes [Pa]",
                   "sigma_theta Risnes [Pa]",
                   "porosity [1]",
                   "particles [1]"};
  ProfileComparison c;
  c.plastic_radius_dem = peak_radius(p);
  std::size_t n_elastic = 0;
  for (std::size_t k = 0; k < p.r.size(); ++k) {
    const double srt = p.sigma_r[k] + p.pressure[k], stt = p.sigma_theta[k] + p.pressure[k];
    double sr_a = 0.0, st_a = 0.0;
    if (risnes) {
      const RisnesPoint a = risnes->at(p.r[k]);
      sr_a = a.sigma_r;
      st_a = a.sigma_theta;
      if (!a.plastic) {
        const double e = std::abs(stt - st_a) / std::abs(st_a);
        c.elastic_sigma_theta_max_error = std::max(c.elastic_sigma_theta_max_error, e);
        c.elastic_sigma_theta_mean_error += e;
        ++n_elastic;
      }
    }
    table.rows.push_back({p.r[k], p.sigma_r[k], p.sigma_theta[k], p.pressure[k], srt, stt, sr_a,
                          st_a, p.porosity[k], static_cast<double>(p.particles[k])});
  }
  if (n_elastic > 0)
    c.elastic_sigma_theta_mean_error /= static_cast<double>(n_elastic);
  if (loads) {
    const double uniform =
        (loads->outer_radius - loads->inner_radius) / static_cast<double>(p.r.size());
    double hoop = 0.0, exact = loads->outer_effective * loads->outer_radius;
    for (std::size_t k = 0; k < p.r.size(); ++k) {
      const double dr = p.width.size() == p.r.size() ? p.width[k] : uniform;
      hoop += p.sigma_theta[k] * dr;
      exact += p.r[k] * (1.0 - p.porosity[k]) * p.pressure_gradient[k] * dr;
    }
    c.hoop_force_balance_error = std::abs(hoop - exact) / std::abs(exact);
  }
  context.write_csv(name + ".csv", table);

  PlotSpec plot;
  plot.title = title;
  plot.xlabel = "r [mm]";
  plot.ylabel = "total stress [MPa]";
  plot.x_scale = 1e3;
  plot.y_scale = 1e-6;
  plot.series = {{name + ".csv", "r [m]", "sigma_r total DEM [Pa]", "sigma_r DEM", "o"},
                 {name + ".csv", "r [m]", "sigma_theta total DEM [Pa]", "sigma_theta DEM", "s"}};
  plot.vertical_lines = {c.plastic_radius_dem};
  if (risnes) {
    c.plastic_radius_risnes = risnes->plastic_radius();
    plot.series.push_back({name + ".csv", "r [m]", "sigma_r Risnes [Pa]", "sigma_r Risnes", "-"});
    plot.series.push_back(
        {name + ".csv", "r [m]", "sigma_theta Risnes [Pa]", "sigma_theta Risnes", "--"});
    plot.vertical_lines.push_back(c.plastic_radius_risnes);
  }
  context.plot(name, plot);
  return c;
}

nlohmann::json to_json(const ProfileComparison& c, bool with_reference) {
  nlohmann::json j = {{"plastic_radius_dem_m", c.plastic_radius_dem}};
  if (c.hoop_force_balance_error >= 0.0)
    j["hoop_force_balance_relative_error"] = c.hoop_force_balance_error;
  if (with_reference) {
    j["plastic_radius_risnes_m"] = c.plastic_radius_risnes;
    j["elastic_sigma_theta_max_relative_error"] = c.elastic_sigma_theta_max_error;
    j["elastic_sigma_theta_mean_relative_error"] = c.elastic_sigma_theta_mean_error;
  }
  return j;
}

}  // namespace sandbridge::bridge
