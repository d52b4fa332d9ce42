// Checkpoint sections of the SPF modules and the sand production: each state is saved midway,
// restored into a fresh object and both are continued; the continuations must agree bit for bit
// (restart invariance), and a section that does not fit the object is refused with both sizes
// named. The sections go through an in-memory tree here (dem/io writes the same as HDF5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <memory>

#include "dem/production/sand_production.h"
#include "dem/spf/cycle.h"
#include "dem/spf/loading_schedule.h"

namespace sandbridge::spf {
namespace {

constexpr double kDarcy = 9.869233e-13;

// A checkpoint section held in memory: named arrays and nested sections.
struct MemorySection {
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;
  std::map<std::string, std::string> texts;
  std::map<std::string, std::shared_ptr<MemorySection>> children;
};

class MemoryWriter : public dem::SectionWriter {
 public:
  explicit MemoryWriter(std::shared_ptr<MemorySection> s) : s_(std::move(s)) {}
  void write_reals(const std::string& name, const std::vector<double>& v) override {
    s_->reals[name] = v;
  }
  void write_integers(const std::string& name, const std::vector<std::int64_t>& v) override {
    s_->integers[name] = v;
  }
  void write_text(const std::string& name, const std::string& text) override {
    s_->texts[name] = text;
  }
  std::unique_ptr<dem::SectionWriter> subsection(const std::string& name) override {
    auto& child = s_->children[name];
    child = std::make_shared<MemorySection>();
    return std::make_unique<MemoryWriter>(child);
  }

 private:
  std::shared_ptr<MemorySection> s_;
};

class MemoryReader : public dem::SectionReader {
 public:
  MemoryReader(std::shared_ptr<const MemorySection> s, std::string where)
      : s_(std::move(s)), where_(std::move(where)) {}
  std::vector<double> read_reals(const std::string& name) const override {
    return find(s_->reals, name);
  }
  std::vector<std::int64_t> read_integers(const std::string& name) const override {
    return find(s_->integers, name);
  }
  std::string read_text(const std::string& name) const override { return find(s_->texts, name); }
  std::unique_ptr<dem::SectionReader> subsection(const std::string& name) const override {
    return std::make_unique<MemoryReader>(find(s_->children, name), where_ + "/" + name);
  }
  bool has(const std::string& name) const override {
    return s_->reals.count(name) + s_->integers.count(name) + s_->texts.count(name) +
               s_->children.count(name) >
           0;
  }
  std::string where() const override { return where_; }

 private:
  template <class Map>
  typename Map::mapped_type find(const Map& m, const std::string& name) const {
    const auto it = m.find(name);
    if (it == m.end())
      throw dem::CheckpointError(where_ + "/" + name + " is missing");
    return it->second;
  }
  std::shared_ptr<const MemorySection> s_;
  std::string where_;
};

std::shared_ptr<MemorySection> save(const dem::Checkpointable& c) {
  auto s = std::make_shared<MemorySection>();
  MemoryWriter w(s);
  c.save_checkpoint(w);
  return s;
}

void load(dem::Checkpointable& c, const std::shared_ptr<MemorySection>& s) {
  const MemoryReader r(s, "memory:/" + c.checkpoint_section());
  c.load_checkpoint(r);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const dem::CheckpointError& e) {
    return e.what();
  }
  return "(no CheckpointError)";
}

GridParameters small_grid() {
  GridParameters g;
  g.outer_radius = 0.024;
  g.height = 0.003;
  g.n_r = 2;
  g.n_theta = 12;
  g.n_z = 1;
  g.spacing = RadialSpacing::uniform;
  return g;
}

// A transient flow with a porosity source and an outer pressure that changes: the restored copy
// advances to the same pressures and fluxes, bit for bit, though it factorises afresh.
TEST(SpfCheckpoint, DarcyFlowContinuesBitIdentically) {
  FlowParameters f;
  f.outer_pressure = 1.0e6;
  DarcyFlow a(small_grid(), f);
  std::vector<double> k(a.grid().n_blocks());
  for (std::size_t b = 0; b < k.size(); ++b)
    k[b] = (0.5 + 0.1 * static_cast<double>(b % 5)) * kDarcy;
  a.set_permeability(k);
  a.set_porosity_rate(std::vector<double>(k.size(), 1e-3));
  a.advance(1e-3);
  a.advance(1e-3);
  const auto saved = save(a);

  DarcyFlow b(small_grid(), f);
  load(b, saved);
  for (DarcyFlow* flow : {&a, &b}) {
    flow->set_outer_pressure(1.5e6);
    flow->advance(2e-3);
  }
  EXPECT_TRUE(same_bits(a.pressure(), b.pressure()));
  EXPECT_TRUE(same_bits(a.node_outflow(), b.node_outflow()));
  EXPECT_EQ(a.boundary_fluxes().well, b.boundary_fluxes().well);
  EXPECT_EQ(a.time(), b.time());
  EXPECT_GT(std::abs(a.boundary_fluxes().well), 0.0);  // the state was not trivial

  GridParameters other = small_grid();
  other.n_theta = 8;
  DarcyFlow c(other, f);
  const std::string m = message_of([&] { load(c, saved); });
  EXPECT_NE(m.find("24 blocks and 72 nodes"), std::string::npos) << m;
  EXPECT_NE(m.find("16 blocks and 48 nodes"), std::string::npos) << m;
}

ScheduleParameters two_steps() {
  ScheduleParameters p;
  p.steps = parse_load_steps("40e6 40e6 1e6 0.5; 40e6 40e6 10e6 0.2", "steps");
  p.steady_rate = 1e-4;
  p.rate_window = 0.01;
  p.minimum_hold = 0.02;
  return p;
}

// m(t) = M (1 - exp(-t / tau)) ends the first step by steadiness (test_schedule.cc); saved in
// the middle of the first step, the restored schedule ends both steps at the same samples.
TEST(SpfCheckpoint, LoadingScheduleContinuesWhereItWas) {
  const ScheduleParameters p = two_steps();
  const double M = 2e-4, tau = 0.03, dt = 1e-4;
  const auto mass = [&](double t) { return M * (1.0 - std::exp(-t / tau)); };
  LoadingSchedule a(p);
  double t = 0.0;
  for (int k = 0; k < 300; ++k) {
    t += dt;
    a.record(t, mass(t));
  }
  ASSERT_EQ(a.current_index(), 0u);
  LoadingSchedule b(p, 7.0, 1.0);  // another start: the checkpoint replaces it
  load(b, save(a));
  const double t_saved = t;
  for (LoadingSchedule* s : {&a, &b}) {
    t = t_saved;
    while (!s->finished()) {
      t += dt;
      s->record(t, mass(t));
      ASSERT_LT(t, 2.0);
    }
  }
  ASSERT_EQ(a.outcomes().size(), 2u);
  ASSERT_EQ(b.outcomes().size(), 2u);
  EXPECT_EQ(a.outcomes()[0].ended_by, StepEnd::steady);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(a.outcomes()[k].start, b.outcomes()[k].start);
    EXPECT_EQ(a.outcomes()[k].end, b.outcomes()[k].end);
    EXPECT_EQ(a.outcomes()[k].produced_mass, b.outcomes()[k].produced_mass);
    EXPECT_EQ(a.outcomes()[k].ended_by, b.outcomes()[k].ended_by);
  }

  ScheduleParameters three = p;
  three.steps.push_back(three.steps.back());
  LoadingSchedule c(three);
  const std::string m = message_of([&] { load(c, save(a)); });
  EXPECT_NE(m.find("has 2 steps, this case's 3"), std::string::npos) << m;
}

void open_box(dem::Simulation& sim) {
  sim.domain().set({-0.1, -0.1, -0.02}, {0.1, 0.1, 0.04}, {false, false, false});
  sim.integration().local_damping = 0.0;
  sim.integration().gravity = {0.0, 0.0, 0.0};
}

// Simple cubic lattice (R = 0.5 mm, spacing 1.05 mm) over the annulus 7..25 mm, 3 layers.
void add_lattice(dem::Simulation& sim) {
  const double a = 1.05e-3, half = 0.025;
  const int n = static_cast<int>(2 * half / a);
  for (int ix = 0; ix <= n; ++ix)
    for (int iy = 0; iy <= n; ++iy)
      for (int iz = 0; iz < 3; ++iz) {
        const dem::Vec3 x{-half + ix * a, -half + iy * a, 0.0005 + iz * a};
        const double r = std::hypot(x.x, x.y);
        if (r >= 0.007 && r <= 0.025)
          sim.add_particle(x, 0.5e-3, 2650.0);
      }
}

// The coupled loop of the sanding scene in small: a free lattice pushed towards a well by the
// flow, grains produced into the well. After two iterations the engine, the flow, the cycle and
// the production are saved and restored into a second set; two more iterations of each must give
// the same particles, pressures, permeabilities and production record, bit for bit.
struct Coupled {
  FlowParameters f;
  dem::Simulation sim;
  std::unique_ptr<DarcyFlow> flow;
  std::unique_ptr<SpfCycle> cycle;
  dem::SandProduction production;

  static dem::ProductionParameters well() {
    dem::ProductionParameters p;
    p.well_radius = 0.0075;
    p.check_interval = 20;
    return p;
  }
  explicit Coupled(bool build) : production(well()) {
    f.outer_pressure = 2.0e6;  // strong enough to move grains by a spacing in 100 steps
    open_box(sim);
    if (build) {
      add_lattice(sim);
      sim.setup();
    }
    flow = std::make_unique<DarcyFlow>(small_grid(), f);
    CycleParameters cp;
    cp.dem_steps = 100;
    cycle = std::make_unique<SpfCycle>(sim, *flow, PermeabilityParameters{}, cp);
    cycle->set_dem_stepper([this](dem::Simulation& s, long n) { production.step(s, n); });
  }
  std::vector<dem::Checkpointable*> sections() {
    return {&sim, flow.get(), cycle.get(), &production};
  }
};

TEST(SpfCheckpoint, CoupledCycleWithProductionContinuesBitIdentically) {
  Coupled a(true);
  a.cycle->iterate();
  a.cycle->iterate();
  std::vector<std::shared_ptr<MemorySection>> saved;
  for (dem::Checkpointable* s : a.sections())
    saved.push_back(save(*s));

  Coupled b(false);
  const auto into = b.sections();
  for (std::size_t k = 0; k < into.size(); ++k)
    load(*into[k], saved[k]);
  EXPECT_EQ(b.cycle->iterations(), 2);
  for (Coupled* c : {&a, &b}) {
    c->cycle->iterate();
    c->cycle->iterate();
  }
  const dem::ParticleSystem& pa = a.sim.particles();
  const dem::ParticleSystem& pb = b.sim.particles();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const dem::Vec3 xa = pa.position(i), xb = pb.position(i);
    ASSERT_TRUE(xa.x == xb.x && xa.y == xb.y && xa.z == xb.z) << "particle " << i;
    ASSERT_EQ(pa.is_removed(i), pb.is_removed(i)) << "particle " << i;
  }
  EXPECT_TRUE(same_bits(a.flow->pressure(), b.flow->pressure()));
  EXPECT_TRUE(same_bits(a.flow->permeability(), b.flow->permeability()));
  EXPECT_TRUE(same_bits(a.flow->porosity(), b.flow->porosity()));
  EXPECT_EQ(a.cycle->seepage().total_force().x, b.cycle->seepage().total_force().x);
  EXPECT_EQ(a.production.cumulative_mass(), b.production.cumulative_mass());
  EXPECT_EQ(a.production.cumulative_grains(), b.production.cumulative_grains());
  EXPECT_EQ(a.production.clusters().size(), b.production.clusters().size());
  EXPECT_EQ(a.production.history().size(), b.production.history().size());
  EXPECT_EQ(a.sim.time(), b.sim.time());
  EXPECT_EQ(b.cycle->iterations(), 4);
  // The state was not trivial: the flow moved grains, so blocks changed, and the well took some.
  double k_max = 0.0;
  for (double k : a.flow->permeability())
    k_max = std::max(k_max, k);
  EXPECT_GT(k_max, a.f.permeability);
  std::printf("after 4 iterations: %zu grains produced (%.3e kg), largest k %.3e m^2\n",
              a.production.cumulative_grains(), a.production.cumulative_mass(), k_max);
}

TEST(SpfCheckpoint, SandProductionRecordRoundTrips) {
  dem::Simulation sim;
  open_box(sim);
  for (int k = 0; k < 6; ++k)
    sim.add_particle({0.001 * k, 0.0, 0.001}, 0.4e-3, 2650.0);
  sim.setup();
  dem::ProductionParameters p;
  p.well_radius = 0.0035;  // the first four centres are inside
  dem::SandProduction a(p);
  a.remove_produced(sim);
  ASSERT_EQ(a.cumulative_grains(), 4u);
  dem::SandProduction b(p);
  load(b, save(a));
  EXPECT_EQ(b.cumulative_mass(), a.cumulative_mass());
  ASSERT_EQ(b.grains().size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(b.grains()[k].id, a.grains()[k].id);
    EXPECT_EQ(b.grains()[k].mass, a.grains()[k].mass);
    EXPECT_EQ(b.grains()[k].position.x, a.grains()[k].position.x);
    EXPECT_EQ(b.grains()[k].cluster, a.grains()[k].cluster);
  }
  ASSERT_EQ(b.clusters().size(), a.clusters().size());
  EXPECT_EQ(b.clusters()[0].grains, a.clusters()[0].grains);
  ASSERT_EQ(b.history().size(), a.history().size());
  EXPECT_EQ(b.history().back().cumulative_grains, 4u);
  EXPECT_EQ(b.rate_since(-1.0, 1.0), a.rate_since(-1.0, 1.0));
}

}  // namespace
}  // namespace sandbridge::spf
