#include "dem/spf/seepage.h"

#include "dem/core/assert.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace sandbridge::spf {

dem::Vec3 seepage_force(const CylindricalGrid& grid, const std::vector<double>& p,
                        const dem::Vec3& c, double radius, SeepageMethod method) {
  if (method == SeepageMethod::gradient)  // Eq. 3.18 for linear P: -V grad P
    return -(4.0 / 3.0 * M_PI * radius * radius * radius) * grid.gradient(p, c);
  const double a = 2.0 / 3.0 * M_PI * radius * radius;  // Eq. 3.18
  const dem::Vec3 ex{radius, 0.0, 0.0}, ey{0.0, radius, 0.0}, ez{0.0, 0.0, radius};
  return {a * (grid.interpolate(p, c - ex) - grid.interpolate(p, c + ex)),
          a * (grid.interpolate(p, c - ey) - grid.interpolate(p, c + ey)),
          a * (grid.interpolate(p, c - ez) - grid.interpolate(p, c + ez))};
}

void SeepageCoupling::apply(dem::ParticleSystem& ps, double /*time*/, double /*dt*/) {
  const auto t0 = std::chrono::steady_clock::now();
  ps.enable_external_force();
  const CylindricalGrid& grid = flow_.grid();
  const std::vector<double>& p = flow_.pressure();
  const std::size_t n = ps.size();
  std::uint32_t max_id = 0;
  for (std::size_t i = 0; i < n; ++i)
    max_id = std::max(max_id, ps.id[i]);
  if (n > 0 && max_id >= applied_.size())
    applied_.resize(static_cast<std::size_t>(max_id) + 1, dem::Vec3{});
  double sx = 0.0, sy = 0.0, sz = 0.0;
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) reduction(+ : sx, sy, sz)
  for (long li = 0; li < nl; ++li) {
    const std::size_t i = static_cast<std::size_t>(li);
    const std::uint32_t id = ps.id[i];
    SANDBRIDGE_ASSERT(id < applied_.size(), "the seepage record covers every particle id");
    const dem::Vec3 f = ps.is_removed(i)
                            ? dem::Vec3{}
                            : seepage_force(grid, p, ps.position(i), ps.radius[i], method_);
    const dem::Vec3 change = f - applied_[id];
    ps.efx[i] += change.x;
    ps.efy[i] += change.y;
    ps.efz[i] += change.z;
    applied_[id] = f;
    sx += f.x;
    sy += f.y;
    sz += f.z;
  }
  total_ = {sx, sy, sz};
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void SeepageCoupling::save_checkpoint(dem::SectionWriter& out) const {
  std::vector<double> applied;
  applied.reserve(3 * applied_.size());
  for (const dem::Vec3& f : applied_)
    applied.insert(applied.end(), {f.x, f.y, f.z});
  out.write_reals("applied by id", applied);
  out.write_reals("total", {total_.x, total_.y, total_.z});
}

void SeepageCoupling::load_checkpoint(const dem::SectionReader& in) {
  const auto applied = in.read_reals("applied by id");
  if (applied.size() % 3 != 0)
    throw dem::CheckpointError(in.where() + "/applied by id does not hold (x, y, z) triples");
  applied_.resize(applied.size() / 3);
  for (std::size_t k = 0; k < applied_.size(); ++k)
    applied_[k] = {applied[3 * k], applied[3 * k + 1], applied[3 * k + 2]};
  const auto total = in.read_reals("total", 3);
  total_ = {total[0], total[1], total[2]};
}

}  // namespace sandbridge::spf
