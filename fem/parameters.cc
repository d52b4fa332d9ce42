#include "fem/parameters.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/utilities.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sandbridge::fem {

namespace {

std::string to_string(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void require(bool condition, const std::string& section_and_name, const std::string& value,
             const std::string& allowed) {
  if (!condition) {
    throw std::invalid_argument(not_allowed(section_and_name, value, allowed));
  }
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\n");
  if (begin == std::string::npos) {
    return "";
  }
  const auto end = s.find_last_not_of(" \t\n");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> split(const std::string& s, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, separator)) {
    part = trim(part);
    if (!part.empty()) {
      parts.push_back(part);
    }
  }
  return parts;
}

const char* const kMechanicalEntry = "FEM boundary conditions/Mechanical";
const char* const kHydraulicEntry = "FEM boundary conditions/Hydraulic";

BoundaryId boundary_from_name(const std::string& name, const std::string& entry,
                              const std::string& text) {
  const auto names = all_boundary_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      return static_cast<BoundaryId>(i);
    }
  }
  std::string allowed = "unknown boundary '" + name + "'; boundaries are";
  for (const auto& n : names) {
    allowed += " '" + n + "'";
  }
  throw std::invalid_argument(not_allowed(entry, text, allowed));
}

/// Splits "name: keyword words numbers" into the boundary, the keyword and the numbers.
void split_condition(const std::string& item, const std::string& entry, const std::string& text,
                     std::string& boundary, std::string& keyword, std::vector<double>& numbers) {
  const auto colon = item.find(':');
  require(colon != std::string::npos, entry, text,
          "each condition reads '<boundary>: <type> [values]', separated by ';'");
  boundary = trim(item.substr(0, colon));
  std::istringstream in(item.substr(colon + 1));
  std::string word;
  keyword.clear();
  numbers.clear();
  while (in >> word) {
    char* end = nullptr;
    const double number = std::strtod(word.c_str(), &end);
    if (end != word.c_str() && *end == '\0') {
      numbers.push_back(number);
    } else {
      require(numbers.empty(), entry, text, "numbers come after the condition type");
      keyword += (keyword.empty() ? "" : " ") + word;
    }
  }
}

}  // namespace

std::string not_allowed(const std::string& section_and_name, const std::string& value,
                        const std::string& allowed) {
  return "parameter '" + section_and_name + "' = '" + value + "' is not allowed: " + allowed;
}

std::string boundary_name(BoundaryId id) {
  return all_boundary_names().at(static_cast<unsigned int>(id));
}

std::vector<std::string> all_boundary_names() {
  return {"well", "outer", "symmetry x", "symmetry y", "interface", "bottom",
          "top",  "left",  "right",      "front",      "back"};
}

// ---- Mesh -----------------------------------------------------------------------------------

void MeshParameters::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::Selection;
  prm.enter_subsection("FEM mesh");
  prm.declare_entry("Geometry", "quarter annulus", Selection("annulus|quarter annulus|column"),
                    "Shape of the domain: a full annulus around the well, a quarter annulus with "
                    "symmetry planes x = 0 and y = 0, or a rectangular column for 1D tests.");
  prm.declare_entry("Inner radius", "0.008", Double(0.),
                    "Radius of the wellbore, or of the inner edge of the overlap band in a hybrid "
                    "run. Units: m.");
  prm.declare_entry("Outer radius", "0.08", Double(0.),
                    "Radius of the outer boundary of the annulus. Units: m.");
  prm.declare_entry("Radial cells", "8", Integer(1, 4096),
                    "Number of cells across the annulus before global refinement. Units: 1.");
  prm.declare_entry(
      "Circumferential cells", "4", Integer(1, 4096),
      "Number of cells along each quarter circle before global refinement. Units: 1.");
  prm.declare_entry("Geometric radial spacing", "true", Bool(),
                    "Grade the radial cell size in proportion to the radius (fine at the well), "
                    "else uniform. Units: 1.");
  prm.declare_entry("Inner boundary is interface", "false", Bool(),
                    "Give the inner radius the boundary name 'interface' (hybrid run) instead of "
                    "'well'. Units: 1.");
  prm.declare_entry("Width", "1", Double(0.), "Width of the column. Units: m.");
  prm.declare_entry("Height", "1", Double(0.),
                    "Height of the column, or thickness of a 3D annulus along z. Units: m.");
  prm.declare_entry("Width cells", "1", Integer(1, 4096),
                    "Number of column cells across the width before refinement. Units: 1.");
  prm.declare_entry("Height cells", "8", Integer(1, 4096),
                    "Number of cells along the height (column, or 3D annulus thickness) before "
                    "refinement. Units: 1.");
  prm.declare_entry("Global refinements", "0", Integer(0, 10),
                    "Number of uniform refinements of the initial mesh. Units: 1.");
  prm.leave_subsection();
}

void MeshParameters::parse_parameters(const dealii::ParameterHandler& prm) {
  auto& p = const_cast<dealii::ParameterHandler&>(prm);
  p.enter_subsection("FEM mesh");
  const std::string g = p.get("Geometry");
  geometry = g == "annulus" ? Geometry::annulus
                            : (g == "column" ? Geometry::column : Geometry::quarter_annulus);
  inner_radius = p.get_double("Inner radius");
  outer_radius = p.get_double("Outer radius");
  n_radial_cells = static_cast<unsigned int>(p.get_integer("Radial cells"));
  n_circumferential_cells = static_cast<unsigned int>(p.get_integer("Circumferential cells"));
  geometric_radial_spacing = p.get_bool("Geometric radial spacing");
  inner_boundary_is_interface = p.get_bool("Inner boundary is interface");
  width = p.get_double("Width");
  height = p.get_double("Height");
  n_width_cells = static_cast<unsigned int>(p.get_integer("Width cells"));
  n_height_cells = static_cast<unsigned int>(p.get_integer("Height cells"));
  global_refinements = static_cast<unsigned int>(p.get_integer("Global refinements"));
  p.leave_subsection();
  check();
}

void MeshParameters::check() const {
  if (geometry == Geometry::column) {
    require(width > 0.0, "FEM mesh/Width", to_string(width), "the width must be positive");
    require(height > 0.0, "FEM mesh/Height", to_string(height), "the height must be positive");
    return;
  }
  require(inner_radius > 0.0, "FEM mesh/Inner radius", to_string(inner_radius),
          "the inner radius must be positive");
  require(
      inner_radius < outer_radius, "FEM mesh/Inner radius", to_string(inner_radius),
      "the inner radius must be smaller than the outer radius (" + to_string(outer_radius) + ")");
  require(height > 0.0, "FEM mesh/Height", to_string(height), "the height must be positive");
}

std::vector<BoundaryId> MeshParameters::boundaries(int dim) const {
  std::vector<BoundaryId> ids;
  if (geometry == Geometry::column) {
    ids = {BoundaryId::bottom, BoundaryId::top, BoundaryId::left, BoundaryId::right};
    if (dim == 3) {
      ids.push_back(BoundaryId::front);
      ids.push_back(BoundaryId::back);
    }
    return ids;
  }
  ids = {inner_boundary_is_interface ? BoundaryId::interface : BoundaryId::well, BoundaryId::outer};
  if (geometry == Geometry::quarter_annulus) {
    ids.push_back(BoundaryId::symmetry_x);
    ids.push_back(BoundaryId::symmetry_y);
  }
  if (dim == 3) {
    ids.push_back(BoundaryId::bottom);
    ids.push_back(BoundaryId::top);
  }
  return ids;
}

// ---- Material -------------------------------------------------------------------------------

void MaterialParameters::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Double;
  prm.enter_subsection("FEM material");
  prm.declare_entry("Young's modulus", "6e9", Double(0.),
                    "Drained Young's modulus of the rock skeleton. Units: Pa.");
  prm.declare_entry("Poisson's ratio", "0.2", Double(-1., 1.),
                    "Drained Poisson's ratio of the rock skeleton, at most 0.49. Units: 1.");
  prm.declare_entry("Biot coefficient", "1", Double(0., 1.),
                    "Biot effective stress coefficient alpha. Units: 1.");
  prm.declare_entry("Biot modulus", "0", Double(0.),
                    "Biot modulus M; 0 computes it from the fluid bulk modulus and the porosity. "
                    "Units: Pa.");
  prm.declare_entry("Fluid bulk modulus", "2.2e9", Double(0.),
                    "Bulk modulus of the pore fluid. Units: Pa.");
  prm.declare_entry("Porosity", "0.25", Double(0., 1.), "Porosity of the rock. Units: 1.");
  prm.declare_entry("Permeability", "5.9215e-13", Double(0.),
                    "Intrinsic permeability of the rock (0.6 D by default). Units: m^2.");
  prm.declare_entry("Viscosity", "1e-3", Double(0.),
                    "Dynamic viscosity of the pore fluid. Units: Pa s.");
  prm.declare_entry("Mohr-Coulomb plasticity", "false", dealii::Patterns::Bool(),
                    "Perfectly plastic Mohr-Coulomb skeleton on the effective stress, else linear "
                    "elastic. Units: 1.");
  prm.declare_entry("Cohesion", "4.3e6", Double(0.), "Mohr-Coulomb cohesion c. Units: Pa.");
  prm.declare_entry("Friction angle", "46.5", Double(0., 90.),
                    "Mohr-Coulomb friction angle phi. Units: degrees.");
  prm.declare_entry("Dilation angle", "0", Double(0., 90.),
                    "Dilation angle psi of the plastic flow, at most phi (psi = phi is "
                    "associated). Units: degrees.");
  prm.leave_subsection();
}

void MaterialParameters::parse_parameters(const dealii::ParameterHandler& prm) {
  auto& p = const_cast<dealii::ParameterHandler&>(prm);
  p.enter_subsection("FEM material");
  youngs_modulus = p.get_double("Young's modulus");
  poisson_ratio = p.get_double("Poisson's ratio");
  biot_coefficient = p.get_double("Biot coefficient");
  biot_modulus = p.get_double("Biot modulus");
  fluid_bulk_modulus = p.get_double("Fluid bulk modulus");
  porosity = p.get_double("Porosity");
  permeability = p.get_double("Permeability");
  viscosity = p.get_double("Viscosity");
  plasticity = p.get_bool("Mohr-Coulomb plasticity");
  cohesion = p.get_double("Cohesion");
  friction_angle = p.get_double("Friction angle");
  dilation_angle = p.get_double("Dilation angle");
  p.leave_subsection();
  check();
}

void MaterialParameters::check() const {
  require(youngs_modulus > 0.0, "FEM material/Young's modulus", to_string(youngs_modulus),
          "Young's modulus must be positive");
  // The skeleton's displacement formulation locks as nu -> 0.5: the wellbore's stresses are off
  // the closed form by 0.7 % at nu = 0.45, 3.4 % at 0.49 and 34 % at 0.499 (fem-wellbore).
  require(poisson_ratio > -1.0 && poisson_ratio <= kMaxDrainedPoissonRatio,
          "FEM material/Poisson's ratio", to_string(poisson_ratio),
          "Poisson's ratio must lie in (-1, 0.49]: the displacement formulation locks as it "
          "approaches 0.5 (3.4 % error at 0.49, 34 % at 0.499)");
  require(biot_coefficient >= 0.0 && biot_coefficient <= 1.0, "FEM material/Biot coefficient",
          to_string(biot_coefficient), "the Biot coefficient must lie in [0, 1]");
  require(permeability > 0.0, "FEM material/Permeability", to_string(permeability),
          "the permeability must be positive");
  require(viscosity > 0.0, "FEM material/Viscosity", to_string(viscosity),
          "the viscosity must be positive");
  if (plasticity) {
    require(friction_angle > 0.0 && friction_angle < 90.0, "FEM material/Friction angle",
            to_string(friction_angle), "the friction angle must lie in (0, 90) degrees");
    require(dilation_angle >= 0.0 && dilation_angle <= friction_angle,
            "FEM material/Dilation angle", to_string(dilation_angle),
            "the dilation angle must lie in [0, friction angle]");
    require(cohesion >= 0.0, "FEM material/Cohesion", to_string(cohesion),
            "the cohesion must not be negative");
  }
  if (biot_modulus <= 0.0) {
    require(fluid_bulk_modulus > 0.0, "FEM material/Fluid bulk modulus",
            to_string(fluid_bulk_modulus),
            "the fluid bulk modulus must be positive when the Biot modulus is 0");
    require(porosity > 0.0 && porosity < 1.0, "FEM material/Porosity", to_string(porosity),
            "the porosity must lie in (0, 1) when the Biot modulus is 0");
    require(biot_coefficient >= porosity, "FEM material/Biot coefficient",
            to_string(biot_coefficient), "alpha must not be below the porosity");
  }
}

double MaterialParameters::shear_modulus() const {
  return youngs_modulus / (2.0 * (1.0 + poisson_ratio));
}
double MaterialParameters::bulk_modulus() const {
  return youngs_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio));
}
double MaterialParameters::lame_lambda() const {
  return bulk_modulus() - 2.0 / 3.0 * shear_modulus();
}
double MaterialParameters::inverse_biot_modulus() const {
  if (biot_modulus > 0.0) {
    return 1.0 / biot_modulus;
  }
  return porosity / fluid_bulk_modulus +
         (biot_coefficient - porosity) * (1.0 - biot_coefficient) / bulk_modulus();
}
double MaterialParameters::undrained_bulk_modulus() const {
  const double inv_m = inverse_biot_modulus();
  if (inv_m <= 0.0) {
    return INFINITY;
  }
  return bulk_modulus() + biot_coefficient * biot_coefficient / inv_m;
}
double MaterialParameters::undrained_poisson_ratio() const {
  const double ku = undrained_bulk_modulus();
  const double g = shear_modulus();
  if (!std::isfinite(ku)) {
    return 0.5;
  }
  return (3.0 * ku - 2.0 * g) / (2.0 * (3.0 * ku + g));
}
double MaterialParameters::skempton_b() const {
  const double inv_m = inverse_biot_modulus();
  const double k = bulk_modulus();
  return biot_coefficient / (biot_coefficient * biot_coefficient + k * inv_m);
}
double MaterialParameters::mobility() const {
  return permeability / viscosity;
}
double MaterialParameters::consolidation_coefficient() const {
  const double a = biot_coefficient;
  const double oedometric = bulk_modulus() + 4.0 / 3.0 * shear_modulus();
  // c = kappa M L / (L + alpha^2 M) = kappa L / (L/M + alpha^2), L = K + 4G/3.
  return mobility() * oedometric / (oedometric * inverse_biot_modulus() + a * a);
}

// ---- Solver ---------------------------------------------------------------------------------

void SolverParameters::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::Selection;
  prm.enter_subsection("FEM solver");
  prm.declare_entry("Element", "Taylor-Hood", Selection("Taylor-Hood|Q1/Q1"),
                    "Finite element pair: Taylor-Hood (Q2 displacement, Q1 pressure, inf-sup "
                    "stable) or equal-order Q1/Q1 (unstable near the undrained limit).");
  prm.declare_entry("Mode", "steady", Selection("steady|transient"),
                    "Solve for the drained steady state, or march in time with implicit Euler.");
  prm.declare_entry("Time step", "1", Double(0.), "Implicit Euler time step. Units: s.");
  prm.declare_entry("Number of time steps", "1", Integer(0, 1000000),
                    "Number of implicit Euler steps in transient mode. Units: 1.");
  prm.declare_entry("Undrained initial step", "true", Bool(),
                    "In transient mode, start with the instantaneous undrained response to the "
                    "loading. Units: 1.");
  prm.declare_entry("Linear solver", "direct", Selection("direct|iterative"),
                    "Sparse direct LU, or flexible GMRES with a block upper triangular "
                    "preconditioner: one algebraic multigrid cycle on the displacement block "
                    "(rigid body modes as near null space) and one on the fixed-stress "
                    "approximation of the pressure Schur complement.");
  prm.declare_entry("Linear tolerance", "1e-10", Double(0.),
                    "Iterative solver: relative residual at which FGMRES stops. Units: 1.");
  declare_plasticity_entries(prm);
  prm.leave_subsection();
}

void SolverParameters::declare_plasticity_entries(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::Selection;
  prm.declare_entry("Nonlinear solver", "Newton", Selection("Newton|fixed point"),
                    "Plasticity: Newton on the global residual with the consistent tangent of "
                    "the Mohr-Coulomb return mapping, or the initial-stress (fixed-point) "
                    "iteration with the elastic matrix and Aitken relaxation, which converges "
                    "linearly and needs a cap in the thousands.");
  prm.declare_entry("Nonlinear tolerance", "1e-8", Double(1e-14, 1e-2),
                    "Plasticity: Newton stops when the displacement residual has fallen by this "
                    "factor from its value at the start of the load increment (or to the linear "
                    "solver's rounding level); the fixed point when the relative change of the "
                    "solution falls below this. Units: 1.");
  prm.declare_entry("Maximum nonlinear iterations", "50", Integer(1, 1000000),
                    "Plasticity: iteration limit per load increment; an increment that reaches "
                    "it or diverges is cut (Minimum load step fraction). Units: 1.");
  prm.declare_entry("Minimum load step fraction", "1e-3", Double(1e-9, 1.),
                    "Plasticity: a load increment that fails is halved and retried while it stays "
                    "at least this fraction of one load step; below it the run stops, naming "
                    "the load level. 1: no cutting. Units: 1.");
}

void SolverParameters::parse_plasticity_entries(const dealii::ParameterHandler& prm) {
  auto& p = const_cast<dealii::ParameterHandler&>(prm);
  nonlinear_solver = p.get("Nonlinear solver") == "fixed point" ? NonlinearSolver::fixed_point
                                                                : NonlinearSolver::newton;
  nonlinear_tolerance = p.get_double("Nonlinear tolerance");
  max_nonlinear_iterations =
      static_cast<unsigned int>(p.get_integer("Maximum nonlinear iterations"));
  min_load_step_fraction = p.get_double("Minimum load step fraction");
}

void SolverParameters::parse_parameters(const dealii::ParameterHandler& prm) {
  auto& p = const_cast<dealii::ParameterHandler&>(prm);
  p.enter_subsection("FEM solver");
  element = p.get("Element") == "Q1/Q1" ? Element::equal_order : Element::taylor_hood;
  mode = p.get("Mode") == "transient" ? Mode::transient : Mode::steady;
  time_step = p.get_double("Time step");
  n_time_steps = static_cast<unsigned int>(p.get_integer("Number of time steps"));
  undrained_initial_step = p.get_bool("Undrained initial step");
  linear_solver =
      p.get("Linear solver") == "iterative" ? LinearSolver::iterative : LinearSolver::direct;
  linear_tolerance = p.get_double("Linear tolerance");
  parse_plasticity_entries(p);
  p.leave_subsection();
  check();
}

void SolverParameters::check() const {
  require(time_step > 0.0, "FEM solver/Time step", to_string(time_step),
          "the time step must be positive");
  require(linear_tolerance > 0.0, "FEM solver/Linear tolerance", to_string(linear_tolerance),
          "the tolerance must be positive");
  check_plasticity("FEM solver");
}

void SolverParameters::check_plasticity(const std::string& section) const {
  require(nonlinear_tolerance > 0.0 && nonlinear_tolerance < 1.0, section + "/Nonlinear tolerance",
          to_string(nonlinear_tolerance), "a tolerance in (0, 1)");
  require(max_nonlinear_iterations >= 1, section + "/Maximum nonlinear iterations",
          std::to_string(max_nonlinear_iterations), "at least 1");
  require(min_load_step_fraction > 0.0 && min_load_step_fraction <= 1.0,
          section + "/Minimum load step fraction", to_string(min_load_step_fraction),
          "a fraction in (0, 1]");
}

// ---- Initial state --------------------------------------------------------------------------

void InitialState::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Double;
  prm.enter_subsection("FEM initial state");
  prm.declare_entry("Maximum horizontal stress", "0", Double(),
                    "Total in-situ stress sigma_H along x, compression positive. Units: Pa.");
  prm.declare_entry("Minimum horizontal stress", "0", Double(),
                    "Total in-situ stress sigma_h along y, compression positive. Units: Pa.");
  prm.declare_entry("Vertical stress", "0", Double(),
                    "Total in-situ stress sigma_v along z, compression positive. Units: Pa.");
  prm.declare_entry("Pore pressure", "0", Double(),
                    "Initial (reservoir) pore pressure p0. Units: Pa.");
  prm.leave_subsection();
}

void InitialState::parse_parameters(const dealii::ParameterHandler& prm) {
  auto& p = const_cast<dealii::ParameterHandler&>(prm);
  p.enter_subsection("FEM initial state");
  sigma_H = p.get_double("Maximum horizontal stress");
  sigma_h = p.get_double("Minimum horizontal stress");
  sigma_v = p.get_double("Vertical stress");
  pore_pressure = p.get_double("Pore pressure");
  p.leave_subsection();
}

// ---- Volume sources ---------------------------------------------------------------------------

void SourceParameters::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Double;
  using dealii::Patterns::List;
  prm.enter_subsection("FEM sources");
  prm.declare_entry("Body force", "0, 0, 0", List(Double(), 3, 3),
                    "Body force f (x, y, z) in the momentum balance, e.g. (0, -rho g, 0) for the "
                    "weight of a 2D column. Units: N/m^3.");
  prm.declare_entry("Fluid source", "0", Double(),
                    "Fluid source q in the mass balance: volume injected per volume and time "
                    "(negative: extraction). Units: 1/s.");
  prm.leave_subsection();
}

void SourceParameters::parse_parameters(const dealii::ParameterHandler& prm) {
  auto& p = const_cast<dealii::ParameterHandler&>(prm);
  p.enter_subsection("FEM sources");
  const auto items = dealii::Utilities::split_string_list(p.get("Body force"));
  for (std::size_t d = 0; d < 3; ++d)
    body_force[d] = dealii::Utilities::string_to_double(items.at(d));
  fluid_source = p.get_double("Fluid source");
  p.leave_subsection();
}

// ---- Boundary conditions --------------------------------------------------------------------

void BoundaryConditions::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Anything;
  prm.enter_subsection("FEM boundary conditions");
  prm.declare_entry(
      "Mechanical", "well: normal stress 0; outer: in-situ; symmetry x: roller; symmetry y: roller",
      Anything(),
      "Mechanical conditions '<boundary>: <type> [values]' separated by ';'. Types: free, "
      "normal stress <Pa>, in-situ, traction <Pa> <Pa> [<Pa>], fixed, roller, displacement "
      "<component> <m>, rigid platen <N/m>. Unlisted boundaries are free.");
  prm.declare_entry("Hydraulic", "well: pressure 0; outer: pressure 0", Anything(),
                    "Flow conditions '<boundary>: <type> [value]' separated by ';'. Types: "
                    "pressure <Pa>, flux <m/s> (outward Darcy flux), no flux. Unlisted boundaries "
                    "have no flux.");
  prm.leave_subsection();
}

std::vector<MechanicalCondition> BoundaryConditions::parse_mechanical(const std::string& text) {
  std::vector<MechanicalCondition> out;
  for (const auto& item : split(text, ';')) {
    std::string boundary, keyword;
    std::vector<double> numbers;
    split_condition(item, kMechanicalEntry, text, boundary, keyword, numbers);
    MechanicalCondition c;
    c.boundary = boundary_from_name(boundary, kMechanicalEntry, text);
    auto expect = [&](std::size_t min_n, std::size_t max_n) {
      require(numbers.size() >= min_n && numbers.size() <= max_n, kMechanicalEntry, text,
              "'" + keyword + "' on '" + boundary + "' takes " + std::to_string(min_n) +
                  (max_n > min_n ? "-" + std::to_string(max_n) : std::string()) + " numbers");
    };
    if (keyword == "free") {
      c.type = MechanicalType::free;
      expect(0, 0);
    } else if (keyword == "normal stress") {
      c.type = MechanicalType::normal_stress;
      expect(1, 1);
      c.value = numbers[0];
    } else if (keyword == "in-situ") {
      c.type = MechanicalType::in_situ;
      expect(0, 0);
    } else if (keyword == "traction") {
      c.type = MechanicalType::traction;
      expect(2, 3);
      for (std::size_t i = 0; i < numbers.size(); ++i) {
        c.vector[i] = numbers[i];
      }
    } else if (keyword == "fixed") {
      c.type = MechanicalType::fixed;
      expect(0, 0);
    } else if (keyword == "roller") {
      c.type = MechanicalType::roller;
      expect(0, 0);
    } else if (keyword == "displacement") {
      c.type = MechanicalType::displacement;
      expect(2, 2);
      require(numbers[0] == 0.0 || numbers[0] == 1.0 || numbers[0] == 2.0, kMechanicalEntry, text,
              "the displacement component is 0, 1 or 2");
      c.component = static_cast<unsigned int>(numbers[0]);
      c.value = numbers[1];
    } else if (keyword == "rigid platen") {
      c.type = MechanicalType::rigid_platen;
      expect(1, 1);
      c.value = numbers[0];
    } else {
      throw std::invalid_argument(
          not_allowed(kMechanicalEntry, text,
                      "unknown condition '" + keyword +
                          "'; types are free, normal stress, in-situ, traction, fixed, roller, "
                          "displacement, rigid platen"));
    }
    out.push_back(c);
  }
  return out;
}

std::vector<HydraulicCondition> BoundaryConditions::parse_hydraulic(const std::string& text) {
  std::vector<HydraulicCondition> out;
  for (const auto& item : split(text, ';')) {
    std::string boundary, keyword;
    std::vector<double> numbers;
    split_condition(item, kHydraulicEntry, text, boundary, keyword, numbers);
    HydraulicCondition c;
    c.boundary = boundary_from_name(boundary, kHydraulicEntry, text);
    if (keyword == "pressure" && numbers.size() == 1) {
      c.type = HydraulicType::pressure;
      c.value = numbers[0];
    } else if (keyword == "flux" && numbers.size() == 1) {
      c.type = HydraulicType::flux;
      c.value = numbers[0];
    } else if (keyword == "no flux" && numbers.empty()) {
      c.type = HydraulicType::no_flux;
    } else {
      throw std::invalid_argument(
          not_allowed(kHydraulicEntry, text,
                      "condition '" + item + "'; types are pressure <Pa>, flux <m/s>, no flux"));
    }
    out.push_back(c);
  }
  return out;
}

void BoundaryConditions::parse_parameters(const dealii::ParameterHandler& prm) {
  auto& p = const_cast<dealii::ParameterHandler&>(prm);
  p.enter_subsection("FEM boundary conditions");
  mechanical = parse_mechanical(p.get("Mechanical"));
  hydraulic = parse_hydraulic(p.get("Hydraulic"));
  p.leave_subsection();
}

void BoundaryConditions::check(const MeshParameters& mesh, int dim) const {
  const auto present = mesh.boundaries(dim);
  auto check_one = [&](BoundaryId id, const char* entry) {
    for (const auto b : present) {
      if (b == id) {
        return;
      }
    }
    std::string allowed =
        "boundary '" + boundary_name(id) + "' does not exist on this mesh; it has";
    for (const auto b : present) {
      allowed += " '" + boundary_name(b) + "'";
    }
    throw std::invalid_argument(not_allowed(entry, boundary_name(id), allowed));
  };
  for (const auto& c : mechanical) {
    check_one(c.boundary, kMechanicalEntry);
    if (c.type == MechanicalType::displacement) {
      require(c.component < static_cast<unsigned int>(dim), kMechanicalEntry,
              std::to_string(c.component), "the displacement component must be below dim");
    }
  }
  for (const auto& c : hydraulic) {
    check_one(c.boundary, kHydraulicEntry);
  }
}

// ---- All ------------------------------------------------------------------------------------

void BiotParameters::declare_parameters(dealii::ParameterHandler& prm) {
  MeshParameters::declare_parameters(prm);
  MaterialParameters::declare_parameters(prm);
  SolverParameters::declare_parameters(prm);
  InitialState::declare_parameters(prm);
  BoundaryConditions::declare_parameters(prm);
  SourceParameters::declare_parameters(prm);
}

void BiotParameters::parse_parameters(const dealii::ParameterHandler& prm) {
  mesh.parse_parameters(prm);
  material.parse_parameters(prm);
  solver.parse_parameters(prm);
  initial.parse_parameters(prm);
  boundary.parse_parameters(prm);
  sources.parse_parameters(prm);
}

void BiotParameters::check(int dim) const {
  mesh.check();
  material.check();
  solver.check();
  boundary.check(mesh, dim);
}

}  // namespace sandbridge::fem
