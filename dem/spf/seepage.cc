#include "dem/spf/seepage.h"

#include <cmath>

namespace sandbridge::spf {

dem::Vec3 seepage_force(const CylindricalGrid& grid, const std::vector<double>& p,
                        const dem::Vec3& c, double radius) {
  const double a = 2.0 / 3.0 * M_PI * radius * radius;  // Eq. 3.18
  const dem::Vec3 ex{radius, 0.0, 0.0}, ey{0.0, radius, 0.0}, ez{0.0, 0.0, radius};
  return {a * (grid.interpolate(p, c - ex) - grid.interpolate(p, c + ex)),
          a * (grid.interpolate(p, c - ey) - grid.interpolate(p, c + ey)),
          a * (grid.interpolate(p, c - ez) - grid.interpolate(p, c + ez))};
}

void SeepageCoupling::apply(dem::ParticleSystem& ps, double /*time*/, double /*dt*/) {
  ps.enable_external_force();
  const CylindricalGrid& grid = flow_.grid();
  const std::vector<double>& p = flow_.pressure();
  total_ = dem::Vec3{};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const std::uint32_t id = ps.id[i];
    if (id >= applied_.size())
      applied_.resize(static_cast<std::size_t>(id) + 1, dem::Vec3{});
    const dem::Vec3 f =
        ps.is_removed(i) ? dem::Vec3{} : seepage_force(grid, p, ps.position(i), ps.radius[i]);
    const dem::Vec3 change = f - applied_[id];
    ps.efx[i] += change.x;
    ps.efy[i] += change.y;
    ps.efz[i] += change.z;
    applied_[id] = f;
    total_ += f;
  }
}

}  // namespace sandbridge::spf
