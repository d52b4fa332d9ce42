// Checkpoint sections of the DEM engine: particles, bonds, walls and the Simulation itself. Every
// value that the next step reads is saved exactly (doubles as doubles), so that a restored run
// repeats the original one bit for bit on the same thread count. Values added to a section later
// are read only where present, with the defaults that reproduce the older program, so that older
// checkpoints stay loadable (the file format version, dem/io/checkpoint_file.h, is raised only
// when an older checkpoint could no longer be read right).

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dem/contact/kernels.h"
#include "dem/core/checkpointable.h"
#include "dem/core/particles.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {

namespace {

template <class Array>
std::vector<double> to_reals(const Array& a) {
  return std::vector<double>(a.begin(), a.end());
}

template <class Array>
std::vector<std::int64_t> to_integers(const Array& a) {
  return std::vector<std::int64_t>(a.begin(), a.end());
}

/// The particles' real-valued arrays by the names they have in the checkpoint, in the order they
/// are written; save and load both walk this one table.
const std::pair<const char*, ParticleArray<double> ParticleSystem::*> real_arrays[] = {
    {"x", &ParticleSystem::x},
    {"y", &ParticleSystem::y},
    {"z", &ParticleSystem::z},
    {"vx", &ParticleSystem::vx},
    {"vy", &ParticleSystem::vy},
    {"vz", &ParticleSystem::vz},
    {"wx", &ParticleSystem::wx},
    {"wy", &ParticleSystem::wy},
    {"wz", &ParticleSystem::wz},
    {"fx", &ParticleSystem::fx},
    {"fy", &ParticleSystem::fy},
    {"fz", &ParticleSystem::fz},
    {"tx", &ParticleSystem::tx},
    {"ty", &ParticleSystem::ty},
    {"tz", &ParticleSystem::tz},
    {"efx", &ParticleSystem::efx},
    {"efy", &ParticleSystem::efy},
    {"efz", &ParticleSystem::efz},
    {"radius", &ParticleSystem::radius},
    {"mass", &ParticleSystem::mass},
    {"inverse mass", &ParticleSystem::inv_mass},
    {"inverse inertia", &ParticleSystem::inv_inertia},
    {"stiffness", &ParticleSystem::stiffness}};

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& e : v)
    out.insert(out.end(), {e.x, e.y, e.z});
  return out;
}

std::vector<Vec3> unflatten(const std::vector<double>& v) {
  std::vector<Vec3> out(v.size() / 3);
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = {v[3 * k], v[3 * k + 1], v[3 * k + 2]};
  return out;
}

Vec3 read_vec3(const SectionReader& in, const std::string& name) {
  const auto v = in.read_reals(name, 3);
  return {v[0], v[1], v[2]};
}

void write_vec3(SectionWriter& out, const std::string& name, const Vec3& v) {
  out.write_reals(name, {v.x, v.y, v.z});
}

void write_wall(SectionWriter& out, const Wall& w) {
  out.write_integer("shape", static_cast<std::int64_t>(w.shape));
  out.write_text("name", w.name);
  write_vec3(out, "point", w.point);
  write_vec3(out, "direction", w.direction);
  write_vec3(out, "velocity", w.velocity);
  write_vec3(out, "force", w.force);
  out.write_reals("geometry", {w.radius, w.height, w.area});
  out.write_reals(
      "contact", {w.stiffness, w.shear_normal_ratio, w.friction, w.young_modulus, w.poisson_ratio});
  out.write_integer("servo", w.servo ? 1 : 0);
  out.write_reals("motion",
                  {w.radial_velocity, w.target_stress, w.servo_gain_factor, w.servo_max_velocity});
  out.write_reals("last step", {w.normal_force, w.stiffness_sum});
  out.write_integer("contacts", w.n_contacts);
}

Wall read_wall(const SectionReader& in) {
  Wall w;
  const std::int64_t shape = in.read_integer("shape");
  if (shape < 0 || shape > static_cast<std::int64_t>(WallShape::cylinder_outside))
    throw CheckpointError(in.where() + "/shape " + std::to_string(shape) + " is not a wall shape");
  w.shape = static_cast<WallShape>(shape);
  w.name = in.read_text("name");
  w.point = read_vec3(in, "point");
  w.direction = read_vec3(in, "direction");
  w.velocity = read_vec3(in, "velocity");
  w.force = read_vec3(in, "force");
  const auto g = in.read_reals("geometry", 3);
  w.radius = g[0];
  w.height = g[1];
  w.area = g[2];
  const auto c = in.read_reals("contact", 5);
  w.stiffness = c[0];
  w.shear_normal_ratio = c[1];
  w.friction = c[2];
  w.young_modulus = c[3];
  w.poisson_ratio = c[4];
  w.servo = in.read_integer("servo") != 0;
  const auto m = in.read_reals("motion", 4);
  w.radial_velocity = m[0];
  w.target_stress = m[1];
  w.servo_gain_factor = m[2];
  w.servo_max_velocity = m[3];
  const auto l = in.read_reals("last step", 2);
  w.normal_force = l[0];
  w.stiffness_sum = l[1];
  w.n_contacts = in.read_integer("contacts");
  return w;
}

// Bonds as columns: pairs, properties (5 per bond), state (8 per bond), broken flags, and the
// break records (time, position, mode, stable ids).
void write_bonds(SectionWriter& out, const BondSet& b) {
  out.write_integers("i", to_integers(b.i));
  out.write_integers("j", to_integers(b.j));
  std::vector<double> properties, state;
  for (const BondProperties& p : b.properties)
    properties.insert(properties.end(), {p.normal_stiffness, p.shear_stiffness, p.radius,
                                         p.normal_strength, p.shear_strength});
  for (const BondState& s : b.state)
    state.insert(state.end(), {s.fn, s.fs.x, s.fs.y, s.fs.z, s.mn, s.ms.x, s.ms.y, s.ms.z});
  out.write_reals("properties", properties);
  out.write_reals("state", state);
  out.write_integers("broken", to_integers(b.broken));
  std::vector<double> break_time, break_position;
  std::vector<std::int64_t> break_mode, break_ids;
  for (const BondBreak& br : b.breaks) {
    break_time.push_back(br.time);
    break_position.insert(break_position.end(), {br.position.x, br.position.y, br.position.z});
    break_mode.push_back(static_cast<std::int64_t>(br.mode));
    break_ids.insert(break_ids.end(), {br.id_i, br.id_j});
  }
  out.write_reals("break time", break_time);
  out.write_reals("break position", break_position);
  out.write_integers("break mode", break_mode);
  out.write_integers("break ids", break_ids);
}

BondSet read_bonds(const SectionReader& in) {
  BondSet b;
  const auto i = in.read_integers("i");
  const std::size_t n = i.size();
  const auto j = in.read_integers("j", n);
  const auto properties = in.read_reals("properties", 5 * n);
  const auto state = in.read_reals("state", 8 * n);
  const auto broken = in.read_integers("broken", n);
  for (std::size_t k = 0; k < n; ++k) {
    b.i.push_back(static_cast<std::uint32_t>(i[k]));
    b.j.push_back(static_cast<std::uint32_t>(j[k]));
    const double* p = &properties[5 * k];
    b.properties.push_back({p[0], p[1], p[2], p[3], p[4]});
    const double* s = &state[8 * k];
    b.state.push_back({s[0], {s[1], s[2], s[3]}, s[4], {s[5], s[6], s[7]}});
    b.broken.push_back(static_cast<std::uint8_t>(broken[k]));
  }
  const auto break_time = in.read_reals("break time");
  const std::size_t nb = break_time.size();
  const auto break_position = in.read_reals("break position", 3 * nb);
  const auto break_mode = in.read_integers("break mode", nb);
  const auto break_ids = in.read_integers("break ids", 2 * nb);
  for (std::size_t k = 0; k < nb; ++k) {
    BondBreak br;
    br.time = break_time[k];
    br.position = {break_position[3 * k], break_position[3 * k + 1], break_position[3 * k + 2]};
    br.mode = static_cast<BondFailure>(break_mode[k]);
    br.id_i = static_cast<std::uint32_t>(break_ids[2 * k]);
    br.id_j = static_cast<std::uint32_t>(break_ids[2 * k + 1]);
    b.breaks.push_back(br);
  }
  return b;
}

}  // namespace

void ParticleSystem::save_checkpoint(SectionWriter& out) const {
  out.write_integer("count", static_cast<std::int64_t>(size()));
  out.write_integer("next id", next_id_);
  for (const auto& [name, array] : real_arrays)
    out.write_reals(name, to_reals(this->*array));
  out.write_integers("material", to_integers(material));
  out.write_integers("flags", to_integers(flags));
  out.write_integers("id", to_integers(id));
}

void ParticleSystem::load_checkpoint(const SectionReader& in) {
  const std::int64_t count = in.read_integer("count");
  if (count < 0)
    throw CheckpointError(in.where() + "/count is negative");
  const std::size_t n = static_cast<std::size_t>(count);
  const bool external = in.read_reals("efx").size() == n && n > 0;
  for (const auto& [name, array] : real_arrays) {
    const bool optional = name[0] == 'e';  // external forces exist only when enabled
    const auto v = in.read_reals(name, optional && !external ? 0 : n);
    (this->*array).assign(v.begin(), v.end());
  }
  const auto m = in.read_integers("material", n);
  const auto f = in.read_integers("flags", n);
  const auto i = in.read_integers("id", n);
  material.assign(m.begin(), m.end());
  flags.assign(f.begin(), f.end());
  id.assign(i.begin(), i.end());
  next_id_ = static_cast<std::uint32_t>(in.read_integer("next id"));
}

void Simulation::save_checkpoint(SectionWriter& out) const {
  {
    auto d = out.subsection("domain");
    write_vec3(*d, "lower", domain_.lower());
    write_vec3(*d, "upper", domain_.upper());
    d->write_integers("periodic", {domain_.periodic(0), domain_.periodic(1), domain_.periodic(2)});
  }
  {
    auto c = out.subsection("contact");
    c->write_text("law", contact_.law_name);
    c->write_reals("values",
                   {contact_.friction, contact_.shear_normal_ratio, contact_.restitution,
                    contact_.contact_modulus, contact_.young_modulus, contact_.poisson_ratio});
    c->write_integer("rolling resistance", contact_.rolling_resistance ? 1 : 0);
    c->write_reals("rolling", {contact_.rolling_friction, contact_.rolling_damping});
    // The loop changes the order of the force sums, so a resumed run continues bit-identically
    // only on the loop it was written with.
    c->write_integer("vector pair loop", contact_.vector_pair_loop ? 1 : 0);
  }
  {
    auto g = out.subsection("integration");
    g->write_reals("values",
                   {integration_.local_damping, integration_.time_step, integration_.safety_factor,
                    integration_.gravity.x, integration_.gravity.y, integration_.gravity.z});
  }
  particles_.save_checkpoint(*out.subsection("particles"));
  neighbors_.save_checkpoint(*out.subsection("neighbours"));
  write_bonds(*out.subsection("bonds"), bonds_);
  {
    auto walls = out.subsection("walls");
    walls->write_integer("count", static_cast<std::int64_t>(walls_.size()));
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      auto one = walls->subsection(std::to_string(w));
      write_wall(*one, walls_[w]);
      one->write_reals("shear history",
                       w < wall_shear_.size() ? flatten(wall_shear_[w]) : std::vector<double>{});
      one->write_reals("rolling history", w < wall_rolling_.size() ? flatten(wall_rolling_[w])
                                                                   : std::vector<double>{});
    }
  }
  out.write_integer("threads", n_threads_);
  out.write_reals("clock", {time_, dt_, max_displacement2_});
  out.write_integers("counters", {n_steps_, builds_since_reorder_, set_up_ ? 1 : 0,
                                  energy_on_ ? 1 : 0, energy_started_ ? 1 : 0});
  out.write_reals("energy",
                  {energy_.kinetic, energy_.strain, energy_.contact_damping, energy_.friction,
                   energy_.local_damping, energy_.external_work, energy_.initial});
  std::vector<double> sums;
  for (const ThreadSums& s : sums_)
    sums.insert(sums.end(), {s.strain, s.damping, s.friction, s.local, s.external, s.kinetic,
                             static_cast<double>(s.contacts)});
  out.write_reals("thread sums", sums);
  write_band(*out.subsection("band"));
}

void Simulation::write_band(SectionWriter& out) const {
  const auto build_or_none = [](std::size_t build) {
    return build == kNoBuild ? std::int64_t{-1} : static_cast<std::int64_t>(build);
  };
  out.write_integer("pairs excluded", band_pairs_excluded() ? 1 : 0);
  out.write_integers(
      "builds", {build_or_none(rebuild_requested_at_build_), build_or_none(band_indices_build_)});
  out.write_integers("recorded indices", to_integers(band_indices_));
  out.write_reals("recorded forces", flatten(band_interaction_forces_));
}

void Simulation::read_band(const SectionReader& in) {
  const auto build_or_none = [](std::int64_t build) {
    return build < 0 ? kNoBuild : static_cast<std::size_t>(build);
  };
  neighbors_.set_band_pairs_excluded(in.read_integer("pairs excluded") != 0);
  const auto builds = in.read_integers("builds", 2);
  rebuild_requested_at_build_ = build_or_none(builds[0]);
  band_indices_build_ = build_or_none(builds[1]);
  const auto indices = in.read_integers("recorded indices");
  band_indices_.clear();
  for (const std::int64_t i : indices) {
    if (i < 0 || static_cast<std::size_t>(i) >= particles_.size())
      throw CheckpointError(in.where() + "/recorded indices holds " + std::to_string(i) +
                            ", not a particle index");
    band_indices_.push_back(static_cast<std::uint32_t>(i));
  }
  band_interaction_forces_ = unflatten(in.read_reals("recorded forces", 3 * indices.size()));
}

void Simulation::load_checkpoint(const SectionReader& in) {
  {
    const auto d = in.subsection("domain");
    const auto periodic = d->read_integers("periodic", 3);
    domain_.set(read_vec3(*d, "lower"), read_vec3(*d, "upper"),
                {periodic[0] != 0, periodic[1] != 0, periodic[2] != 0});
  }
  {
    const auto c = in.subsection("contact");
    const ContactLawEntry& law = contact_law_by_name(c->read_text("law"));
    contact_.law = law.law;
    contact_.law_name = law.name;
    const auto v = c->read_reals("values", 6);
    contact_.friction = v[0];
    contact_.shear_normal_ratio = v[1];
    contact_.restitution = v[2];
    contact_.contact_modulus = v[3];
    contact_.young_modulus = v[4];
    contact_.poisson_ratio = v[5];
    contact_.rolling_resistance = c->read_integer("rolling resistance") != 0;
    const auto r = c->read_reals("rolling", 2);
    contact_.rolling_friction = r[0];
    contact_.rolling_damping = r[1];
    if (c->has("vector pair loop"))  // written since the eight-lane loop became the default
      contact_.vector_pair_loop = c->read_integer("vector pair loop") != 0;
  }
  {
    const auto v = in.subsection("integration")->read_reals("values", 6);
    integration_.local_damping = v[0];
    integration_.time_step = v[1];
    integration_.safety_factor = v[2];
    integration_.gravity = {v[3], v[4], v[5]};
  }
  particles_.load_checkpoint(*in.subsection("particles"));
  neighbors_.load_checkpoint(*in.subsection("neighbours"));
  bond_map_valid_ = false;  // the bonds are found in the restored list at the next step
  bonds_ = read_bonds(*in.subsection("bonds"));
  {
    const auto walls = in.subsection("walls");
    const std::int64_t count = walls->read_integer("count");
    walls_.clear();
    wall_shear_.clear();
    wall_rolling_.clear();
    for (std::int64_t w = 0; w < count; ++w) {
      const auto one = walls->subsection(std::to_string(w));
      walls_.push_back(read_wall(*one));
      wall_shear_.push_back(unflatten(one->read_reals("shear history", 3 * particles_.size())));
      if (contact_.rolling_resistance)
        wall_rolling_.push_back(
            unflatten(one->read_reals("rolling history", 3 * particles_.size())));
    }
  }
  const auto clock = in.read_reals("clock", 3);
  time_ = clock[0];
  dt_ = clock[1];
  max_displacement2_ = clock[2];
  const auto counters = in.read_integers("counters", 5);
  n_steps_ = counters[0];
  builds_since_reorder_ = counters[1];
  set_up_ = counters[2] != 0;
  energy_on_ = counters[3] != 0;
  energy_started_ = counters[4] != 0;
  const auto e = in.read_reals("energy", 7);
  energy_ = {e[0], e[1], e[2], e[3], e[4], e[5], e[6]};
  // Per-thread sums carry the contact count of the last step; with another thread count their
  // total goes to the first thread (results then agree within round-off, not bit for bit).
  const std::size_t saved_threads = static_cast<std::size_t>(in.read_integer("threads"));
  const auto sums = in.read_reals("thread sums", 7 * saved_threads);
  for (auto& s : sums_)
    s = ThreadSums{};
  for (std::size_t t = 0; t < saved_threads; ++t) {
    ThreadSums& s = sums_[std::min(t, sums_.size() - 1)];
    const double* v = &sums[7 * t];
    s.strain += v[0];
    s.damping += v[1];
    s.friction += v[2];
    s.local += v[3];
    s.external += v[4];
    s.kinetic += v[5];
    s.contacts += static_cast<std::size_t>(v[6]);
  }
  // The overlap band, stored since the band exclusion exists: a checkpoint without it had
  // neither the exclusion nor band forces recorded.
  if (in.has("band")) {
    read_band(*in.subsection("band"));
  } else {
    neighbors_.set_band_pairs_excluded(false);
    rebuild_requested_at_build_ = band_indices_build_ = kNoBuild;
    band_indices_.clear();
    band_interaction_forces_.clear();
  }
  zeta_ = damping_ratio_from_restitution(contact_.restitution);
  ensure_buffers();
}

}  // namespace sandbridge::dem
