#pragma once
// Seepage forces on the particles from the nodal pressures of the flow grid (thesis section 3.2.2,
// Eq. 3.14-3.18). For a sphere of radius R the pressure integrated over its surface, with P
// linear over the sphere, gives along each axis e
//
//   F_e = (2/3) pi R^2 [P(c - R e) - P(c + R e)]                                    (Eq. 3.18)
//
// with P taken from the shape functions of the grid (Eq. 3.11-3.13) at the two poles. For a
// linear field this is -V grad P with V = 4/3 pi R^3. Two ways to evaluate it:
// - gradient (default): -V grad P of the shape functions at the centre, one block look-up per
//   particle (about six times cheaper);
// - poles: the six surface pressures of Eq. 3.18 as written.
// They agree exactly in a field linear in (r, theta, z) and to O(R^2) second derivatives
// otherwise.

#include <cstdint>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/simulation.h"
#include "dem/core/vec3.h"
#include "dem/spf/cylindrical_grid.h"
#include "dem/spf/darcy_flow.h"

namespace sandbridge::spf {

enum class SeepageMethod { gradient, poles };

/// Eq. 3.18 along x, y and z for one sphere (N).
dem::Vec3 seepage_force(const CylindricalGrid& grid, const std::vector<double>& nodal_pressure,
                        const dem::Vec3& centre, double radius,
                        SeepageMethod method = SeepageMethod::gradient);

/// Applies the seepage force of the current flow pressure to every particle that is not removed,
/// through the external-force arrays. It keeps its own contribution per particle id and replaces
/// it at each call, so other couplings writing the same arrays are left intact.
class SeepageCoupling : public dem::ForceCoupling, public dem::Checkpointable {
 public:
  explicit SeepageCoupling(const DarcyFlow& flow, SeepageMethod method = SeepageMethod::gradient)
      : flow_(flow), method_(method) {}
  void apply(dem::ParticleSystem& particles, double time, double dt) override;

  /// Sum of the seepage forces applied at the last call (N).
  dem::Vec3 total_force() const { return total_; }
  /// Wall-clock time spent in apply() so far (s), for the timing split of a coupled step.
  double seconds() const { return seconds_; }

  /// Section "seepage": the force applied to each particle id at the last call, which the next
  /// call takes back out of the external-force arrays (saved with the particles), and its sum.
  std::string checkpoint_section() const override { return "seepage"; }
  void save_checkpoint(dem::SectionWriter& out) const override;
  void load_checkpoint(const dem::SectionReader& in) override;

 private:
  const DarcyFlow& flow_;
  SeepageMethod method_;
  std::vector<dem::Vec3> applied_;  // by particle id
  dem::Vec3 total_{};
  double seconds_ = 0.0;
};

}  // namespace sandbridge::spf
