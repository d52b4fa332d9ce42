#pragma once
// Parameters of the Biot far field: mesh, material, solver, initial state and boundary conditions.
// Each struct declares its own ParameterHandler subsection (all named "FEM ...") and parses and
// checks it. Stresses and pressures are compression positive, as in the rest of sandbridge.

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace dealii {
class ParameterHandler;
}

namespace sandbridge::fem {

/// Largest drained Poisson's ratio accepted: the skeleton's displacement formulation locks as
/// nu approaches 0.5 (fem/parameters.cc states the measured errors).
inline constexpr double kMaxDrainedPoissonRatio = 0.49;

/// Named boundary ids. The ids are fixed so that output and coupling code can rely on them.
enum class BoundaryId : unsigned int {
  well = 0,        ///< inner radius of an annulus (the wellbore wall in a pure-FEM run)
  outer = 1,       ///< outer radius of an annulus
  symmetry_x = 2,  ///< plane x = 0 of a quarter annulus (normal along x)
  symmetry_y = 3,  ///< plane y = 0 of a quarter annulus (normal along y)
  interface = 4,   ///< inner radius when the annulus is the far field of a hybrid run
  bottom = 5,      ///< lowest plane of the vertical axis (y in 2D, z in 3D)
  top = 6,         ///< highest plane of the vertical axis
  left = 7,        ///< column plane x = 0
  right = 8,       ///< column plane x = width
  front = 9,       ///< 3D column plane y = 0
  back = 10,       ///< 3D column plane y = width
};

/// "well", "outer", "symmetry x", ... for an id.
std::string boundary_name(BoundaryId id);
/// Every boundary name, in id order.
std::vector<std::string> all_boundary_names();

enum class Geometry { annulus, quarter_annulus, column };

struct MeshParameters {
  Geometry geometry = Geometry::quarter_annulus;
  double inner_radius = 0.008;  ///< m
  double outer_radius = 0.08;   ///< m
  unsigned int n_radial_cells = 8;
  unsigned int n_circumferential_cells = 4;  ///< per quarter
  bool geometric_radial_spacing = true;      ///< cell size proportional to r (else uniform)
  bool inner_boundary_is_interface = false;  ///< inner radius gets id 'interface', not 'well'
  double width = 1.0;                        ///< column width, m
  double height = 1.0;                       ///< column height, or 3D annulus thickness, m
  unsigned int n_width_cells = 1;
  unsigned int n_height_cells = 8;
  unsigned int global_refinements = 0;

  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
  /// Throws std::invalid_argument for impossible geometry.
  void check() const;
  /// Boundaries that exist for this geometry in dimension dim.
  std::vector<BoundaryId> boundaries(int dim) const;
};

/// Linear isotropic poroelastic rock with a Newtonian pore fluid.
struct MaterialParameters {
  double youngs_modulus = 6.0e9;  ///< drained, Pa
  double poisson_ratio = 0.2;     ///< drained
  double biot_coefficient = 1.0;
  double biot_modulus = 0.0;          ///< Pa; 0: computed from fluid bulk modulus and porosity
  double fluid_bulk_modulus = 2.2e9;  ///< Pa
  double porosity = 0.25;
  double permeability = 0.6 * 9.869233e-13;  ///< m^2
  double viscosity = 1.0e-3;                 ///< Pa s
  bool plasticity = false;                   ///< Mohr-Coulomb perfect plasticity on sigma'
  double cohesion = 4.3e6;                   ///< Pa
  double friction_angle = 46.5;              ///< degrees
  double dilation_angle = 0.0;               ///< degrees

  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
  void check() const;

  double shear_modulus() const;
  double bulk_modulus() const;
  double lame_lambda() const;
  /// 1/M = phi/K_f + (alpha - phi)(1 - alpha)/K, or 1/biot_modulus when that is given.
  double inverse_biot_modulus() const;
  double undrained_bulk_modulus() const;  ///< K_u = K + alpha^2 M
  double undrained_poisson_ratio() const;
  double skempton_b() const;  ///< B = alpha M / K_u
  double mobility() const;    ///< k / mu
  /// Consolidation coefficient c = (k/mu) M (K + 4G/3) / (K_u + 4G/3). Units: m^2/s.
  double consolidation_coefficient() const;
};

enum class Element { taylor_hood, equal_order };
enum class Mode { steady, transient };
enum class LinearSolver { direct, iterative };
/// Plasticity: Newton on the global residual with the consistent tangent of the return mapping,
/// or the initial-stress (fixed-point) iteration with the elastic matrix and Aitken relaxation.
enum class NonlinearSolver { newton, fixed_point };

struct SolverParameters {
  Element element = Element::taylor_hood;
  Mode mode = Mode::steady;
  double time_step = 1.0;  ///< s
  unsigned int n_time_steps = 1;
  bool undrained_initial_step = true;  ///< transient: start with the instantaneous response
  /// direct: sparse LU (MUMPS through Trilinos Amesos). iterative: flexible GMRES preconditioned by
  /// the block upper triangular [A B; 0 S] with one algebraic multigrid cycle (Trilinos ML) on A,
  /// the elastic block (rigid body modes as near null space), and one on S, the fixed-stress
  /// approximation (1/M + alpha^2/K_s) M_p + dt (k/mu) L_p of the Schur complement.
  LinearSolver linear_solver = LinearSolver::direct;
  double linear_tolerance = 1e-10;  ///< relative residual, iterative solver
  NonlinearSolver nonlinear_solver = NonlinearSolver::newton;  ///< plasticity only
  /// Plasticity. Newton: the displacement residual relative to the one at the start of the
  /// solve; fixed point: the relative change of the iterate.
  double nonlinear_tolerance = 1e-8;
  /// Plasticity: iterations per solve (per load increment); more is a NonlinearSolveError.
  unsigned int max_nonlinear_iterations = 50;
  /// BiotSolver::solve_load_path: smallest increment, as a fraction of one load step, to which a
  /// failed increment is cut by halving; in (0, 1].
  double min_load_step_fraction = 1e-3;

  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
  void check() const;
  /// The four plasticity entries (Nonlinear solver, Nonlinear tolerance, Maximum nonlinear
  /// iterations, Minimum load step fraction) in the current subsection: in "FEM solver" here,
  /// and in a scene's own subsection.
  static void declare_plasticity_entries(dealii::ParameterHandler& prm);
  void parse_plasticity_entries(const dealii::ParameterHandler& prm);
  /// Throws std::invalid_argument naming section/entry for a value out of range.
  void check_plasticity(const std::string& section) const;
};

/// Reference state: total in-situ stresses and pore pressure, compression positive. Displacements
/// are measured from this state, so they come from drilling and drawdown only.
struct InitialState {
  double sigma_H = 0.0;        ///< along x, Pa
  double sigma_h = 0.0;        ///< along y, Pa
  double sigma_v = 0.0;        ///< along z, Pa
  double pore_pressure = 0.0;  ///< Pa

  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
};

/// Volume sources: a body force f in the momentum balance (e.g. the rock's weight) and a fluid
/// source q in the mass balance, div(sigma' - alpha p I) + f = 0 and
/// (1/M) dp/dt + alpha d(eps_v)/dt - div((k/mu) grad p) = q.
struct SourceParameters {
  std::array<double, 3> body_force{{0.0, 0.0, 0.0}};  ///< f, N/m^3
  double fluid_source = 0.0;  ///< q, volume of fluid injected per volume and time, 1/s

  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
};

enum class MechanicalType {
  free,           ///< total traction zero
  normal_stress,  ///< total traction -value n (a fluid or platen pressure, compression positive)
  in_situ,        ///< total traction equal to the in-situ stress times n (far field)
  traction,       ///< total traction vector given by 'vector' (Pa) or by 'traction_function'
  fixed,          ///< u = 0
  roller,         ///< normal displacement zero on an axis-aligned boundary
  displacement,   ///< displacement component 'component' = value (m)
  rigid_platen,   ///< equal displacement along the normal, total normal force 'value' (N/m or N)
};

enum class HydraulicType {
  no_flux,   ///< default on every boundary
  pressure,  ///< p = value (Pa)
  flux,      ///< outward Darcy flux = value (m/s)
};

using VectorFunction = std::function<std::array<double, 3>(const std::array<double, 3>& x)>;
using ScalarFunction = std::function<double(const std::array<double, 3>& x)>;

struct MechanicalCondition {
  BoundaryId boundary = BoundaryId::outer;
  MechanicalType type = MechanicalType::free;
  double value = 0.0;
  unsigned int component = 0;
  std::array<double, 3> vector{{0.0, 0.0, 0.0}};
  VectorFunction traction_function;  ///< overrides 'vector' when set (programmatic use only)
  /// normal_stress: the compression-positive normal stress (Pa) at a boundary point, overriding
  /// 'value' when set; the total traction is -normal_stress_function(x) n (programmatic use only,
  /// e.g. the fluid pressure of a near field pushing on the interface).
  ScalarFunction normal_stress_function;
};

struct HydraulicCondition {
  BoundaryId boundary = BoundaryId::outer;
  HydraulicType type = HydraulicType::no_flux;
  double value = 0.0;
  /// flux: the outward Darcy flux q_n = -(k/mu) grad p . n (m/s, outward positive) at a boundary
  /// point, overriding 'value' when set (programmatic use only). It enters the mass balance as
  /// the Neumann term  int_G q_n w dA  of its weak form.
  ScalarFunction flux_function;
};

struct BoundaryConditions {
  std::vector<MechanicalCondition> mechanical;
  std::vector<HydraulicCondition> hydraulic;
  /// A full 2D annulus loaded by tractions and point forces only (the far field of a hybrid run)
  /// has rigid translations and a rotation: holds u_y at the outer points of angle 0 and 180
  /// degrees and u_x at 90 degrees, which removes them and carries no load when the loads are in
  /// balance. Programmatic use only (annulus, dim 2).
  bool pin_rigid_body_modes = false;

  static void declare_parameters(dealii::ParameterHandler& prm);
  /// Parses "well: normal stress 5e6; outer: in-situ; symmetry x: roller" and
  /// "well: pressure 0; outer: pressure 1e7".
  void parse_parameters(const dealii::ParameterHandler& prm);
  static std::vector<MechanicalCondition> parse_mechanical(const std::string& text);
  static std::vector<HydraulicCondition> parse_hydraulic(const std::string& text);
  /// Throws when a condition names a boundary that the mesh does not have.
  void check(const MeshParameters& mesh, int dim) const;
};

struct BiotParameters {
  MeshParameters mesh;
  MaterialParameters material;
  SolverParameters solver;
  InitialState initial;
  BoundaryConditions boundary;
  SourceParameters sources;

  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
  void check(int dim) const;
};

/// The message every rejected parameter carries:
/// parameter 'Section/name' = 'value' is not allowed: <what is allowed>
std::string not_allowed(const std::string& section_and_name, const std::string& value,
                        const std::string& allowed);

}  // namespace sandbridge::fem
