#include "dem/spf/darcy_flow.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dem/core/fluid.h"

namespace sandbridge::spf {

namespace {

constexpr double kDarcy = 9.869233e-13;  // m^2

}  // namespace

void FlowParameters::declare_parameters(dem::ParameterSchema& s) {
  dem::FluidParameters::declare_parameters(s);
  s.enter_subsection("SPF");
  s.enter_subsection("Darcy flow");
  s.declare_real("permeability", 0.6 * kDarcy, 0.0, 1.0, "m^2",
                 "Initial permeability k_0 of every block (Table 3.1: 0.6 D).");
  s.declare_real("porosity", 0.25, 0.0, 1.0, "1", "Initial porosity phi_0 of every block.");
  s.declare_real("well pressure", 0.0, -1.0e9, 1.0e9, "Pa", "Fluid pressure P_i on the well.");
  s.declare_real("outer pressure", 1.0e6, -1.0e9, 1.0e9, "Pa",
                 "Fluid pressure P_0 on the outer radius.");
  s.leave_subsection();
  s.leave_subsection();
}

void FlowParameters::parse_parameters(const dem::ParameterValues& v_in) {
  dem::ParameterValues v = v_in;
  v.enter_subsection("SPF");
  v.enter_subsection("Darcy flow");
  dem::FluidParameters fluid;
  fluid.parse_parameters(v_in);
  viscosity = fluid.viscosity;
  compressibility = fluid.compressibility;
  permeability = v.get_real("permeability");
  porosity = v.get_real("porosity");
  well_pressure = v.get_real("well pressure");
  outer_pressure = v.get_real("outer pressure");
  check();
}

void FlowParameters::check() const {
  const std::string sec = "SPF/Darcy flow/";
  dem::FluidParameters fluid;
  fluid.viscosity = viscosity;
  fluid.compressibility = compressibility;
  fluid.check();
  if (!(permeability > 0.0))
    throw dem::InputError(sec + "permeability", dem::format_number(permeability), "> 0 m^2");
  if (!(porosity > 0.0 && porosity <= 1.0))
    throw dem::InputError(sec + "porosity", dem::format_number(porosity), "0 < phi <= 1");
}

DarcyFlow::DarcyFlow(const GridParameters& grid, const FlowParameters& flow)
    : grid_(grid), f_(flow) {
  f_.check();
  const std::size_t nb = grid_.n_blocks(), nn = grid_.n_nodes();
  k_.assign(nb, f_.permeability);
  phi_.assign(nb, f_.porosity);
  phi_rate_.assign(nb, 0.0);
  skeleton_.assign(nb, 0.0);
  p_.assign(nn, f_.outer_pressure);
  p_old_ = p_;
  node_out_.assign(nn, 0.0);
  well_pressure_ = f_.well_pressure;
  bottom_pressure_ = f_.bottom_pressure;
  top_pressure_ = f_.top_pressure;
  outer_constant_ = f_.outer_pressure;

  // Octant volumes: the block cut at r_m = (r1 + r2)/2, theta_m, z_m; corner order of Eq. 3.13.
  octant_volume_.resize(8 * nb);
  node_volume_.assign(nn, 0.0);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto [i, j, k] = grid_.block_ijk(b);
    const double r1 = grid_.r(i), r2 = grid_.r(i + 1), rm = 0.5 * (r1 + r2);
    const double inner = 0.5 * (rm * rm - r1 * r1), outer = 0.5 * (r2 * r2 - rm * rm);
    const double q = 0.25 * grid_.d_theta() * grid_.dz();
    const auto nodes = grid_.block_nodes(i, j, k);
    for (int a = 0; a < 8; ++a) {
      const bool at_r2 = (a % 4 == 1 || a % 4 == 2);
      octant_volume_[8 * b + a] = (at_r2 ? outer : inner) * q;
      node_volume_[nodes[a]] += octant_volume_[8 * b + a];
    }
  }

  unknown_.assign(nn, -1);
  face_.resize(nn);
  for (std::size_t n = 0; n < nn; ++n) {
    face_[n] = given_face(n);
    if (face_[n] == Face::none) {
      unknown_[n] = static_cast<long>(free_nodes_.size());
      free_nodes_.push_back(n);
    }
  }
  apply_boundary_values();
}

DarcyFlow::Face DarcyFlow::given_face(std::size_t n) const {
  const auto ijk = grid_.node_ijk(n);
  const FlowBoundaries& b = f_.boundaries;
  if (ijk[0] == 0 && b.well == FlowBoundary::given_pressure)
    return Face::well;
  if (ijk[0] == grid_.n_r() && b.outer == FlowBoundary::given_pressure)
    return Face::outer;
  if (ijk[2] == 0 && b.bottom == FlowBoundary::given_pressure)
    return Face::bottom;
  if (ijk[2] == grid_.n_z() && b.top == FlowBoundary::given_pressure)
    return Face::top;
  return Face::none;
}

void DarcyFlow::set_permeability(std::vector<double> k) {
  if (k.size() != grid_.n_blocks())
    throw std::invalid_argument("DarcyFlow::set_permeability: one value per block expected");
  for (std::size_t b = 0; b < k.size(); ++b)
    if (!(k[b] > 0.0))
      throw dem::InputError("SPF permeability of block " + std::to_string(b),
                            dem::format_number(k[b]), "> 0 m^2");
  k_ = std::move(k);
  assembled_ = false;
  factorised_ = false;
}

void DarcyFlow::set_porosity(std::vector<double> phi) {
  if (phi.size() != grid_.n_blocks())
    throw std::invalid_argument("DarcyFlow::set_porosity: one value per block expected");
  for (std::size_t b = 0; b < phi.size(); ++b)
    if (!(phi[b] > 0.0 && phi[b] <= 1.0))
      throw dem::InputError("SPF porosity of block " + std::to_string(b),
                            dem::format_number(phi[b]), "0 < phi <= 1");
  phi_ = std::move(phi);
  assembled_ = false;
  factorised_ = false;
}

void DarcyFlow::set_porosity_rate(std::vector<double> rate) {
  if (rate.size() != grid_.n_blocks())
    throw std::invalid_argument("DarcyFlow::set_porosity_rate: one value per block expected");
  phi_rate_ = std::move(rate);
}

void DarcyFlow::set_skeleton_compressibility(std::vector<double> m_v) {
  if (m_v.size() != grid_.n_blocks())
    throw std::invalid_argument(
        "DarcyFlow::set_skeleton_compressibility: one value per block expected");
  for (std::size_t b = 0; b < m_v.size(); ++b)
    if (!(m_v[b] >= 0.0))
      throw dem::InputError("SPF skeleton compressibility of block " + std::to_string(b),
                            dem::format_number(m_v[b]), ">= 0 1/Pa");
  skeleton_ = std::move(m_v);
  assembled_ = false;
  factorised_ = false;
}

void DarcyFlow::set_bottom_pressure(double p) {
  bottom_pressure_ = p;
}

void DarcyFlow::set_top_pressure(double p) {
  top_pressure_ = p;
}

void DarcyFlow::set_well_pressure(double p) {
  well_pressure_ = p;
}

void DarcyFlow::set_outer_pressure(double p) {
  outer_mode_ = OuterMode::constant;
  outer_constant_ = p;
}

void DarcyFlow::set_outer_pressure(std::vector<double> p) {
  if (p.size() != grid_.n_theta() * (grid_.n_z() + 1))
    throw std::invalid_argument("DarcyFlow::set_outer_pressure: n_theta (n_z + 1) values expected");
  outer_mode_ = OuterMode::field;
  outer_field_ = std::move(p);
}

void DarcyFlow::set_outer_pressure_schedule(std::vector<std::pair<double, double>> schedule) {
  if (schedule.empty())
    throw dem::InputError("SPF outer pressure schedule", "(empty)", "at least one (t, P) point");
  for (std::size_t s = 1; s < schedule.size(); ++s)
    if (!(schedule[s].first > schedule[s - 1].first))
      throw dem::InputError("SPF outer pressure schedule time",
                            dem::format_number(schedule[s].first),
                            "times increasing strictly (previous " +
                                dem::format_number(schedule[s - 1].first) + " s)");
  outer_mode_ = OuterMode::schedule;
  outer_schedule_ = std::move(schedule);
}

void DarcyFlow::set_uniform_pressure(double p) {
  p_.assign(grid_.n_nodes(), p);
}

void DarcyFlow::set_pressure(std::vector<double> p) {
  if (p.size() != grid_.n_nodes())
    throw std::invalid_argument("DarcyFlow::set_pressure: one value per node expected");
  p_ = std::move(p);
}

double DarcyFlow::outer_pressure_at(std::size_t n) const {
  switch (outer_mode_) {
    case OuterMode::field: {
      const auto ijk = grid_.node_ijk(n);
      return outer_field_[ijk[2] * grid_.n_theta() + ijk[1]];
    }
    case OuterMode::schedule: {
      const auto& s = outer_schedule_;
      if (time_ <= s.front().first)
        return s.front().second;
      if (time_ >= s.back().first)
        return s.back().second;
      std::size_t m = 1;
      while (s[m].first < time_)
        ++m;
      const double w = (time_ - s[m - 1].first) / (s[m].first - s[m - 1].first);
      return (1.0 - w) * s[m - 1].second + w * s[m].second;
    }
    case OuterMode::constant:
      break;
  }
  return outer_constant_;
}

void DarcyFlow::apply_boundary_values() {
  for (std::size_t n = 0; n < grid_.n_nodes(); ++n)
    switch (face_[n]) {
      case Face::well:
        p_[n] = well_pressure_;
        break;
      case Face::outer:
        p_[n] = outer_pressure_at(n);
        break;
      case Face::bottom:
        p_[n] = bottom_pressure_;
        break;
      case Face::top:
        p_[n] = top_pressure_;
        break;
      case Face::none:
        break;
    }
}

void DarcyFlow::assemble() {
  // Two-point transmissibilities through the mid-plane faces of each block (Eq. A.3-A.4 in r,
  // theta and z; the theta face integrates the 1/r of Eq. 3.8 exactly) and storage
  // (phi C_f + m_v) V.
  const std::size_t nb = grid_.n_blocks();
  edges_.clear();
  edges_.reserve(12 * nb);
  storage_.assign(grid_.n_nodes(), 0.0);
  const double dt = grid_.d_theta(), dz = grid_.dz();
  for (std::size_t b = 0; b < nb; ++b) {
    const auto [i, j, k] = grid_.block_ijk(b);
    const auto nd = grid_.block_nodes(i, j, k);
    const double m = k_[b] / f_.viscosity;
    const double r1 = grid_.r(i), r2 = grid_.r(i + 1), rm = 0.5 * (r1 + r2);
    // Radial edges N1-N2, N4-N3, N5-N6, N8-N7: face r = r_m, dtheta/2 x dz/2.
    const double tr = m * rm * 0.5 * dt * 0.5 * dz / (r2 - r1);
    edges_.push_back({nd[0], nd[1], tr});
    edges_.push_back({nd[3], nd[2], tr});
    edges_.push_back({nd[4], nd[5], tr});
    edges_.push_back({nd[7], nd[6], tr});
    // Tangential edges N1-N4, N2-N3, N5-N8, N6-N7: face theta = theta_m, flux (k/mu)(1/r)dP/dtheta.
    const double tt_in = m * std::log(rm / r1) * 0.5 * dz / dt;
    const double tt_out = m * std::log(r2 / rm) * 0.5 * dz / dt;
    edges_.push_back({nd[0], nd[3], tt_in});
    edges_.push_back({nd[1], nd[2], tt_out});
    edges_.push_back({nd[4], nd[7], tt_in});
    edges_.push_back({nd[5], nd[6], tt_out});
    // Vertical edges N1-N5, N2-N6, N3-N7, N4-N8: face z = z_m.
    const double tz_in = m * 0.5 * (rm * rm - r1 * r1) * 0.5 * dt / dz;
    const double tz_out = m * 0.5 * (r2 * r2 - rm * rm) * 0.5 * dt / dz;
    edges_.push_back({nd[0], nd[4], tz_in});
    edges_.push_back({nd[1], nd[5], tz_out});
    edges_.push_back({nd[2], nd[6], tz_out});
    edges_.push_back({nd[3], nd[7], tz_in});
    for (int a = 0; a < 8; ++a)
      storage_[nd[a]] += (phi_[b] * f_.compressibility + skeleton_[b]) * octant_volume_[8 * b + a];
  }
  assembled_ = true;
}

void DarcyFlow::factorise(double inv_dt) {
  const std::size_t nf = free_nodes_.size();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(4 * edges_.size() + nf);
  for (std::size_t f = 0; f < nf; ++f)
    t.emplace_back(f, f, storage_[free_nodes_[f]] * inv_dt);
  for (const Edge& e : edges_) {
    const long ua = unknown_[e.a], ub = unknown_[e.b];
    if (ua >= 0)
      t.emplace_back(ua, ua, e.t);
    if (ub >= 0)
      t.emplace_back(ub, ub, e.t);
    if (ua >= 0 && ub >= 0) {
      t.emplace_back(ua, ub, -e.t);
      t.emplace_back(ub, ua, -e.t);
    }
  }
  Eigen::SparseMatrix<double> a(static_cast<long>(nf), static_cast<long>(nf));
  a.setFromTriplets(t.begin(), t.end());
  solver_.compute(a);
  if (solver_.info() != Eigen::Success)
    throw std::runtime_error("DarcyFlow: factorisation of the flow matrix failed");
  factorised_ = true;
  factor_inv_dt_ = inv_dt;
  ++n_factorisations_;
}

void DarcyFlow::solve(double inv_dt) {
  if (!assembled_)
    assemble();
  const std::size_t nn = grid_.n_nodes();
  // Porosity source per node: Q_n = sum over its octants of d(phi)/dt V (Eq. 3.10, right side).
  std::vector<double> q(nn, 0.0);
  for (std::size_t b = 0; b < grid_.n_blocks(); ++b) {
    if (phi_rate_[b] == 0.0)
      continue;
    const auto [i, j, k] = grid_.block_ijk(b);
    const auto nd = grid_.block_nodes(i, j, k);
    for (int a = 0; a < 8; ++a)
      q[nd[a]] += phi_rate_[b] * octant_volume_[8 * b + a];
  }
  const std::size_t nf = free_nodes_.size();
  if (nf > 0) {
    if (!factorised_ || factor_inv_dt_ != inv_dt)
      factorise(inv_dt);
    // Implicit Euler (Eq. A.4): (S/dt + K) P^{n+1} = S/dt P^n - Q + (Dirichlet terms).
    Eigen::VectorXd rhs(static_cast<long>(nf));
    for (std::size_t f = 0; f < nf; ++f) {
      const std::size_t n = free_nodes_[f];
      rhs[static_cast<long>(f)] = storage_[n] * inv_dt * p_old_[n] - q[n];
    }
    for (const Edge& e : edges_) {
      const long ua = unknown_[e.a], ub = unknown_[e.b];
      if (ua >= 0 && ub < 0)
        rhs[ua] += e.t * p_[e.b];
      else if (ub >= 0 && ua < 0)
        rhs[ub] += e.t * p_[e.a];
    }
    const Eigen::VectorXd x = solver_.solve(rhs);
    for (std::size_t f = 0; f < nf; ++f)
      p_[free_nodes_[f]] = x[static_cast<long>(f)];
  }
  // Outflow through the prescribed nodes from their own balance: the inflow W_n that closes
  // sum_m T (P_m - P_n) + W_n = S dP/dt + Q_n.
  node_out_.assign(nn, 0.0);
  for (std::size_t n = 0; n < nn; ++n)
    if (unknown_[n] < 0)
      node_out_[n] = -(storage_[n] * inv_dt * (p_[n] - p_old_[n]) + q[n]);
  for (const Edge& e : edges_) {
    const double flow_ab = e.t * (p_[e.a] - p_[e.b]);  // from a to b
    if (unknown_[e.a] < 0)
      node_out_[e.a] -= flow_ab;
    if (unknown_[e.b] < 0)
      node_out_[e.b] += flow_ab;
  }
  fluxes_ = BoundaryFluxes{};
  storage_rate_ = 0.0;
  for (std::size_t n = 0; n < nn; ++n) {
    storage_rate_ += storage_[n] * inv_dt * (p_[n] - p_old_[n]);
    switch (face_[n]) {
      case Face::well:
        fluxes_.well += node_out_[n];
        break;
      case Face::outer:
        fluxes_.outer += node_out_[n];
        break;
      case Face::bottom:
        fluxes_.bottom += node_out_[n];
        break;
      case Face::top:
        fluxes_.top += node_out_[n];
        break;
      case Face::none:  // closed faces (dP/dn = 0, Appendix A): nothing crosses them
        break;
    }
  }
}

void DarcyFlow::solve_steady() {
  if (free_nodes_.size() == grid_.n_nodes())
    throw dem::InputError("SPF flow boundaries", "all faces closed",
                          "a steady state needs at least one face with a given pressure");
  p_old_ = p_;
  apply_boundary_values();
  solve(0.0);
}

void DarcyFlow::advance(double dt) {
  if (!(dt > 0.0))
    throw dem::InputError("SPF flow time step", dem::format_number(dt), "> 0 s");
  p_old_ = p_;
  time_ += dt;
  apply_boundary_values();
  solve(1.0 / dt);
}

std::vector<double> DarcyFlow::outer_node_outflow() const {
  std::vector<double> out(grid_.n_theta() * (grid_.n_z() + 1));
  for (std::size_t k = 0; k <= grid_.n_z(); ++k)
    for (std::size_t j = 0; j < grid_.n_theta(); ++j)
      out[k * grid_.n_theta() + j] = node_out_[grid_.node(grid_.n_r(), j, k)];
  return out;
}

double DarcyFlow::porosity_source() const {
  double s = 0.0;
  for (std::size_t b = 0; b < grid_.n_blocks(); ++b)
    s += phi_rate_[b] * grid_.block_volume(b);
  return s;
}

void DarcyFlow::save_checkpoint(dem::SectionWriter& out) const {
  out.write_integers("sizes", {static_cast<std::int64_t>(grid_.n_blocks()),
                               static_cast<std::int64_t>(grid_.n_nodes())});
  out.write_reals("permeability", k_);
  out.write_reals("porosity", phi_);
  out.write_reals("porosity rate", phi_rate_);
  out.write_reals("skeleton compressibility", skeleton_);
  out.write_reals("pressure", p_);
  out.write_reals("previous pressure", p_old_);
  out.write_reals("node outflow", node_out_);
  out.write_reals("clock and boundaries",
                  {time_, well_pressure_, bottom_pressure_, top_pressure_, outer_constant_,
                   fluxes_.well, fluxes_.outer, fluxes_.bottom, fluxes_.top, storage_rate_});
  out.write_integers("outer mode", {static_cast<std::int64_t>(outer_mode_)});
  out.write_reals("outer field", outer_field_);
  std::vector<double> schedule;
  for (const auto& [t, p] : outer_schedule_)
    schedule.insert(schedule.end(), {t, p});
  out.write_reals("outer schedule", schedule);
  out.write_integer("factorisations", n_factorisations_);
}

void DarcyFlow::load_checkpoint(const dem::SectionReader& in) {
  const std::size_t nb = grid_.n_blocks(), nn = grid_.n_nodes();
  const auto sizes = in.read_integers("sizes", 2);
  if (sizes[0] != static_cast<std::int64_t>(nb) || sizes[1] != static_cast<std::int64_t>(nn))
    throw dem::CheckpointError(
        in.where() + ": the checkpoint's flow grid has " + std::to_string(sizes[0]) +
        " blocks and " + std::to_string(sizes[1]) + " nodes, this case's grid " +
        std::to_string(nb) + " blocks and " + std::to_string(nn) + " nodes (SPF/Flow grid)");
  k_ = in.read_reals("permeability", nb);
  phi_ = in.read_reals("porosity", nb);
  phi_rate_ = in.read_reals("porosity rate", nb);
  skeleton_ = in.read_reals("skeleton compressibility", nb);
  p_ = in.read_reals("pressure", nn);
  p_old_ = in.read_reals("previous pressure", nn);
  node_out_ = in.read_reals("node outflow", nn);
  const auto c = in.read_reals("clock and boundaries", 10);
  time_ = c[0];
  well_pressure_ = c[1];
  bottom_pressure_ = c[2];
  top_pressure_ = c[3];
  outer_constant_ = c[4];
  fluxes_ = {c[5], c[6], c[7], c[8]};
  storage_rate_ = c[9];
  const std::int64_t mode = in.read_integer("outer mode");
  if (mode < 0 || mode > static_cast<std::int64_t>(OuterMode::schedule))
    throw dem::CheckpointError(in.where() + "/outer mode " + std::to_string(mode) + " is unknown");
  outer_mode_ = static_cast<OuterMode>(mode);
  outer_field_ = in.read_reals("outer field");
  if (outer_mode_ == OuterMode::field && outer_field_.size() != grid_.n_theta() * (grid_.n_z() + 1))
    throw dem::CheckpointError(in.where() + "/outer field holds " +
                               std::to_string(outer_field_.size()) +
                               " values where n_theta (n_z + 1) were expected");
  const auto schedule = in.read_reals("outer schedule");
  if (schedule.size() % 2 != 0 || (outer_mode_ == OuterMode::schedule && schedule.empty()))
    throw dem::CheckpointError(in.where() + "/outer schedule is not a list of (t, P) pairs");
  outer_schedule_.clear();
  for (std::size_t s = 0; s < schedule.size(); s += 2)
    outer_schedule_.emplace_back(schedule[s], schedule[s + 1]);
  n_factorisations_ = static_cast<int>(in.read_integer("factorisations"));
  assembled_ = false;  // rebuilt from the restored fields at the next solve
  factorised_ = false;
  factor_inv_dt_ = -1.0;
}

}  // namespace sandbridge::spf
