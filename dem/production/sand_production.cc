#include "dem/production/sand_production.h"

#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

namespace sandbridge::dem {

namespace {

const char* const kSection = "Sand production";

/// Union-find over the grains produced at one check, to group bonded clusters.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }
  std::size_t find(std::size_t a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace

void ProductionParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection(kSection);
  s.declare_real("well radius", 0.0, 0.0, 1.0e3, "m",
                 "Grains whose centre comes closer than this to the well axis are produced "
                 "(0: no wellbore).");
  s.declare_real("well axis x", 0.0, -1.0e6, 1.0e6, "m", "x of the vertical well axis.");
  s.declare_real("well axis y", 0.0, -1.0e6, 1.0e6, "m", "y of the vertical well axis.");
  s.declare_text("production faces", "",
                 "Half-spaces out of which grains are produced, as 'px py pz nx ny nz' (a point "
                 "on the face and its outward normal, m), separated by ';'. Empty: none.");
  s.declare_integer("check interval", 100, 1, 1000000000,
                    "DEM steps between two checks for produced grains.");
  s.leave_subsection();
}

void ProductionParameters::parse_parameters(const ParameterValues& values) {
  ParameterValues v = values;
  v.enter_subsection(kSection);
  well_radius = v.get_real("well radius");
  well_x = v.get_real("well axis x");
  well_y = v.get_real("well axis y");
  faces = parse_production_faces(v.get_text("production faces"), v.full_path("production faces"));
  check_interval = v.get_integer("check interval");
  check();
}

void ProductionParameters::check() const {
  const std::string sec = std::string(kSection) + "/";
  if (!(well_radius >= 0.0) || !std::isfinite(well_radius))
    throw InputError(sec + "well radius", format_number(well_radius), ">= 0 m");
  if (check_interval < 1)
    throw InputError(sec + "check interval", std::to_string(check_interval), ">= 1");
  for (const ProductionFace& f : faces)
    if (!(std::abs(norm(f.outward_normal) - 1.0) < 1e-12))
      throw InputError(sec + "production faces",
                       "a normal of length " + format_number(norm(f.outward_normal)),
                       "unit outward normals");
}

std::vector<ProductionFace> parse_production_faces(const std::string& text,
                                                   const std::string& parameter) {
  std::vector<ProductionFace> faces;
  std::stringstream all(text);
  std::string item;
  while (std::getline(all, item, ';')) {
    if (item.find_first_not_of(" \t") == std::string::npos)
      continue;
    std::istringstream in(item);
    double c[6];
    for (double& x : c)
      if (!(in >> x))
        throw InputError(parameter, "'" + item + "'",
                         "six numbers 'px py pz nx ny nz' per face, faces separated by ';'");
    std::string rest;
    if (in >> rest)
      throw InputError(parameter, "'" + item + "'", "exactly six numbers per face");
    const Vec3 n{c[3], c[4], c[5]};
    const double length = norm(n);
    if (!(length > 0.0) || !std::isfinite(length))
      throw InputError(parameter, "'" + item + "'", "a face normal of non-zero length");
    faces.push_back({Vec3{c[0], c[1], c[2]}, (1.0 / length) * n});
  }
  return faces;
}

SandProduction::SandProduction(const ProductionParameters& parameters) : p_(parameters) {
  p_.check();
}

bool SandProduction::is_produced(const Vec3& c) const {
  if (p_.well_radius > 0.0) {
    const double dx = c.x - p_.well_x, dy = c.y - p_.well_y;
    if (dx * dx + dy * dy < p_.well_radius * p_.well_radius)
      return true;
  }
  for (const ProductionFace& f : p_.faces)
    if (dot(c - f.point, f.outward_normal) > 0.0)
      return true;
  return false;
}

ProductionEvent SandProduction::remove_produced(Simulation& sim) {
  ParticleSystem& p = sim.particles();
  const double now = sim.time();
  if (history_.empty())
    history_.push_back({now, 0.0, 0});

  std::vector<std::uint32_t> leaving;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.is_removed(i) && is_produced(p.position(i)))
      leaving.push_back(static_cast<std::uint32_t>(i));
  ProductionEvent event;
  if (leaving.empty())
    return event;

  // Slot of each leaving grain, -1 for grains that stay.
  std::vector<std::int64_t> slot(p.size(), -1);
  for (std::size_t k = 0; k < leaving.size(); ++k)
    slot[leaving[k]] = static_cast<std::int64_t>(k);
  DisjointSets sets(leaving.size());
  BondSet& bonds = sim.bonds();
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds.broken[b])
      continue;
    const std::int64_t si = slot[bonds.i[b]], sj = slot[bonds.j[b]];
    if (si < 0 && sj < 0)
      continue;
    if (si >= 0 && sj >= 0)
      sets.unite(static_cast<std::size_t>(si), static_cast<std::size_t>(sj));
    else
      ++event.bonds_cut;
    bonds.broken[b] = 1;  // the bond leaves the model with its grain(s)
  }

  // Number the clusters in order of their first grain, so the record is reproducible.
  std::vector<std::int64_t> cluster_of_root(leaving.size(), -1);
  for (std::size_t k = 0; k < leaving.size(); ++k) {
    const std::size_t i = leaving[k];
    const std::size_t root = sets.find(k);
    if (cluster_of_root[root] < 0) {
      cluster_of_root[root] = static_cast<std::int64_t>(clusters_.size());
      clusters_.push_back({now, 0, 0.0});
      ++event.clusters;
    }
    const auto c = static_cast<std::uint32_t>(cluster_of_root[root]);
    clusters_[c].grains += 1;
    clusters_[c].mass += p.mass[i];
    grains_.push_back({now, p.id[i], p.mass[i], p.radius[i], p.position(i), c});
    event.mass += p.mass[i];
    sim.remove_particle(i);
  }
  event.grains = leaving.size();
  cumulative_mass_ += event.mass;
  history_.push_back({now, cumulative_mass_, grains_.size()});
  sim.finish_removals();  // produced grains leave the neighbour list now
  return event;
}

ProductionEvent SandProduction::step(Simulation& sim, long n) {
  ProductionEvent total;
  auto add = [&total](const ProductionEvent& e) {
    total.grains += e.grains;
    total.mass += e.mass;
    total.clusters += e.clusters;
    total.bonds_cut += e.bonds_cut;
  };
  long done = 0;
  while (done < n) {
    const long chunk = std::min(p_.check_interval, n - done);
    sim.step(chunk);
    done += chunk;
    add(remove_produced(sim));
  }
  return total;
}

double SandProduction::rate_since(double t0, double now) const {
  if (!(now > t0))
    return 0.0;
  double mass = 0.0;
  for (auto it = grains_.rbegin(); it != grains_.rend() && it->time > t0; ++it)
    mass += it->mass;
  return mass / (now - t0);
}

// Records of fixed width as one flat array each: reals and integers per grain, cluster and
// history sample.
void SandProduction::save_checkpoint(SectionWriter& out) const {
  out.write_real("cumulative mass", cumulative_mass_);
  std::vector<double> grain_reals;
  std::vector<std::int64_t> grain_integers;
  for (const ProducedGrain& g : grains_) {
    grain_reals.insert(grain_reals.end(),
                       {g.time, g.mass, g.radius, g.position.x, g.position.y, g.position.z});
    grain_integers.insert(grain_integers.end(), {g.id, g.cluster});
  }
  out.write_reals("grains", grain_reals);
  out.write_integers("grain ids and clusters", grain_integers);
  std::vector<double> cluster_reals;
  std::vector<std::int64_t> cluster_grains;
  for (const ProducedCluster& c : clusters_) {
    cluster_reals.insert(cluster_reals.end(), {c.time, c.mass});
    cluster_grains.push_back(c.grains);
  }
  out.write_reals("clusters", cluster_reals);
  out.write_integers("cluster grains", cluster_grains);
  std::vector<double> history_reals;
  std::vector<std::int64_t> history_grains;
  for (const ProductionSample& h : history_) {
    history_reals.insert(history_reals.end(), {h.time, h.cumulative_mass});
    history_grains.push_back(static_cast<std::int64_t>(h.cumulative_grains));
  }
  out.write_reals("history", history_reals);
  out.write_integers("history grains", history_grains);
}

void SandProduction::load_checkpoint(const SectionReader& in) {
  cumulative_mass_ = in.read_real("cumulative mass");
  const auto grain_integers = in.read_integers("grain ids and clusters");
  if (grain_integers.size() % 2 != 0)
    throw CheckpointError(in.where() + "/grain ids and clusters does not hold pairs");
  const std::size_t n_grains = grain_integers.size() / 2;
  const auto grain_reals = in.read_reals("grains", 6 * n_grains);
  const auto cluster_grains = in.read_integers("cluster grains");
  const std::size_t n_clusters = cluster_grains.size();
  const auto cluster_reals = in.read_reals("clusters", 2 * n_clusters);
  const auto history_grains = in.read_integers("history grains");
  const auto history_reals = in.read_reals("history", 2 * history_grains.size());
  grains_.clear();
  for (std::size_t k = 0; k < n_grains; ++k) {
    const double* r = &grain_reals[6 * k];
    const auto cluster = static_cast<std::uint32_t>(grain_integers[2 * k + 1]);
    if (cluster >= n_clusters)
      throw CheckpointError(in.where() + ": produced grain " + std::to_string(k) +
                            " belongs to cluster " + std::to_string(cluster) + " of " +
                            std::to_string(n_clusters));
    grains_.push_back({r[0], static_cast<std::uint32_t>(grain_integers[2 * k]), r[1], r[2],
                       Vec3{r[3], r[4], r[5]}, cluster});
  }
  clusters_.clear();
  for (std::size_t k = 0; k < n_clusters; ++k)
    clusters_.push_back({cluster_reals[2 * k], static_cast<std::uint32_t>(cluster_grains[k]),
                         cluster_reals[2 * k + 1]});
  history_.clear();
  for (std::size_t k = 0; k < history_grains.size(); ++k)
    history_.push_back({history_reals[2 * k], history_reals[2 * k + 1],
                        static_cast<std::size_t>(history_grains[k])});
}

}  // namespace sandbridge::dem
