#include "bridge/coupling/flow_participants.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sandbridge::coupling {

namespace {

void require_size(const std::string& owner, const std::string& field,
                  const std::vector<double>& values, std::size_t expected) {
  if (values.size() != expected)
    throw std::invalid_argument(owner + ": field '" + field + "' needs " +
                                std::to_string(expected) + " values, got " +
                                std::to_string(values.size()));
}

}  // namespace

std::vector<std::array<double, 3>> interface_points(const spf::CylindricalGrid& grid) {
  const spf::GridParameters& g = grid.parameters();
  std::vector<std::array<double, 3>> points;
  points.reserve(grid.n_theta());
  for (std::size_t j = 0; j < grid.n_theta(); ++j) {
    const double theta = grid.theta(j);
    points.push_back({g.centre_x + g.outer_radius * std::cos(theta),
                      g.centre_y + g.outer_radius * std::sin(theta), 0.0});
  }
  return points;
}

FarFieldFlow::FarFieldFlow(FemParticipant& far, std::vector<std::array<double, 3>> points)
    : far_(far),
      points_(std::move(points)),
      flux_(points_.size(), 0.0),
      pressure_(points_.size(), 0.0) {}

std::vector<FieldInfo> FarFieldFlow::written_fields() const {
  return {{kInterfacePressure, 1, points_.size()}};
}

std::vector<FieldInfo> FarFieldFlow::read_fields() const {
  return {{kInterfaceFlux, 1, points_.size()}};
}

void FarFieldFlow::initialize() {
  pressure_ = far_.solver().pressure_at(points_);
}

void FarFieldFlow::advance(double /*dt*/) {
  // The far field's outward flux on its inner boundary is the flux into the near field.
  far_.solver().set_boundary_flux_at_points(fem::BoundaryId::interface, points_, flux_);
  far_.solver().solve_steady();
  pressure_ = far_.solver().pressure_at(points_);
}

std::vector<double> FarFieldFlow::field(const std::string& name) const {
  if (name == kInterfacePressure)
    return pressure_;
  if (name == kInterfaceFlux)
    return flux_;
  throw std::invalid_argument(this->name() + " writes no field '" + name + "'");
}

void FarFieldFlow::set_field(const std::string& name, const std::vector<double>& values) {
  if (name != kInterfaceFlux)
    throw std::invalid_argument(this->name() + " reads no field '" + name + "'");
  require_size(this->name(), name, values, points_.size());
  flux_ = values;
}

NearFieldFlow::NearFieldFlow(spf::DarcyFlow& flow)
    : flow_(flow),
      pressure_(flow.grid().n_theta(), flow.parameters().outer_pressure),
      flux_(flow.grid().n_theta(), 0.0) {
  if (flow.parameters().boundaries.outer != spf::FlowBoundary::given_pressure)
    throw std::invalid_argument(
        "the near field's flow grid must carry a given pressure on its outer radius, where the "
        "far field's pressure is handed over");
}

std::vector<FieldInfo> NearFieldFlow::written_fields() const {
  return {{kInterfaceFlux, 1, flux_.size()}};
}

std::vector<FieldInfo> NearFieldFlow::read_fields() const {
  return {{kInterfacePressure, 1, pressure_.size()}};
}

void NearFieldFlow::initialize() {
  flow_.solve_steady();
  read_flux();
}

void NearFieldFlow::advance(double /*dt*/) {
  const spf::CylindricalGrid& grid = flow_.grid();
  std::vector<double> outer(grid.n_theta() * (grid.n_z() + 1));
  for (std::size_t k = 0; k <= grid.n_z(); ++k)
    for (std::size_t j = 0; j < grid.n_theta(); ++j)
      outer[k * grid.n_theta() + j] = pressure_[j];  // plane strain: uniform along the axis
  flow_.set_outer_pressure(std::move(outer));
  flow_.solve_steady();
  read_flux();
}

void NearFieldFlow::read_flux() {
  const spf::CylindricalGrid& grid = flow_.grid();
  const spf::GridParameters& g = grid.parameters();
  const double column_area = g.height * g.outer_radius * grid.d_theta();
  const std::vector<double> outflow = flow_.outer_node_outflow();
  std::fill(flux_.begin(), flux_.end(), 0.0);
  for (std::size_t k = 0; k <= grid.n_z(); ++k)
    for (std::size_t j = 0; j < grid.n_theta(); ++j)
      flux_[j] -= outflow[k * grid.n_theta() + j] / column_area;
}

std::vector<double> NearFieldFlow::field(const std::string& name) const {
  if (name == kInterfaceFlux)
    return flux_;
  if (name == kInterfacePressure)
    return pressure_;
  throw std::invalid_argument(this->name() + " writes no field '" + name + "'");
}

void NearFieldFlow::set_field(const std::string& name, const std::vector<double>& values) {
  if (name != kInterfacePressure)
    throw std::invalid_argument(this->name() + " reads no field '" + name + "'");
  require_size(this->name(), name, values, pressure_.size());
  pressure_ = values;
}

}  // namespace sandbridge::coupling
