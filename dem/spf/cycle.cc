#include "dem/spf/cycle.h"

#include <chrono>
#include <stdexcept>
#include <string>

namespace sandbridge::spf {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void CycleParameters::declare_parameters(dem::ParameterSchema& s) {
  s.enter_subsection("SPF");
  s.enter_subsection("Coupling cycle");
  s.declare_integer("DEM steps per iteration", 10000, 1, 1000000000,
                    "DEM steps between two flow solves (section 3.4.2).");
  s.declare_real("tolerance", 0.05, 0.0, 1.0, "1",
                 "Largest relative change of a block's particle count, permeability or porosity "
                 "between two iterations at convergence (section 3.4.1).");
  s.declare_integer("maximum iterations", 100, 1, 1000000, "Iterations before giving up.");
  s.declare_bool("steady flow", false,
                 "Solve the flow for its steady state at each iteration instead of advancing it "
                 "over the DEM time of the iteration.");
  s.declare_selection("seepage force", "centre gradient", {"centre gradient", "pole pressures"},
                      "Eq. 3.18 as -V grad P at the particle centre, or from the pressures at "
                      "its six poles.");
  s.leave_subsection();
  s.leave_subsection();
}

void CycleParameters::parse_parameters(const dem::ParameterValues& v_in) {
  dem::ParameterValues v = v_in;
  v.enter_subsection("SPF");
  v.enter_subsection("Coupling cycle");
  dem_steps = v.get_integer("DEM steps per iteration");
  tolerance = v.get_real("tolerance");
  max_iterations = static_cast<int>(v.get_integer("maximum iterations"));
  steady_flow = v.get_bool("steady flow");
  const std::string method = v.get_text("seepage force");
  if (method == "centre gradient")
    seepage = SeepageMethod::gradient;
  else if (method == "pole pressures")
    seepage = SeepageMethod::poles;
  else
    throw dem::InputError("SPF/Coupling cycle/seepage force", method,
                          "centre gradient or pole pressures");
  check();
}

void CycleParameters::check() const {
  const std::string sec = "SPF/Coupling cycle/";
  if (dem_steps < 1)
    throw dem::InputError(sec + "DEM steps per iteration", std::to_string(dem_steps), ">= 1");
  if (!(tolerance > 0.0))
    throw dem::InputError(sec + "tolerance", std::to_string(tolerance), "> 0");
  if (max_iterations < 1)
    throw dem::InputError(sec + "maximum iterations", std::to_string(max_iterations), ">= 1");
}

SpfCycle::SpfCycle(dem::Simulation& sim, DarcyFlow& flow,
                   const PermeabilityParameters& permeability, const CycleParameters& cycle)
    : sim_(sim),
      flow_(flow),
      p_(cycle),
      update_(permeability, flow.grid()),
      seepage_(flow, cycle.seepage) {
  p_.check();
  sim_.add_coupling(&seepage_);
}

void SpfCycle::initialise() {
  update_.initialise(sim_.particles(), flow_.parameters().permeability);
  flow_.set_permeability(update_.permeability());
  flow_.set_porosity(update_.porosity());
  flow_.set_porosity_rate(std::vector<double>(flow_.grid().n_blocks(), 0.0));
  previous_porosity_ = update_.porosity();
  initialised_ = true;
}

double SpfCycle::stage_length() const {
  return static_cast<double>(p_.dem_steps) * sim_.time_step();
}

BoundaryFluxes SpfCycle::solve_flow(double stage) {
  if (!initialised_)
    initialise();
  if (p_.steady_flow || !(stage > 0.0))
    flow_.solve_steady();
  else
    flow_.advance(stage);
  return flow_.boundary_fluxes();
}

void SpfCycle::run_dem_steps() {
  if (stepper_)
    stepper_(sim_, p_.dem_steps);  // the seepage coupling acts at every step
  else
    sim_.step(p_.dem_steps);
}

UpdateChange SpfCycle::update_blocks(double stage) {
  if (!initialised_)
    initialise();
  const UpdateChange change = update_.update(sim_.particles());
  // Only a changed field is handed over, so that the flow keeps its factorisation otherwise.
  if (change.permeability > 0.0)
    flow_.set_permeability(update_.permeability());
  if (change.porosity > 0.0)
    flow_.set_porosity(update_.porosity());
  std::vector<double> rate(flow_.grid().n_blocks(), 0.0);
  if (stage > 0.0)
    for (std::size_t b = 0; b < rate.size(); ++b)
      rate[b] = (update_.porosity()[b] - previous_porosity_[b]) / stage;  // d(phi)/dt, Eq. 3.10
  flow_.set_porosity_rate(std::move(rate));
  previous_porosity_ = update_.porosity();
  return change;
}

IterationReport SpfCycle::iterate() {
  if (!initialised_)
    initialise();
  IterationReport r;
  r.iteration = ++iteration_;
  const double stage = stage_length();

  auto t0 = std::chrono::steady_clock::now();
  r.fluxes = solve_flow(stage);
  r.flow_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  const double seepage_before = seepage_.seconds();
  run_dem_steps();
  r.dem_seconds = seconds_since(t0);
  r.seepage_seconds = seepage_.seconds() - seepage_before;

  t0 = std::chrono::steady_clock::now();
  r.change = update_blocks(stage);
  r.update_seconds = seconds_since(t0);
  r.converged = r.change.max() < p_.tolerance;
  return r;
}

std::vector<IterationReport> SpfCycle::run() {
  std::vector<IterationReport> reports;
  for (int i = 0; i < p_.max_iterations; ++i) {
    reports.push_back(iterate());
    if (reports.back().converged)
      break;
  }
  return reports;
}

void SpfCycle::save_checkpoint(dem::SectionWriter& out) const {
  out.write_integers("counters", {iteration_, initialised_ ? 1 : 0});
  out.write_reals("previous porosity", previous_porosity_);
  update_.save_checkpoint(*out.subsection(update_.checkpoint_section()));
  seepage_.save_checkpoint(*out.subsection(seepage_.checkpoint_section()));
}

void SpfCycle::load_checkpoint(const dem::SectionReader& in) {
  const auto counters = in.read_integers("counters", 2);
  iteration_ = static_cast<int>(counters[0]);
  initialised_ = counters[1] != 0;
  previous_porosity_ = in.read_reals("previous porosity");
  if (initialised_ && previous_porosity_.size() != flow_.grid().n_blocks())
    throw dem::CheckpointError(in.where() + "/previous porosity holds " +
                               std::to_string(previous_porosity_.size()) + " values where " +
                               std::to_string(flow_.grid().n_blocks()) +
                               " (one per flow block) were expected");
  update_.load_checkpoint(*in.subsection(update_.checkpoint_section()));
  seepage_.load_checkpoint(*in.subsection(seepage_.checkpoint_section()));
}

}  // namespace sandbridge::spf
