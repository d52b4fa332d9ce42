#include "bridge/scenes/sdp_rigs/triaxial_undrained.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "dem/contact/contact_law.h"
#include "dem/core/fluid.h"
#include "dem/core/simulation.h"
#include "dem/measure/measurement.h"
#include "dem/packing/radius_expansion.h"
#include "dem/sdp/sample_volume.h"
#include "dem/sdp/water_element.h"
#include "dem/sdp/water_elements.h"

namespace sandbridge::bridge::sdp {

using namespace dem;       // the engine, walls, packings, measurements
using namespace dem::sdp;  // water elements, sample volumes

void TriaxialTestParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("SDP triaxial");
  s.declare_real("sample radius", 1.5e-3, 1e-6, 10.0, "m",
                 "Radius of the cylindrical sample (thesis 5.3.1: 1.5 mm).");
  s.declare_real("sample height", 6.0e-3, 1e-6, 10.0, "m",
                 "Height of the sample between the platens (thesis: 6 mm).");
  s.declare_real("radius min", 0.05e-3, 1e-9, 1.0, "m",
                 "Smallest grain radius of the uniform distribution (Table 5.2: 0.01 mm).");
  s.declare_real("radius max", 0.15e-3, 1e-9, 1.0, "m",
                 "Largest grain radius of the uniform distribution (Table 5.2: 0.15 mm).");
  s.declare_real("density", 2650.0, 1.0, 1e5, "kg/m^3", "Grain density (Table 5.2).");
  s.declare_real("contact modulus", 5.5e7, 1.0, 1e15, "Pa",
                 "Grain contact modulus E_c, kn = 4 R E_c (Eq. 4.31; Table 5.2: 5.5e7 Pa).");
  s.declare_real("shear to normal stiffness ratio", 1.0, 0.0, 10.0, "1",
                 "ks / kn of grains and walls (Table 5.2: 1).");
  s.declare_real("wall stiffness factor", 0.1, 1e-6, 1e6, "1",
                 "Wall normal stiffness over the average grain normal stiffness (Table 5.2: "
                 "0.1).");
  s.declare_bool("gravity", false, "Gravity 9.8 m/s^2 along -z (Table 5.2 lists it).");
  s.declare_real("local damping", 0.7, 0.0, 1.0, "1", "Local non-viscous damping coefficient.");
  s.declare_real("target porosity", 0.36, 0.01, 0.99, "1",
                 "Porosity 1 - sum V_p / V the grains are drawn for and expanded to.");
  s.declare_real("packing friction", 0.0, 0.0, 10.0, "1",
                 "Grain friction during the radius expansion and the consolidation (0 gives the "
                 "densest sample); the test friction, Contact/friction (Table 5.2: 0.3), is set "
                 "afterwards.");
  s.declare_integer("seed", 1, 0, 2147483647, "Seed of the grain sizes and positions.");
  s.declare_integer("expansion stages", 10, 1, 10000, "Growth stages of the radius expansion.");
  s.declare_integer("steps per stage", 500, 1, 100000000, "DEM steps after each growth stage.");
  s.declare_real("vertical stress", 4.0e5, 1.0, 1e10, "Pa",
                 "Vertical consolidation stress sigma_vc (Table 5.3: 400 kPa; Table 5.1: 540 "
                 "kPa).");
  s.declare_real("horizontal stress", 4.0e5, 1.0, 1e10, "Pa",
                 "Radial consolidation stress sigma_hc, kept by the lateral servo during the "
                 "test (Table 5.3: 400 kPa; Table 5.1: 270 kPa).");
  s.declare_selection("drainage", "undrained", {"drained", "undrained"},
                      "drained: dry grains (the calibration test of Table 5.1); undrained: water "
                      "elements on every contact (Table 5.3, Fig. 5.9).");
  s.declare_real("strain increment", 5.0e-4, 1e-9, 0.1, "1",
                 "Axial strain of one increment (thesis 5.3.2.1: 0.05 %).");
  s.declare_integer("steps per increment", 2000, 1, 100000000,
                    "DEM steps over which one increment is applied (thesis: 2000).");
  s.declare_real("max axial strain", 0.12, 1e-9, 0.5, "1",
                 "The test ends at this axial strain (thesis: 12 %).");
  s.declare_selection("pore pressure source", "sample", {"sample", "measurement spheres"},
                      "Pore-volume change the water stiffness follows (Eq. 4.58-4.59): the whole "
                      "sample (walls and grains, Eq. 4.68-4.74), or the mean porosity of the two "
                      "measurement spheres (Fig. 5.8) in the sample volume.");
  s.declare_real("measurement sphere fraction", 0.8, 0.01, 1.0, "1",
                 "Radius of the two measurement spheres over min(R, H/4); they sit on the axis "
                 "at H/4 and 3H/4 and follow the sample (adaptive, as the thesis).");
  s.declare_real("max negative modulus ratio", 0.9, 0.0, 0.99, "1",
                 "Largest |E_w| / E_c when the water modulus is negative (suction): the contact "
                 "then stays stiffer than zero.");
  s.declare_integer("threads", 1, 1, 1024, "OpenMP threads of the DEM.");
  s.leave_subsection();
  // The test friction and the equilibrium controls have one home each, shared with the other
  // scenes.
  ContactParameters::declare_rig_subset(s);
  FluidParameters::declare_parameters(s);
  EquilibriumParameters::declare_parameters(s);
}

void TriaxialTestParameters::parse_parameters(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection("SDP triaxial");
  sample_radius = v.get_real("sample radius");
  sample_height = v.get_real("sample height");
  radius_min = v.get_real("radius min");
  radius_max = v.get_real("radius max");
  density = v.get_real("density");
  contact_modulus = v.get_real("contact modulus");
  shear_normal_ratio = v.get_real("shear to normal stiffness ratio");
  wall_stiffness_factor = v.get_real("wall stiffness factor");
  gravity = v.get_bool("gravity");
  local_damping = v.get_real("local damping");
  target_porosity = v.get_real("target porosity");
  packing_friction = v.get_real("packing friction");
  seed = static_cast<std::uint64_t>(v.get_integer("seed"));
  expansion_stages = static_cast<int>(v.get_integer("expansion stages"));
  steps_per_stage = v.get_integer("steps per stage");
  vertical_stress = v.get_real("vertical stress");
  horizontal_stress = v.get_real("horizontal stress");
  friction = ContactParameters::parse_friction(given);
  vector_pair_loop = ContactParameters::parse_pair_loop(given);
  equilibrium.parse_parameters(given);
  drainage =
      v.get_text("drainage") == "drained" ? TriaxialDrainage::drained : TriaxialDrainage::undrained;
  strain_increment = v.get_real("strain increment");
  steps_per_increment = v.get_integer("steps per increment");
  max_axial_strain = v.get_real("max axial strain");
  FluidParameters fluid;
  fluid.parse_parameters(given);
  water_compressibility = fluid.compressibility;  // thesis 5.3.2.2: 3.0e-7, the lab's pore pressure
  pore_pressure_source = v.get_text("pore pressure source") == "measurement spheres"
                             ? PorePressureSource::measurement_spheres
                             : PorePressureSource::sample;
  measurement_sphere_fraction = v.get_real("measurement sphere fraction");
  max_negative_modulus_ratio = v.get_real("max negative modulus ratio");
  threads = static_cast<int>(v.get_integer("threads"));
  if (!(radius_max >= radius_min))
    throw InputError(v.full_path("radius max"), format_number(radius_max),
                     "at least radius min " + format_number(radius_min) + " m");
  if (!(2.0 * radius_max < sample_radius && 2.0 * radius_max < sample_height))
    throw InputError(v.full_path("radius max"), format_number(radius_max),
                     "below half the smaller of the sample radius and height (" +
                         format_number(0.5 * std::min(sample_radius, sample_height)) + " m)");
  if (!(max_axial_strain >= strain_increment))
    throw InputError(v.full_path("max axial strain"), format_number(max_axial_strain),
                     "at least one strain increment " + format_number(strain_increment));
  v.leave_subsection();
}

namespace {

/// Normal stiffness the water elements add: the magnitude of WaterElements (Eq. 4.27, 4.34) with
/// a sign. A negative sign is a water element that pulls on the overlap increment (negative pore
/// pressure). The stiffness reported to the engine stays the magnitude: the time step and the
/// servo gains are then those of the stiffer contact, on the safe side.
class SignedWaterElements final : public ContactNormalExtension {
 public:
  explicit SignedWaterElements(const WaterElements& water) : water_(water) {}
  double sign = 1.0;
  double pair_force(std::size_t i, std::size_t j, const Vec3& shift,
                    double overlap) const override {
    return sign * water_.pair_force(i, j, shift, overlap);
  }
  double pair_stiffness(std::size_t i, std::size_t j) const override {
    return water_.pair_stiffness(i, j);
  }
  double wall_force(std::size_t wall, std::size_t i, double overlap) const override {
    return sign * water_.wall_force(wall, i, overlap);
  }
  double wall_stiffness(std::size_t wall, std::size_t i) const override {
    return water_.wall_stiffness(wall, i);
  }
  // A negative spring stores negative energy, -F^2 / (2 k).
  double pair_energy(std::size_t i, std::size_t j, const Vec3& shift,
                     double overlap) const override {
    return sign * water_.pair_energy(i, j, shift, overlap);
  }
  double wall_energy(std::size_t wall, std::size_t i, double overlap) const override {
    return sign * water_.wall_energy(wall, i, overlap);
  }

 private:
  const WaterElements& water_;
};

double sample_height(const Simulation& sim, const VesselWalls& w) {
  return sim.walls()[w.top].point.z - sim.walls()[w.bottom].point.z;
}

/// Porosity of the two measurement spheres on the axis at H/4 and 3H/4 (Fig. 5.8), their radius
/// following the sample (adaptive measurement spheres).
std::pair<double, double> sphere_porosities(const Simulation& sim, const VesselWalls& w,
                                            double fraction) {
  const double z0 = sim.walls()[w.bottom].point.z, h = sample_height(sim, w);
  const double r = fraction * std::min(sim.walls()[w.outer].radius, 0.25 * h);
  const Measurement lower = measure(sim, {{0, 0, z0 + 0.25 * h}, r});
  const Measurement upper = measure(sim, {{0, 0, z0 + 0.75 * h}, r});
  return {upper.porosity, lower.porosity};
}

/// Moves the top platen down to the height h_target over `steps` DEM steps (the base stays, the
/// lateral wall under its servo); the speed is set again every chunk from the distance left, so
/// that the increment is exact while the automatic time step changes.
void apply_increment(Simulation& sim, const VesselWalls& w, double h_target, long steps) {
  Wall& top = sim.walls()[w.top];
  long left = steps;
  while (left > 0) {
    const long chunk = std::min<long>(100, left);
    update_vessel_wall_areas(sim, w);  // the lateral wall's height follows the platen
    const double distance = sample_height(sim, w) - h_target;
    top.velocity = {0, 0, -distance / (static_cast<double>(left) * sim.time_step())};
    sim.step(chunk);
    left -= chunk;
  }
  top.velocity = {0, 0, 0};
  update_vessel_wall_areas(sim, w);
}

struct Reference {
  double height = 0.0;
  SampleVolumes volumes;
  double sphere_porosity = 0.0;  // mean of the two
};

Reference take_reference(const Simulation& sim, const VesselWalls& w, double fraction) {
  Reference r;
  r.height = sample_height(sim, w);
  r.volumes = vessel_sample_volumes(sim, w);
  const auto [upper, lower] = sphere_porosities(sim, w, fraction);
  r.sphere_porosity = 0.5 * (upper + lower);
  return r;
}

/// The record of the current state; the water part when `water` is given.
TriaxialRecord measure_record(const Simulation& sim, const VesselWalls& w,
                              const TriaxialTestParameters& q, const Reference& ref,
                              const WaterElements* water, double sign) {
  TriaxialRecord rec;
  const Wall& bottom = sim.walls()[w.bottom];
  const Wall& top = sim.walls()[w.top];
  const Wall& lateral = sim.walls()[w.outer];
  const SampleVolumes now = vessel_sample_volumes(sim, w);
  rec.axial_strain = (ref.height - sample_height(sim, w)) / ref.height;
  rec.volumetric_strain = (ref.volumes.total - now.total) / ref.volumes.total;
  rec.axial_stress = 0.5 * (bottom.stress() + top.stress());
  rec.radial_stress = lateral.stress();
  rec.deviator_walls = rec.axial_stress - rec.radial_stress;
  rec.sample_porosity = now.porosity();
  const auto [upper, lower] = sphere_porosities(sim, w, q.measurement_sphere_fraction);
  rec.sphere_porosity_upper = upper;
  rec.sphere_porosity_lower = lower;
  rec.unbalanced_force_ratio = sim.unbalanced_force_ratio();
  const VoidChangePressure u =
      pore_pressure_from_volumes(ref.volumes, now, q.water_compressibility);
  rec.void_pressure_sample = u.linear;
  rec.void_pressure_exact = u.exact;
  if (q.pore_pressure_source == PorePressureSource::sample) {
    rec.void_pressure = u.linear;
  } else {
    // Eq. 4.59 with the sample volume as control volume and the spheres' porosity.
    const double n1 = 0.5 * (upper + lower);
    rec.void_pressure = pore_pressure_from_void_change(
        void_volume_reduction(ref.volumes.total, ref.sphere_porosity, now.total, n1),
        q.water_compressibility, ref.sphere_porosity, ref.volumes.total);
  }
  const double p_total = (rec.axial_stress + 2.0 * rec.radial_stress) / 3.0;
  if (!water) {
    rec.void_pressure = rec.void_pressure_sample = rec.void_pressure_exact = 0.0;
    rec.deviator_effective = rec.deviator_walls;
    rec.mean_effective = rec.mean_effective_walls = p_total;
    return rec;
  }
  ParticleStresses stresses = measure_particle_stresses(sim, *water, now.porosity());
  for (auto& s : stresses.water)
    for (double& c : s)
      c *= sign;
  const SampleStresses avg = average_stresses(stresses);
  rec.pore_pressure = avg.pore_pressure;                // Eq. 5.5
  const auto& e = avg.effective_stress;                 // Eq. 5.6
  rec.deviator_effective = e[2] - 0.5 * (e[0] + e[1]);  // Eq. 5.8-5.9
  rec.mean_effective = (e[0] + e[1] + e[2]) / 3.0;
  rec.mean_effective_walls = p_total - rec.pore_pressure;
  rec.virtual_modulus = sign * water->virtual_modulus();
  return rec;
}

double average_grain_stiffness(const TriaxialTestParameters& q) {
  return 4.0 * 0.5 * (q.radius_min + q.radius_max) * q.contact_modulus;  // Eq. 4.31
}

}  // namespace

namespace {

// The record's fields in a fixed order, for the checkpoint.
constexpr std::size_t kRecordFields = 17;

std::array<double, kRecordFields> record_values(const TriaxialRecord& r) {
  return {r.axial_strain,       r.volumetric_strain,     r.axial_stress,
          r.radial_stress,      r.deviator_walls,        r.pore_pressure,
          r.void_pressure,      r.void_pressure_sample,  r.void_pressure_exact,
          r.deviator_effective, r.mean_effective,        r.mean_effective_walls,
          r.sample_porosity,    r.sphere_porosity_upper, r.sphere_porosity_lower,
          r.virtual_modulus,    r.unbalanced_force_ratio};
}

TriaxialRecord record_of(const double* v) {
  TriaxialRecord r;
  r.axial_strain = v[0];
  r.volumetric_strain = v[1];
  r.axial_stress = v[2];
  r.radial_stress = v[3];
  r.deviator_walls = v[4];
  r.pore_pressure = v[5];
  r.void_pressure = v[6];
  r.void_pressure_sample = v[7];
  r.void_pressure_exact = v[8];
  r.deviator_effective = v[9];
  r.mean_effective = v[10];
  r.mean_effective_walls = v[11];
  r.sample_porosity = v[12];
  r.sphere_porosity_upper = v[13];
  r.sphere_porosity_lower = v[14];
  r.virtual_modulus = v[15];
  r.unbalanced_force_ratio = v[16];
  return r;
}

const char* drainage_name(TriaxialDrainage d) {
  return d == TriaxialDrainage::drained ? "drained" : "undrained";
}

}  // namespace

// Where the test stands. The phases: fresh (nothing done), prepared (consolidated, loading set
// up, no record yet), loading (the records up to increment next - 1; undrained, the calibration
// done and the water elements on).
struct TriaxialTest::State {
  enum class Phase : std::int64_t { fresh = 0, prepared = 1, loading = 2 };

  explicit State(const TriaxialTestParameters& parameters) : q(parameters) {}

  TriaxialTestParameters q;
  Simulation sim;
  // After sim: destroyed before it. The engine's extension is signed_water once undrained.
  std::unique_ptr<WaterElements> water;
  std::unique_ptr<SignedWaterElements> signed_water;
  Phase phase = Phase::fresh;
  VesselWalls w;
  Reference ref;
  TriaxialResult result;
  int n_increments = 0;
  int next = 0;            ///< the increment to apply next (1 .. n_increments)
  long loading_steps = 0;  ///< DEM steps since the consolidated state, the trial included
  std::function<void(double)> progress;

  double height_after(int k) const { return ref.height * (1.0 - k * q.strain_increment); }

  void finish_record(const TriaxialRecord& rec, int k) {
    result.records.push_back(rec);
    if (k > 0)
      result.max_lateral_stress_error =
          std::max(result.max_lateral_stress_error,
                   std::abs(rec.radial_stress - q.horizontal_stress) / q.horizontal_stress);
    result.max_abs_volumetric_strain =
        std::max(result.max_abs_volumetric_strain, std::abs(rec.volumetric_strain));
    if (progress)
      progress(static_cast<double>(k) / n_increments);
  }

  void increment(int k) {
    apply_increment(sim, w, height_after(k), q.steps_per_increment);
    loading_steps += q.steps_per_increment;
  }

  void prepare();
  void calibrate_undrained();
  void drained_increment(int k);
  void undrained_increment(int k);
  void update_water_stiffness(const TriaxialRecord& rec);
};

void TriaxialTest::State::prepare() {
  // Preparation: radius expansion, then servo consolidation to (sigma_h, sigma_v).
  RadiusExpansionParameters packing;
  packing.vessel.shape = VesselShape::cylinder;
  packing.vessel.outer_radius = q.sample_radius;
  packing.vessel.height = q.sample_height;
  packing.sizes = SizeDistribution::uniform(q.radius_min, q.radius_max);
  packing.density = q.density;
  packing.target_porosity = q.target_porosity;
  packing.seed = q.seed;
  packing.expansion_stages = q.expansion_stages;
  packing.steps_per_stage = q.steps_per_stage;
  packing.friction = q.packing_friction;
  packing.wall_stiffness = q.wall_stiffness_factor * average_grain_stiffness(q);
  packing.force_tolerance = q.equilibrium.unbalanced_force_tolerance;
  packing.max_equilibrium_steps = q.equilibrium.max_steps;
  const PackingResult packed = pack_by_radius_expansion(sim, packing);
  w = packed.walls;
  for (std::size_t k : {w.bottom, w.top, w.outer}) {
    sim.walls()[k].shear_normal_ratio = q.shear_normal_ratio;
    sim.walls()[k].servo_max_velocity = q.equilibrium.servo_max_velocity;
  }
  result.n_particles = packed.n_particles;
  result.packed_porosity = packed.porosity;
  result.wall_stiffness = packing.wall_stiffness;
  // Isotropic to sigma_h with the packing friction (dense); then, with the test friction, to
  // sigma_v on the platens: grains without friction cannot hold the deviator of an anisotropic
  // consolidation (Table 5.1: 540/270 kPa) and would flow.
  sim.set_friction(q.packing_friction);
  const CylinderConsolidationResult isotropic = consolidate_cylinder(
      sim, w, q.horizontal_stress, q.horizontal_stress, q.equilibrium.stress_tolerance,
      q.equilibrium.unbalanced_force_tolerance, q.equilibrium.max_steps);
  sim.set_friction(q.friction);
  result.consolidation_converged = isotropic.converged;
  result.consolidation_steps = isotropic.steps;
  if (q.vertical_stress != q.horizontal_stress) {
    const CylinderConsolidationResult anisotropic = consolidate_cylinder(
        sim, w, q.horizontal_stress, q.vertical_stress, q.equilibrium.stress_tolerance,
        q.equilibrium.unbalanced_force_tolerance, q.equilibrium.max_steps);
    result.consolidation_converged = result.consolidation_converged && anisotropic.converged;
    result.consolidation_steps += anisotropic.steps;
  }
  // Loading: the platens leave the servo (the base stays, the top is driven); the lateral wall
  // keeps sigma_h.
  for (std::size_t k : {w.bottom, w.top}) {
    sim.walls()[k].servo = false;
    sim.walls()[k].velocity = {0, 0, 0};
  }
  sim.walls()[w.outer].servo = true;
  sim.walls()[w.outer].target_stress = q.horizontal_stress;
  result.time_step_solid = sim.time_step();
  ref = take_reference(sim, w, q.measurement_sphere_fraction);
  result.consolidated_porosity = ref.volumes.porosity();
  phase = Phase::prepared;
}

// Undrained, Fig. 5.9. Stages 1-4: the first increment with the solid only gives the pore
// pressure of its pore-volume change and the water stiffness that carries it (Eq. 4.30).
// Stages 5-9 begin: back to the consolidated sample, solid and water on, the first record.
void TriaxialTest::State::calibrate_undrained() {
  water = std::make_unique<WaterElements>(sim);
  water->begin_undrained(0.0);  // reference: the consolidated sample
  signed_water = std::make_unique<SignedWaterElements>(*water);
  sim.set_contact_extension(signed_water.get());
  const Simulation consolidated = sim;
  increment(1);
  const TriaxialRecord trial = measure_record(sim, w, q, ref, water.get(), 1.0);
  result.calibration_pressure = trial.void_pressure;
  result.calibrated_modulus = calibrate_virtual_modulus(
      *water, trial.void_pressure, trial.sample_porosity, {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0});
  sim = consolidated;
  water->begin_undrained(result.calibrated_modulus);
  result.time_step_water = sim.time_step();
  finish_record(measure_record(sim, w, q, ref, water.get(), 1.0), 0);
}

void TriaxialTest::State::drained_increment(int k) {
  increment(k);
  finish_record(measure_record(sim, w, q, ref, nullptr, 1.0), k);
}

void TriaxialTest::State::undrained_increment(int k) {
  increment(k);
  result.time_step_water = std::min(result.time_step_water, sim.time_step());
  const TriaxialRecord rec = measure_record(sim, w, q, ref, water.get(), signed_water->sign);
  finish_record(rec, k);
  if (k < n_increments)
    update_water_stiffness(rec);
}

// Eq. 4.53-4.57: K_w^{n+1} = K_w^n + dK_w with dK_w = 3 V dU' / sum, dU' the pore pressure of
// the pore-volume change less the one the water elements carry: together, the modulus whose
// water elements carry the pore-volume pressure on the current contacts.
void TriaxialTest::State::update_water_stiffness(const TriaxialRecord& rec) {
  const double most_negative = -q.max_negative_modulus_ratio * q.contact_modulus;
  const double previous = water->virtual_modulus();
  double modulus = 0.0;
  if (rec.void_pressure != 0.0) {
    try {
      modulus = calibrate_virtual_modulus(*water, std::abs(rec.void_pressure), rec.sample_porosity,
                                          {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0});
    } catch (const InputError&) {
      // The overlap increments since consolidation do not sum positive: no water stiffness
      // carries the pressure; keep the last one.
      ++result.skipped_updates;
      water->set_virtual_modulus(previous);
      return;
    }
  }
  double signed_modulus = rec.void_pressure < 0.0 ? -modulus : modulus;
  if (signed_modulus < most_negative) {
    signed_modulus = most_negative;
    ++result.clamped_updates;
  }
  {
    const ExtensionEnergyChange work(sim);
    signed_water->sign = signed_modulus < 0.0 ? -1.0 : 1.0;
  }
  water->set_virtual_modulus(std::abs(signed_modulus));
}

TriaxialTest::TriaxialTest(const TriaxialTestParameters& q) : s_(std::make_unique<State>(q)) {
  Simulation& sim = s_->sim;
  sim.set_batched_contacts(q.vector_pair_loop);
  sim.contact().law = ContactLaw::linear;
  sim.contact().law_name = "linear";
  sim.contact().contact_modulus = q.contact_modulus;
  sim.contact().shear_normal_ratio = q.shear_normal_ratio;
  sim.set_friction(q.friction);
  sim.integration().local_damping = q.local_damping;
  if (q.gravity)
    sim.integration().gravity = {0.0, 0.0, -9.8};
  sim.set_threads(q.threads);
  s_->n_increments = static_cast<int>(std::floor(q.max_axial_strain / q.strain_increment + 1e-9));
}

TriaxialTest::~TriaxialTest() = default;

void TriaxialTest::prepare() {
  if (s_->phase != State::Phase::fresh)
    throw std::logic_error("TriaxialTest::prepare: the sample is prepared already");
  s_->prepare();
}

void TriaxialTest::run_loading(const std::function<void(double)>& progress,
                               const std::function<void()>& after_increment) {
  State& s = *s_;
  if (s.phase == State::Phase::fresh)
    throw std::logic_error("TriaxialTest::run_loading: prepare() first");
  s.progress = progress;
  const bool drained = s.q.drainage == TriaxialDrainage::drained;
  if (s.phase == State::Phase::prepared) {
    if (drained)
      s.finish_record(measure_record(s.sim, s.w, s.q, s.ref, nullptr, 1.0), 0);
    else
      s.calibrate_undrained();
    s.phase = State::Phase::loading;
    s.next = 1;
    if (after_increment)
      after_increment();
  }
  while (s.next <= s.n_increments) {
    if (drained)
      s.drained_increment(s.next);
    else
      s.undrained_increment(s.next);
    ++s.next;
    if (after_increment)
      after_increment();
  }
  s.progress = {};
}

bool TriaxialTest::finished() const {
  return s_->phase == State::Phase::loading && s_->next > s_->n_increments;
}

long TriaxialTest::loading_steps() const {
  return s_->loading_steps;
}

int TriaxialTest::increments() const {
  return s_->n_increments;
}

const TriaxialResult& TriaxialTest::result() const {
  return s_->result;
}

Simulation& TriaxialTest::simulation() {
  return s_->sim;
}

const Simulation& TriaxialTest::simulation() const {
  return s_->sim;
}

void TriaxialTest::save_checkpoint(SectionWriter& out) const {
  const State& s = *s_;
  if (s.phase == State::Phase::fresh)
    throw std::logic_error("TriaxialTest: nothing to checkpoint before prepare()");
  const TriaxialResult& r = s.result;
  out.write_text("drainage", drainage_name(s.q.drainage));
  out.write_integers("phase",
                     {static_cast<std::int64_t>(s.phase), s.n_increments, s.next, s.loading_steps});
  out.write_integers("walls",
                     {static_cast<std::int64_t>(s.w.shape), static_cast<std::int64_t>(s.w.first),
                      static_cast<std::int64_t>(s.w.bottom), static_cast<std::int64_t>(s.w.top),
                      static_cast<std::int64_t>(s.w.outer), static_cast<std::int64_t>(s.w.inner)});
  out.write_reals("reference",
                  {s.ref.height, s.ref.volumes.total, s.ref.volumes.solid, s.ref.sphere_porosity});
  out.write_integers("counters",
                     {static_cast<std::int64_t>(r.n_particles), r.consolidation_converged ? 1 : 0,
                      r.consolidation_steps, r.clamped_updates, r.skipped_updates});
  out.write_reals("values",
                  {r.packed_porosity, r.consolidated_porosity, r.wall_stiffness, r.time_step_solid,
                   r.time_step_water, r.calibration_pressure, r.calibrated_modulus,
                   r.max_lateral_stress_error, r.max_abs_volumetric_strain});
  std::vector<double> records;
  records.reserve(kRecordFields * r.records.size());
  for (const TriaxialRecord& rec : r.records) {
    const auto v = record_values(rec);
    records.insert(records.end(), v.begin(), v.end());
  }
  out.write_reals("records", records);
  out.write_real("water sign", s.signed_water ? s.signed_water->sign : 1.0);
  out.write_integer("water elements on", s.water ? 1 : 0);
  if (s.water)
    s.water->save_checkpoint(*out.subsection(s.water->checkpoint_section()));
}

void TriaxialTest::load_checkpoint(const SectionReader& in) {
  State& s = *s_;
  const std::string drainage = in.read_text("drainage");
  if (drainage != drainage_name(s.q.drainage))
    throw CheckpointError(in.where() + ": the checkpoint's test is " + drainage + ", this case's " +
                          drainage_name(s.q.drainage) + " (SDP triaxial/drainage)");
  const auto phase = in.read_integers("phase", 4);
  if (phase[1] != s.n_increments)
    throw CheckpointError(in.where() + ": the checkpoint's test has " + std::to_string(phase[1]) +
                          " increments, this case's " + std::to_string(s.n_increments) +
                          " (SDP triaxial/max axial strain over strain increment)");
  if (phase[0] != static_cast<std::int64_t>(State::Phase::prepared) &&
      phase[0] != static_cast<std::int64_t>(State::Phase::loading))
    throw CheckpointError(in.where() + "/phase " + std::to_string(phase[0]) +
                          " is neither prepared (1) nor loading (2)");
  const auto walls = in.read_integers("walls", 6);
  const auto ref = in.read_reals("reference", 4);
  const auto counters = in.read_integers("counters", 5);
  const auto values = in.read_reals("values", 9);
  const auto records = in.read_reals("records");
  if (records.size() % kRecordFields != 0)
    throw CheckpointError(in.where() + "/records does not hold rows of " +
                          std::to_string(kRecordFields) + " values");
  const bool water_on = in.read_integer("water elements on") != 0;

  s.sim.set_contact_extension(nullptr);
  s.signed_water.reset();
  s.water.reset();
  s.phase = static_cast<State::Phase>(phase[0]);
  s.next = static_cast<int>(phase[2]);
  s.loading_steps = phase[3];
  s.w.shape = static_cast<VesselShape>(walls[0]);
  s.w.first = static_cast<std::size_t>(walls[1]);
  s.w.bottom = static_cast<std::size_t>(walls[2]);
  s.w.top = static_cast<std::size_t>(walls[3]);
  s.w.outer = static_cast<std::size_t>(walls[4]);
  s.w.inner = static_cast<std::size_t>(walls[5]);
  s.ref.height = ref[0];
  s.ref.volumes.total = ref[1];
  s.ref.volumes.solid = ref[2];
  s.ref.sphere_porosity = ref[3];
  TriaxialResult& r = s.result;
  r = TriaxialResult{};
  r.n_particles = static_cast<std::size_t>(counters[0]);
  r.consolidation_converged = counters[1] != 0;
  r.consolidation_steps = counters[2];
  r.clamped_updates = counters[3];
  r.skipped_updates = counters[4];
  r.packed_porosity = values[0];
  r.consolidated_porosity = values[1];
  r.wall_stiffness = values[2];
  r.time_step_solid = values[3];
  r.time_step_water = values[4];
  r.calibration_pressure = values[5];
  r.calibrated_modulus = values[6];
  r.max_lateral_stress_error = values[7];
  r.max_abs_volumetric_strain = values[8];
  for (std::size_t k = 0; k < records.size(); k += kRecordFields)
    r.records.push_back(record_of(&records[k]));
  if (water_on) {
    // The engine's extension: the signed water elements, as in the uninterrupted run.
    s.water = std::make_unique<WaterElements>(s.sim);
    s.water->load_checkpoint(*in.subsection(s.water->checkpoint_section()));
    s.signed_water = std::make_unique<SignedWaterElements>(*s.water);
    s.signed_water->sign = in.read_real("water sign");
    s.sim.set_contact_extension(s.signed_water.get());
  }
}

TriaxialResult run_triaxial_test(const TriaxialTestParameters& q,
                                 const std::function<void(double)>& progress) {
  TriaxialTest test(q);
  test.prepare();
  test.run_loading(progress, {});
  return test.result();
}

}  // namespace sandbridge::bridge::sdp
