#pragma once
// Sand production: grains that enter the wellbore or leave through a production face are taken
// out of the model and counted (thesis sections 3.4.3-3.4.5: cumulative sand against time, and
// the clusters that leave together).
//
// A grain is produced when its centre lies inside the well (closer than the well radius to the
// vertical well axis) or beyond one of the production faces. Grains produced at the same check
// that are joined by intact parallel bonds form one cluster; a bond between a produced grain and
// one that stays is cut with the grain (it is not a failure and does not enter the break record).

#include <cstdint>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/parameters.h"
#include "dem/core/simulation.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem {

/// A half-space out of which grains are produced: points p with (p - point) . normal > 0.
struct ProductionFace {
  Vec3 point;
  Vec3 outward_normal;  ///< unit
};

struct ProductionParameters {
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);
  /// Throws InputError for a negative well radius, a zero face normal or a check interval < 1.
  void check() const;

  double well_radius = 0.0;  ///< m; 0: no wellbore
  double well_x = 0.0;       ///< well axis position (m); the axis is vertical (z)
  double well_y = 0.0;
  std::vector<ProductionFace> faces;
  long check_interval = 100;  ///< DEM steps between two checks
};

/// Reads faces from "px py pz nx ny nz; px py pz nx ny nz; ..." (normals need not be unit);
/// throws InputError naming `parameter` on a malformed list.
std::vector<ProductionFace> parse_production_faces(const std::string& text,
                                                   const std::string& parameter);

struct ProducedGrain {
  double time = 0.0;  ///< s
  std::uint32_t id = 0;
  double mass = 0.0;    ///< kg
  double radius = 0.0;  ///< m
  Vec3 position;
  std::uint32_t cluster = 0;  ///< index into SandProduction::clusters()
};

struct ProducedCluster {
  double time = 0.0;
  std::uint32_t grains = 0;
  double mass = 0.0;
};

/// What one check removed.
struct ProductionEvent {
  std::size_t grains = 0;
  double mass = 0.0;
  std::size_t clusters = 0;
  std::size_t bonds_cut = 0;  ///< bonds to grains that stay
};

/// Cumulative production after a check.
struct ProductionSample {
  double time = 0.0;
  double cumulative_mass = 0.0;  ///< kg
  std::size_t cumulative_grains = 0;
};

class SandProduction : public Checkpointable {
 public:
  explicit SandProduction(const ProductionParameters& parameters);

  bool is_produced(const Vec3& centre) const;
  /// Removes every grain that is produced now and records it; call between DEM steps.
  ProductionEvent remove_produced(Simulation& sim);
  /// Runs n DEM steps, checking for produced grains every check_interval steps and at the end.
  ProductionEvent step(Simulation& sim, long n);

  double cumulative_mass() const { return cumulative_mass_; }
  std::size_t cumulative_grains() const { return grains_.size(); }
  /// Mean production rate (kg/s) over [t0, now]: produced mass since t0 over the time elapsed.
  double rate_since(double t0, double now) const;

  const std::vector<ProducedGrain>& grains() const { return grains_; }
  const std::vector<ProducedCluster>& clusters() const { return clusters_; }
  /// One sample per check that produced something, and one at the first check.
  const std::vector<ProductionSample>& history() const { return history_; }
  const ProductionParameters& parameters() const { return p_; }

  /// Section "sand_production": the cumulative mass and every produced grain, cluster and
  /// history sample, so that a restored run reports the whole production record.
  std::string checkpoint_section() const override { return "sand_production"; }
  void save_checkpoint(SectionWriter& out) const override;
  void load_checkpoint(const SectionReader& in) override;

 private:
  ProductionParameters p_;
  double cumulative_mass_ = 0.0;
  std::vector<ProducedGrain> grains_;
  std::vector<ProducedCluster> clusters_;
  std::vector<ProductionSample> history_;
};

}  // namespace sandbridge::dem
