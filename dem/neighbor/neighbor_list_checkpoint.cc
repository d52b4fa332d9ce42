// The neighbour list in a checkpoint. Rebuilding the list on restart would give the same
// contacts but not the same run: the rebuild wraps periodic coordinates and resets the
// displacement reference, which moves later rebuilds (and with them the automatic time step and
// the renumbering) to other steps. So the list is saved as it is.

#include <string>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/neighbor/neighbor_list.h"

namespace sandbridge::dem {

void NeighborList::save_checkpoint(SectionWriter& out) const {
  out.write_reals("settings", {skin_fraction_, skin_, origin_.x, origin_.y, origin_.z});
  out.write_integers("counters",
                     {reorder_interval_, block_size_, block_used_, static_cast<long>(n_builds_),
                      static_cast<long>(built_n_), built_ ? 1 : 0, rolling_ ? 1 : 0});
  // Reference positions are single precision; as doubles they convert back exactly.
  out.write_reals("x0", std::vector<double>(x0_.begin(), x0_.end()));
  out.write_reals("y0", std::vector<double>(y0_.begin(), y0_.end()));
  out.write_reals("z0", std::vector<double>(z0_.begin(), z0_.end()));
  std::vector<std::int64_t> ranges, start, partner, shift;
  std::vector<double> shear, rolling;
  for (const NeighborBlock& b : blocks_) {
    for (const Vec3& m : b.rolling)
      rolling.insert(rolling.end(), {m.x, m.y, m.z});
    ranges.insert(ranges.end(), {b.begin, b.end});
    start.insert(start.end(), b.start.begin(), b.start.end());
    partner.insert(partner.end(), b.partner.begin(), b.partner.end());
    shift.insert(shift.end(), b.shift.begin(), b.shift.end());
    for (const Vec3& h : b.shear)
      shear.insert(shear.end(), {h.x, h.y, h.z});
  }
  out.write_integers("block ranges", ranges);
  out.write_integers("block starts", start);
  out.write_integers("partner", partner);
  out.write_integers("shift", shift);
  out.write_reals("shear history", shear);
  out.write_reals("rolling history", rolling);
}

void NeighborList::load_checkpoint(const SectionReader& in) {
  const auto settings = in.read_reals("settings", 5);
  skin_fraction_ = settings[0];
  skin_ = settings[1];
  origin_ = {settings[2], settings[3], settings[4]};
  const auto counters = in.read_integers("counters", 7);
  reorder_interval_ = counters[0];
  block_size_ = static_cast<std::uint32_t>(counters[1]);
  block_used_ = static_cast<std::uint32_t>(counters[2]);
  n_builds_ = static_cast<std::size_t>(counters[3]);
  built_n_ = static_cast<std::size_t>(counters[4]);
  built_ = counters[5] != 0;
  rolling_ = counters[6] != 0;
  const auto x0 = in.read_reals("x0");
  const auto y0 = in.read_reals("y0", x0.size());
  const auto z0 = in.read_reals("z0", x0.size());
  x0_.assign(x0.begin(), x0.end());
  y0_.assign(y0.begin(), y0.end());
  z0_.assign(z0.begin(), z0.end());

  const auto ranges = in.read_integers("block ranges");
  const std::size_t n_blocks = ranges.size() / 2;
  const auto start = in.read_integers("block starts");
  const auto partner = in.read_integers("partner");
  const auto shift = in.read_integers("shift", partner.size());
  const auto shear = in.read_reals("shear history", 3 * partner.size());
  const auto rolling = in.read_reals("rolling history");
  // Either every pair has a rolling history (the list was built with rolling on) or none has.
  const bool have_rolling = !rolling.empty();
  if (have_rolling && rolling.size() != 3 * partner.size())
    throw CheckpointError(in.where() + "/rolling history holds " + std::to_string(rolling.size()) +
                          " values for " + std::to_string(partner.size()) + " pairs");
  std::size_t r = 0;
  blocks_.assign(n_blocks, NeighborBlock{});
  std::size_t s = 0, p = 0;
  for (std::size_t k = 0; k < n_blocks; ++k) {
    NeighborBlock& b = blocks_[k];
    b.begin = static_cast<std::uint32_t>(ranges[2 * k]);
    b.end = static_cast<std::uint32_t>(ranges[2 * k + 1]);
    const std::size_t n_start = b.end - b.begin + 1;
    if (b.end < b.begin || s + n_start > start.size())
      throw CheckpointError(in.where() + ": block " + std::to_string(k) +
                            " does not fit the stored pair starts");
    b.start.assign(start.begin() + static_cast<long>(s),
                   start.begin() + static_cast<long>(s + n_start));
    s += n_start;
    const std::size_t n_pairs = b.start.back();
    if (p + n_pairs > partner.size())
      throw CheckpointError(in.where() + ": block " + std::to_string(k) +
                            " has more pairs than stored");
    b.partner.assign(partner.begin() + static_cast<long>(p),
                     partner.begin() + static_cast<long>(p + n_pairs));
    b.shift.assign(shift.begin() + static_cast<long>(p),
                   shift.begin() + static_cast<long>(p + n_pairs));
    b.shear.resize(n_pairs);
    for (std::size_t m = 0; m < n_pairs; ++m)
      b.shear[m] = {shear[3 * (p + m)], shear[3 * (p + m) + 1], shear[3 * (p + m) + 2]};
    if (have_rolling) {
      b.rolling.resize(n_pairs);
      for (std::size_t m = 0; m < n_pairs; ++m, r += 3)
        b.rolling[m] = {rolling[r], rolling[r + 1], rolling[r + 2]};
    }
    p += n_pairs;
  }
  if (s != start.size() || p != partner.size() || r != rolling.size())
    throw CheckpointError(in.where() + ": stored pairs do not match the blocks");
}

}  // namespace sandbridge::dem
