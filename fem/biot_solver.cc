#include "fem/biot_solver.h"

#include <deal.II/base/function.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/vector_tools.h>

#include <Epetra_MultiVector.h>
#include <mpi.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "fem/material/linear_poroelastic.h"
#include "fem/material/mohr_coulomb.h"

namespace sandbridge::fem {

using namespace dealii;

namespace {

/// Axis of the outward normal on an axis-aligned named boundary, or -1.
int normal_axis(BoundaryId id, int dim) {
  switch (id) {
    case BoundaryId::symmetry_x:
    case BoundaryId::left:
    case BoundaryId::right:
      return 0;
    case BoundaryId::symmetry_y:
    case BoundaryId::front:
    case BoundaryId::back:
      return 1;
    case BoundaryId::bottom:
    case BoundaryId::top:
      return dim - 1;
    default:
      return -1;
  }
}

/// Sign of the outward normal along normal_axis.
double normal_sign(BoundaryId id) {
  switch (id) {
    case BoundaryId::right:
    case BoundaryId::back:
    case BoundaryId::top:
      return 1.0;
    default:
      return -1.0;
  }
}

template <int dim>
std::array<double, 3> to_array(const Point<dim>& p) {
  std::array<double, 3> a{{0.0, 0.0, 0.0}};
  for (int d = 0; d < dim; ++d) {
    a[d] = p[d];
  }
  return a;
}

/// Trilinos needs MPI. A program that did not initialise it (a test, a serial tool) gets it
/// initialised here and finalised at exit.
void ensure_mpi_initialized() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    MPI_Init(nullptr, nullptr);
    std::atexit([] {
      int finalized = 0;
      MPI_Finalized(&finalized);
      if (!finalized) {
        MPI_Finalize();
      }
    });
  }
}

/// Copies rows and columns [begin, end) of m into a new matrix.
void extract_block(const SparseMatrix<double>& m, types::global_dof_index begin,
                   types::global_dof_index end, SparsityPattern& sp, SparseMatrix<double>& out) {
  const auto n = end - begin;
  DynamicSparsityPattern dsp(n, n);
  for (auto i = begin; i < end; ++i) {
    for (auto it = m.begin(i); it != m.end(i); ++it) {
      if (it->column() >= begin && it->column() < end) {
        dsp.add(i - begin, it->column() - begin);
      }
    }
  }
  sp.copy_from(dsp);
  out.reinit(sp);
  for (auto i = begin; i < end; ++i) {
    for (auto it = m.begin(i); it != m.end(i); ++it) {
      if (it->column() >= begin && it->column() < end) {
        out.set(i - begin, it->column() - begin, it->value());
      }
    }
  }
}

/// D A D for the Krylov solver: the scaled system has O(1) rows in both equations.
class ScaledOperator {
 public:
  ScaledOperator(const SparseMatrix<double>& a, const Vector<double>& d) : a_(a), d_(d) {}
  void vmult(Vector<double>& dst, const Vector<double>& src) const {
    Vector<double> tmp(src);
    tmp.scale(d_);
    a_.vmult(dst, tmp);
    dst.scale(d_);
  }

 private:
  const SparseMatrix<double>& a_;
  const Vector<double>& d_;
};

/// (D P D)^(-1) with the block upper triangular P = [A_uu  A_up; 0  S]: one AMG cycle on the
/// elastic block A_uu and one on the fixed-stress approximation S of the (positive) Schur
/// complement. With exact block solves, P^(-1) K differs from the identity only through S minus
/// the true Schur complement, so the Krylov count does not grow with the mesh once the AMG cycles
/// are mesh independent.
class BlockPreconditioner {
 public:
  BlockPreconditioner(const SparseMatrix<double>& system,
                      const TrilinosWrappers::PreconditionAMG& amg_u,
                      const TrilinosWrappers::PreconditionAMG& amg_p, std::size_t n_u,
                      const Vector<double>& d)
      : system_(system), amg_u_(amg_u), amg_p_(amg_p), n_u_(n_u), d_(d) {}
  void vmult(Vector<double>& dst, const Vector<double>& src) const {
    const std::size_t n = src.size(), n_p = n - n_u_;
    Vector<double> su(n_u_), sp(n_p), yu(n_u_), yp(n_p);
    for (std::size_t i = 0; i < n_p; ++i) {
      sp[i] = src[n_u_ + i] / d_[n_u_ + i];
    }
    amg_p_.vmult(yp, sp);
    // r_u - A_up y_p, with A_up applied through the full system matrix.
    Vector<double> x(n), ax(n);
    for (std::size_t i = 0; i < n_p; ++i) {
      x[n_u_ + i] = yp[i];
    }
    system_.vmult(ax, x);
    for (std::size_t i = 0; i < n_u_; ++i) {
      su[i] = src[i] / d_[i] - ax[i];
    }
    amg_u_.vmult(yu, su);
    for (std::size_t i = 0; i < n_u_; ++i) {
      dst[i] = yu[i] / d_[i];
    }
    for (std::size_t i = 0; i < n_p; ++i) {
      dst[n_u_ + i] = yp[i] / d_[n_u_ + i];
    }
  }

 private:
  const SparseMatrix<double>& system_;
  const TrilinosWrappers::PreconditionAMG& amg_u_;
  const TrilinosWrappers::PreconditionAMG& amg_p_;
  std::size_t n_u_;
  const Vector<double>& d_;
};

/// Radial node positions from r_in to r_out.
std::vector<double> radial_nodes(const MeshParameters& m) {
  std::vector<double> r(m.n_radial_cells + 1);
  for (unsigned int i = 0; i <= m.n_radial_cells; ++i) {
    const double s = static_cast<double>(i) / m.n_radial_cells;
    r[i] = m.geometric_radial_spacing
               ? m.inner_radius * std::pow(m.outer_radius / m.inner_radius, s)
               : m.inner_radius + s * (m.outer_radius - m.inner_radius);
  }
  r.back() = m.outer_radius;
  return r;
}

void make_annulus_2d(const MeshParameters& m, Triangulation<2>& tria) {
  const bool full = m.geometry == Geometry::annulus;
  const auto r = radial_nodes(m);
  const unsigned int n_r = m.n_radial_cells;
  const unsigned int n_t = m.n_circumferential_cells * (full ? 4 : 1);
  const unsigned int n_t_nodes = full ? n_t : n_t + 1;
  const double dtheta = (full ? 2.0 * M_PI : 0.5 * M_PI) / n_t;
  std::vector<Point<2>> vertices;
  for (unsigned int j = 0; j < n_t_nodes; ++j) {
    for (unsigned int i = 0; i <= n_r; ++i) {
      double theta = j * dtheta;
      double c = std::cos(theta), s = std::sin(theta);
      if (!full && j == n_t) {
        c = 0.0;
        s = 1.0;
      }
      vertices.emplace_back(r[i] * c, r[i] * s);
    }
  }
  auto vertex = [&](unsigned int i, unsigned int j) { return (j % n_t_nodes) * (n_r + 1) + i; };
  std::vector<CellData<2>> cells;
  for (unsigned int j = 0; j < n_t; ++j) {
    for (unsigned int i = 0; i < n_r; ++i) {
      CellData<2> cell;
      cell.vertices = {vertex(i, j), vertex(i + 1, j), vertex(i, j + 1), vertex(i + 1, j + 1)};
      cells.push_back(cell);
    }
  }
  tria.create_triangulation(vertices, cells, SubCellData());
}

template <int dim>
void set_boundary_ids(const MeshParameters& m, Triangulation<dim>& tria) {
  const double scale =
      m.geometry == Geometry::column ? std::max(m.width, m.height) : m.outer_radius;
  const double tol = 1e-8 * scale;
  const double top = m.height;
  for (const auto& cell : tria.active_cell_iterators()) {
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) {
        continue;
      }
      const Point<dim> c = cell->face(f)->center();
      BoundaryId id;
      if (m.geometry == Geometry::column) {
        const double v = c[dim - 1];
        if (std::abs(v) < tol) {
          id = BoundaryId::bottom;
        } else if (std::abs(v - top) < tol) {
          id = BoundaryId::top;
        } else if (std::abs(c[0]) < tol) {
          id = BoundaryId::left;
        } else if (std::abs(c[0] - m.width) < tol) {
          id = BoundaryId::right;
        } else if (std::abs(c[1]) < tol) {
          id = BoundaryId::front;
        } else {
          id = BoundaryId::back;
        }
      } else {
        const double radius = std::hypot(c[0], c[1]);
        if (dim == 3 && std::abs(c[dim - 1]) < tol) {
          id = BoundaryId::bottom;
        } else if (dim == 3 && std::abs(c[dim - 1] - top) < tol) {
          id = BoundaryId::top;
        } else if (m.geometry == Geometry::quarter_annulus && std::abs(c[0]) < tol) {
          id = BoundaryId::symmetry_x;
        } else if (m.geometry == Geometry::quarter_annulus && std::abs(c[1]) < tol) {
          id = BoundaryId::symmetry_y;
        } else if (radius < 0.5 * (m.inner_radius + m.outer_radius)) {
          id = m.inner_boundary_is_interface ? BoundaryId::interface : BoundaryId::well;
        } else {
          id = BoundaryId::outer;
        }
      }
      cell->face(f)->set_boundary_id(static_cast<types::boundary_id>(id));
    }
  }
}

template <int dim>
void make_mesh(const MeshParameters& m, Triangulation<dim>& tria);

template <>
void make_mesh<2>(const MeshParameters& m, Triangulation<2>& tria) {
  if (m.geometry == Geometry::column) {
    GridGenerator::subdivided_hyper_rectangle(tria, {m.n_width_cells, m.n_height_cells},
                                              Point<2>(0.0, 0.0), Point<2>(m.width, m.height));
  } else {
    make_annulus_2d(m, tria);
    tria.set_all_manifold_ids(0);
    tria.set_manifold(0, SphericalManifold<2>(Point<2>()));
  }
  set_boundary_ids(m, tria);
  tria.refine_global(m.global_refinements);
}

template <>
void make_mesh<3>(const MeshParameters& m, Triangulation<3>& tria) {
  if (m.geometry == Geometry::column) {
    GridGenerator::subdivided_hyper_rectangle(
        tria, {m.n_width_cells, m.n_width_cells, m.n_height_cells}, Point<3>(0.0, 0.0, 0.0),
        Point<3>(m.width, m.width, m.height));
  } else {
    Triangulation<2> flat;
    make_annulus_2d(m, flat);
    GridGenerator::extrude_triangulation(flat, m.n_height_cells + 1, m.height, tria);
    tria.set_all_manifold_ids(0);
    tria.set_manifold(0, CylindricalManifold<3>(2));
  }
  set_boundary_ids(m, tria);
  tria.refine_global(m.global_refinements);
}

/// Total stress (tension positive) from strain and pressure; zz is filled in 2D plane strain.
struct StressState {
  double s[3][3];
};

/// tau = C : eps_p (Pa, tension positive, Voigt xx yy zz xy xz yz) is subtracted when given.
template <int dim>
StressState total_stress(const Tensor<2, dim>& grad_u, double p, const MaterialParameters& mat,
                         const InitialState& init, const Voigt* tau = nullptr) {
  const double lambda = mat.lame_lambda();
  const double shear = mat.shear_modulus();
  const double alpha = mat.biot_coefficient;
  double trace = 0.0;
  for (int d = 0; d < dim; ++d) {
    trace += grad_u[d][d];
  }
  StressState st{};
  const double s0[3] = {-init.sigma_H, -init.sigma_h, -init.sigma_v};
  const double dp = p - init.pore_pressure;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double eps = 0.0;
      if (i < dim && j < dim) {
        eps = 0.5 * (grad_u[i][j] + grad_u[j][i]);
      }
      st.s[i][j] = 2.0 * shear * eps;
      if (i == j) {
        st.s[i][j] += s0[i] + lambda * trace - alpha * dp;
      }
    }
  }
  if (tau != nullptr) {
    const int ij[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (int k = 0; k < 6; ++k) {
      st.s[ij[k][0]][ij[k][1]] -= (*tau)[k];
      if (k >= 3) {
        st.s[ij[k][1]][ij[k][0]] -= (*tau)[k];
      }
    }
  }
  return st;
}

MohrCoulombProperties mohr_coulomb_properties(const MaterialParameters& mat) {
  MohrCoulombProperties m;
  m.bulk_modulus = mat.bulk_modulus();
  m.shear_modulus = mat.shear_modulus();
  m.cohesion = mat.cohesion;
  m.friction_angle = mat.friction_angle * M_PI / 180.0;
  m.dilation_angle = mat.dilation_angle * M_PI / 180.0;
  return m;
}

/// Effective in-situ stress sigma_0 + alpha p0 I, tension positive.
Voigt effective_in_situ(const MaterialParameters& mat, const InitialState& init) {
  const double ap = mat.biot_coefficient * init.pore_pressure;
  return {{-init.sigma_H + ap, -init.sigma_h + ap, -init.sigma_v + ap, 0.0, 0.0, 0.0}};
}

/// sigma_0' + C : eps for a 3D strain in Voigt order (tensor shear components).
Voigt elastic_trial(const Voigt& s0_eff, const Voigt& eps, double lambda, double shear) {
  const double tr = eps[0] + eps[1] + eps[2];
  Voigt out;
  for (int k = 0; k < 6; ++k) {
    out[k] = s0_eff[k] + 2.0 * shear * eps[k] + (k < 3 ? lambda * tr : 0.0);
  }
  return out;
}

template <int dim>
Voigt strain_voigt(const SymmetricTensor<2, dim>& e) {
  Voigt v{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  v[0] = e[0][0];
  v[1] = e[1][1];
  v[3] = e[0][1];
  if (dim == 3) {
    v[2] = e[dim - 1][dim - 1];
    v[4] = e[0][dim - 1];
    v[5] = e[1][dim - 1];
  }
  return v;
}

/// Compression-positive Voigt arrays (xx yy zz xy xz yz): total and effective (sigma - alpha p).
void to_voigt(const StressState& st, double p, double alpha, std::array<double, 6>& total,
              std::array<double, 6>& effective) {
  const int ij[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 6; ++k) {
    total[k] = -st.s[ij[k][0]][ij[k][1]];
    effective[k] = total[k] - (k < 3 ? alpha * p : 0.0);
  }
}

template <int dim>
class StressPostprocessor : public DataPostprocessor<dim> {
 public:
  StressPostprocessor(const MaterialParameters& mat, const InitialState& init,
                      const std::vector<Voigt>* cell_tau)
      : mat_(mat), init_(init), cell_tau_(cell_tau) {}

  std::vector<std::string> get_names() const override {
    std::vector<std::string> names;
    for (const std::string kind : {"total_stress_", "effective_stress_"}) {
      for (const std::string c : {"xx", "yy", "zz", "xy", "xz", "yz"}) {
        names.push_back(kind + c);
      }
    }
    return names;
  }
  std::vector<DataComponentInterpretation::DataComponentInterpretation>
  get_data_component_interpretation() const override {
    return std::vector<DataComponentInterpretation::DataComponentInterpretation>(
        12, DataComponentInterpretation::component_is_scalar);
  }
  UpdateFlags get_needed_update_flags() const override { return update_values | update_gradients; }

  void evaluate_vector_field(const DataPostprocessorInputs::Vector<dim>& inputs,
                             std::vector<Vector<double>>& computed) const override {
    const Voigt* tau = nullptr;
    if (cell_tau_ != nullptr) {
      tau = &(*cell_tau_)[inputs.template get_cell<dim>()->active_cell_index()];
    }
    for (std::size_t q = 0; q < inputs.solution_values.size(); ++q) {
      Tensor<2, dim> grad_u;
      for (int d = 0; d < dim; ++d) {
        grad_u[d] = inputs.solution_gradients[q][d];
      }
      const double p = inputs.solution_values[q][dim];
      std::array<double, 6> total, effective;
      to_voigt(total_stress<dim>(grad_u, p, mat_, init_, tau), p, mat_.biot_coefficient, total,
               effective);
      for (int k = 0; k < 6; ++k) {
        computed[q][k] = total[k];
        computed[q][6 + k] = effective[k];
      }
    }
  }

 private:
  MaterialParameters mat_;
  InitialState init_;
  const std::vector<Voigt>* cell_tau_;
};

}  // namespace

template <int dim>
struct BiotSolver<dim>::Impl {
  BiotParameters prm;
  Triangulation<dim> tria;
  std::unique_ptr<MappingQ<dim>> mapping;
  std::unique_ptr<FESystem<dim>> fe;
  DoFHandler<dim> dof_handler;
  unsigned int degree_u = 2;
  std::size_t n_u = 0;
  AffineConstraints<double> constraints;
  SparsityPattern sparsity;
  SparseMatrix<double> matrix;
  Vector<double> rhs, solution, old_solution;
  SparseDirectUMFPACK direct;
  SparseMatrix<double> precond_matrix;  ///< iterative: block diagonal [A 0; 0 S]
  std::unique_ptr<TrilinosWrappers::PreconditionAMG> amg_u, amg_p;
  SparsityPattern sparsity_u, sparsity_p;
  SparseMatrix<double> block_u, block_p;                  ///< diagonal blocks of precond_matrix
  TrilinosWrappers::SparseMatrix trilinos_u, trilinos_p;  ///< the same, for the AMG set-up
  std::vector<double> rigid_body_modes;  ///< near null space of A_uu, mode-major, n_u each
  Vector<double> scaling;                ///< D = diag(P)^(-1/2), balances the two equations
  SolveStatistics stats;
  bool factorized = false;
  std::array<double, 3> matrix_key{{-1.0, -1.0, -1.0}};
  /// Rigid platens: master dof and the normal force on it.
  std::vector<std::pair<types::global_dof_index, double>> platen_forces;
  Vector<double> point_force_rhs;  ///< empty when no point forces are set
  double time = 0.0;
  double last_dt = 0.0;  ///< 0 after a steady or undrained solve
  /// Plasticity: tau = C : eps_p at every quadrature point (cell-major), committed and current.
  unsigned int n_q_cell = 0;
  std::vector<Voigt> tau_committed, tau_iter;
  unsigned int last_iterations = 0;
  mutable std::unique_ptr<GridTools::Cache<dim>> cache;

  explicit Impl(BiotParameters p) : prm(std::move(p)) {}

  void setup();
  void setup_constraints();
  void assemble(double c_storage, double c_coupling, double c_flow);
  void solve_linear();
  void initialize_elasticity_amg();
  void step(double c_storage, double c_coupling, double c_flow);
};

template <int dim>
void BiotSolver<dim>::Impl::setup() {
  make_mesh<dim>(prm.mesh, tria);
  degree_u = prm.solver.element == Element::taylor_hood ? 2 : 1;
  mapping = std::make_unique<MappingQ<dim>>(prm.mesh.geometry == Geometry::column ? 1 : 2);
  fe = std::make_unique<FESystem<dim>>(FE_Q<dim>(degree_u), dim, FE_Q<dim>(1), 1);
  dof_handler.reinit(tria);
  dof_handler.distribute_dofs(*fe);
  // No bandwidth renumbering: the displacement dofs of one support point stay consecutive, as
  // the elasticity AMG expects (initialize_elasticity_amg).
  std::vector<unsigned int> block_component(dim + 1, 0);
  block_component[dim] = 1;
  DoFRenumbering::component_wise(dof_handler, block_component);
  const auto per_block = DoFTools::count_dofs_per_fe_block(dof_handler, block_component);
  n_u = per_block[0];

  solution.reinit(dof_handler.n_dofs());
  old_solution.reinit(dof_handler.n_dofs());
  rhs.reinit(dof_handler.n_dofs());
  const FEValuesExtractors::Scalar pressure(dim);
  const IndexSet p_dofs = DoFTools::extract_dofs(dof_handler, fe->component_mask(pressure));
  for (const auto i : p_dofs) {
    solution[i] = prm.initial.pore_pressure;
  }
  old_solution = solution;
  n_q_cell = QGauss<dim>(degree_u + 1).size();
  if (prm.material.plasticity) {
    tau_committed.assign(tria.n_active_cells() * n_q_cell, Voigt{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}});
    tau_iter = tau_committed;
  }
  setup_constraints();
}

template <int dim>
void BiotSolver<dim>::Impl::setup_constraints() {
  constraints.clear();
  const FEValuesExtractors::Vector displacement(0);
  const FEValuesExtractors::Scalar pressure(dim);
  const ComponentMask u_mask = fe->component_mask(displacement);
  const ComponentMask p_mask = fe->component_mask(pressure);
  const std::string mech_entry = "FEM boundary conditions/Mechanical";
  platen_forces.clear();

  for (const auto& c : prm.boundary.mechanical) {
    const auto id = static_cast<types::boundary_id>(c.boundary);
    const int axis = normal_axis(c.boundary, dim);
    if ((c.type == MechanicalType::roller || c.type == MechanicalType::rigid_platen) && axis < 0) {
      throw std::invalid_argument(not_allowed(mech_entry, boundary_name(c.boundary),
                                              "roller and rigid platen need a plane boundary "
                                              "(symmetry, column sides, bottom or top)"));
    }
    if (c.type == MechanicalType::fixed) {
      VectorTools::interpolate_boundary_values(
          *mapping, dof_handler, id, Functions::ZeroFunction<dim>(dim + 1), constraints, u_mask);
    } else if (c.type == MechanicalType::roller || c.type == MechanicalType::displacement) {
      const unsigned int comp =
          c.type == MechanicalType::roller ? static_cast<unsigned int>(axis) : c.component;
      std::vector<double> values(dim + 1, 0.0);
      values[comp] = c.type == MechanicalType::roller ? 0.0 : c.value;
      std::vector<bool> mask(dim + 1, false);
      mask[comp] = true;
      VectorTools::interpolate_boundary_values(*mapping, dof_handler, id,
                                               Functions::ConstantFunction<dim>(values),
                                               constraints, ComponentMask(mask));
    }
  }
  for (const auto& c : prm.boundary.hydraulic) {
    if (c.type == HydraulicType::pressure) {
      std::vector<double> values(dim + 1, 0.0);
      values[dim] = c.value;
      VectorTools::interpolate_boundary_values(
          *mapping, dof_handler, static_cast<types::boundary_id>(c.boundary),
          Functions::ConstantFunction<dim>(values), constraints, p_mask);
    }
  }
  // Rigid platens last: every normal displacement on the platen follows one master dof.
  for (const auto& c : prm.boundary.mechanical) {
    if (c.type != MechanicalType::rigid_platen) {
      continue;
    }
    const int axis = normal_axis(c.boundary, dim);
    std::vector<bool> mask(dim + 1, false);
    mask[axis] = true;
    const IndexSet dofs = DoFTools::extract_boundary_dofs(
        dof_handler, ComponentMask(mask), {static_cast<types::boundary_id>(c.boundary)});
    types::global_dof_index master = numbers::invalid_dof_index;
    for (const auto i : dofs) {
      if (constraints.is_constrained(i)) {
        continue;
      }
      if (master == numbers::invalid_dof_index) {
        master = i;
        continue;
      }
      constraints.add_line(i);
      constraints.add_entry(i, master, 1.0);
    }
    if (master != numbers::invalid_dof_index) {
      // Compression positive: the force pushes against the outward normal.
      platen_forces.emplace_back(master, -c.value * normal_sign(c.boundary));
    }
  }
  constraints.close();

  DynamicSparsityPattern dsp(dof_handler.n_dofs());
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  sparsity.copy_from(dsp);
  matrix.reinit(sparsity);
  if (prm.solver.linear_solver == LinearSolver::iterative) {
    precond_matrix.reinit(sparsity);
  }
  factorized = false;
}

template <int dim>
void BiotSolver<dim>::Impl::assemble(double c_storage, double c_coupling, double c_flow) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::array<double, 3> key{{c_storage, c_coupling, c_flow}};
  const bool assemble_matrix = !factorized || key != matrix_key;
  const bool iterative = prm.solver.linear_solver == LinearSolver::iterative;
  if (assemble_matrix) {
    matrix = 0.0;
    if (iterative) {
      precond_matrix = 0.0;
    }
  }
  FullMatrix<double> cell_precond(fe->n_dofs_per_cell(), fe->n_dofs_per_cell());
  rhs = 0.0;
  const QGauss<dim> quadrature(degree_u + 1);
  const QGauss<dim - 1> face_quadrature(degree_u + 1);
  FEValues<dim> fe_values(*mapping, *fe, quadrature,
                          update_values | update_gradients | update_JxW_values);
  FEFaceValues<dim> fe_face_values(
      *mapping, *fe, face_quadrature,
      update_values | update_normal_vectors | update_quadrature_points | update_JxW_values);
  const unsigned int dofs_per_cell = fe->n_dofs_per_cell();
  const unsigned int n_q = quadrature.size();
  const unsigned int n_fq = face_quadrature.size();
  FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
  Vector<double> cell_rhs(dofs_per_cell);
  std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);

  std::vector<SymmetricTensor<2, dim>> eps(dofs_per_cell);
  std::vector<double> div(dofs_per_cell), phi_p(dofs_per_cell);
  std::vector<Tensor<1, dim>> grad_p(dofs_per_cell);
  std::vector<double> old_div(n_q), old_p(n_q);
  std::vector<SymmetricTensor<2, dim>> eps_now(n_q);
  const bool plastic = prm.material.plasticity;
  const MohrCoulombProperties mc = mohr_coulomb_properties(prm.material);
  const Voigt s0_eff = effective_in_situ(prm.material, prm.initial);
  PoroelasticCoefficients coef;
  evaluate_linear_poroelastic(prm.material, n_q, coef);

  SymmetricTensor<2, dim> sigma0;
  const double s0[3] = {-prm.initial.sigma_H, -prm.initial.sigma_h, -prm.initial.sigma_v};
  for (int d = 0; d < dim; ++d) {
    sigma0[d][d] = s0[d];
  }
  const double p0 = prm.initial.pore_pressure;

  for (const auto& cell : dof_handler.active_cell_iterators()) {
    fe_values.reinit(cell);
    cell_matrix = 0.0;
    cell_precond = 0.0;
    cell_rhs = 0.0;
    fe_values[u_ex].get_function_divergences(old_solution, old_div);
    fe_values[p_ex].get_function_values(old_solution, old_p);
    if (plastic) {
      fe_values[u_ex].get_function_symmetric_gradients(solution, eps_now);
    }
    for (unsigned int q = 0; q < n_q; ++q) {
      // Plasticity (initial-stress iteration): the plastic stress tau = C : eps_p of the current
      // iterate enters the right-hand side; the matrix stays elastic.
      SymmetricTensor<2, dim> tau_q;
      if (plastic) {
        const std::size_t idx = cell->active_cell_index() * n_q + q;
        const Voigt trial_total = elastic_trial(s0_eff, strain_voigt<dim>(eps_now[q]),
                                                coef.lame_lambda[q], coef.shear_modulus[q]);
        Voigt trial = trial_total;
        for (int c = 0; c < 6; ++c) {
          trial[c] -= tau_committed[idx][c];
        }
        bool yielded = false;
        const Voigt ret = mohr_coulomb_return(trial, mc, yielded);
        Voigt& tau = tau_iter[idx];
        for (int c = 0; c < 6; ++c) {
          tau[c] = trial_total[c] - ret[c];
        }
        tau_q[0][0] = tau[0];
        tau_q[1][1] = tau[1];
        tau_q[0][1] = tau[3];
        if (dim == 3) {
          tau_q[dim - 1][dim - 1] = tau[2];
          tau_q[0][dim - 1] = tau[4];
          tau_q[1][dim - 1] = tau[5];
        }
      }
      for (unsigned int k = 0; k < dofs_per_cell; ++k) {
        eps[k] = fe_values[u_ex].symmetric_gradient(k, q);
        div[k] = fe_values[u_ex].divergence(k, q);
        phi_p[k] = fe_values[p_ex].value(k, q);
        grad_p[k] = fe_values[p_ex].gradient(k, q);
      }
      const double lambda = coef.lame_lambda[q];
      const double two_g = 2.0 * coef.shear_modulus[q];
      const double alpha = coef.biot_coefficient[q];
      const double storage = c_storage * coef.inverse_biot_modulus[q];
      const double coupling = c_coupling * alpha;
      const double flow = c_flow * coef.mobility[q];
      const double jxw = fe_values.JxW(q);
      for (unsigned int i = 0; i < dofs_per_cell; ++i) {
        // The cell matrix is needed even when the global matrix is kept: inhomogeneous
        // constraints enter the right-hand side through it.
        for (unsigned int j = 0; j < dofs_per_cell; ++j) {
          // The mass balance enters with a positive pressure block (its sign flipped), so that
          // the Schur complement and its fixed-stress approximation are positive definite.
          cell_matrix(i, j) += (two_g * (eps[i] * eps[j]) + lambda * div[i] * div[j] -
                                alpha * div[i] * phi_p[j] + coupling * phi_p[i] * div[j] +
                                storage * phi_p[i] * phi_p[j] + flow * (grad_p[i] * grad_p[j])) *
                               jxw;
        }
        if (iterative && assemble_matrix) {
          // Fixed-stress Schur complement: storage plus alpha^2/(lambda + 2G/dim).
          const double fixed_stress =
              storage + coupling * alpha / (lambda + two_g / static_cast<double>(dim));
          for (unsigned int j = 0; j < dofs_per_cell; ++j) {
            cell_precond(i, j) +=
                (two_g * (eps[i] * eps[j]) + lambda * div[i] * div[j] +
                 fixed_stress * phi_p[i] * phi_p[j] + flow * (grad_p[i] * grad_p[j])) *
                jxw;
          }
        }
        cell_rhs(i) += (-(sigma0 * eps[i]) + (tau_q * eps[i]) - alpha * p0 * div[i] +
                        coupling * old_div[q] * phi_p[i] + storage * old_p[q] * phi_p[i]) *
                       jxw;
      }
    }
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) {
        continue;
      }
      const auto bid = static_cast<BoundaryId>(cell->face(f)->boundary_id());
      for (const auto& c : prm.boundary.mechanical) {
        if (c.boundary != bid ||
            (c.type != MechanicalType::normal_stress && c.type != MechanicalType::in_situ &&
             c.type != MechanicalType::traction)) {
          continue;
        }
        fe_face_values.reinit(cell, f);
        for (unsigned int q = 0; q < n_fq; ++q) {
          const Tensor<1, dim> n = fe_face_values.normal_vector(q);
          Tensor<1, dim> t;
          if (c.type == MechanicalType::normal_stress) {
            t = -c.value * n;
          } else if (c.type == MechanicalType::in_situ) {
            t = sigma0 * n;
          } else if (c.traction_function) {
            const auto v = c.traction_function(to_array(fe_face_values.quadrature_point(q)));
            for (int d = 0; d < dim; ++d) {
              t[d] = v[d];
            }
          } else {
            for (int d = 0; d < dim; ++d) {
              t[d] = c.vector[d];
            }
          }
          for (unsigned int i = 0; i < dofs_per_cell; ++i) {
            cell_rhs(i) += (t * fe_face_values[u_ex].value(i, q)) * fe_face_values.JxW(q);
          }
        }
      }
      for (const auto& c : prm.boundary.hydraulic) {
        if (c.boundary != bid || c.type != HydraulicType::flux) {
          continue;
        }
        fe_face_values.reinit(cell, f);
        for (unsigned int q = 0; q < n_fq; ++q) {
          for (unsigned int i = 0; i < dofs_per_cell; ++i) {
            cell_rhs(i) -=
                c_flow * c.value * fe_face_values[p_ex].value(i, q) * fe_face_values.JxW(q);
          }
        }
      }
    }
    cell->get_dof_indices(dof_indices);
    if (assemble_matrix) {
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dof_indices, matrix, rhs);
      if (iterative) {
        constraints.distribute_local_to_global(cell_precond, dof_indices, precond_matrix);
      }
    } else {
      constraints.distribute_local_to_global(cell_rhs, dof_indices, rhs, cell_matrix);
    }
  }
  for (const auto& [dof, force] : platen_forces) {
    rhs[dof] += force;
  }
  if (point_force_rhs.size() == rhs.size()) {
    Vector<double> f(point_force_rhs);
    constraints.condense(f);
    rhs += f;
  }
  if (assemble_matrix) {
    matrix_key = key;
    factorized = false;
  }
  stats.assemble_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int dim>
void BiotSolver<dim>::Impl::initialize_elasticity_amg() {
  // Smoothed aggregation for elasticity needs the rigid body modes as its near null space:
  // dim translations and dim (dim - 1) / 2 rotations about the origin. The translations alone
  // (deal.II's constant modes) leave the rotations to be resolved by the smoother, and the cycle
  // then degrades as the mesh is refined. The displacement dofs of one support point are
  // consecutive (x, y[, z]), which "PDE equations" = dim relies on to amalgamate them into nodes.
  const unsigned int n_modes = dim == 2 ? 3 : 6;
  rigid_body_modes.assign(n_modes * n_u, 0.0);
  std::map<types::global_dof_index, Point<dim>> support;
  DoFTools::map_dofs_to_support_points(*mapping, dof_handler, support);
  std::vector<IndexSet> component_dofs;
  for (int d = 0; d < dim; ++d) {
    component_dofs.push_back(
        DoFTools::extract_dofs(dof_handler, fe->component_mask(FEValuesExtractors::Scalar(d))));
  }
  for (int d = 0; d < dim; ++d) {
    for (const auto i : component_dofs[d]) {
      const Point<dim>& x = support.at(i);
      rigid_body_modes[d * n_u + i] = 1.0;
      // Rotation about axis (a, b): u_a = -x_b, u_b = x_a.
      const int pairs[3][2] = {{0, 1}, {1, 2}, {0, 2}};
      const unsigned int n_rot = dim == 2 ? 1 : 3;
      for (unsigned int r = 0; r < n_rot; ++r) {
        const int a = pairs[r][0], b = pairs[r][1];
        double value = 0.0;
        if (d == a) {
          value = -x[b];
        } else if (d == b) {
          value = x[a];
        }
        rigid_body_modes[(dim + r) * n_u + i] = value;
      }
    }
  }
  TrilinosWrappers::PreconditionAMG::AdditionalData data;
  data.elliptic = true;
  data.higher_order_elements = degree_u > 1;
  data.smoother_sweeps = 2;
  // Aggregate along every matrix connection: on the radially graded annulus a positive drop
  // threshold removes the weak tangential couplings of the stretched cells, and the count grew
  // from 20 to 37 over three refinements (bench fem); with 0 it stays at 21-25.
  data.aggregation_threshold = 0.0;
  Teuchos::ParameterList list;
  std::unique_ptr<Epetra_MultiVector> unused_modes;
  data.set_parameters(list, unused_modes, trilinos_u);
  list.set("PDE equations", dim);
  list.set("null space: type", "pre-computed");
  list.set("null space: dimension", static_cast<int>(n_modes));
  list.set("null space: vectors", rigid_body_modes.data());
  amg_u = std::make_unique<TrilinosWrappers::PreconditionAMG>();
  amg_u->initialize(trilinos_u, list);
}

template <int dim>
void BiotSolver<dim>::Impl::solve_linear() {
  const auto t0 = std::chrono::steady_clock::now();
  if (prm.solver.linear_solver == LinearSolver::direct) {
    if (!factorized) {
      direct.initialize(matrix);
      factorized = true;
    }
    direct.vmult(solution, rhs);
  } else {
    if (!factorized) {
      ensure_mpi_initialized();
      const auto n = dof_handler.n_dofs();
      scaling.reinit(n);
      for (types::global_dof_index i = 0; i < n; ++i) {
        scaling[i] = 1.0 / std::sqrt(std::abs(precond_matrix.diag_element(i)));
      }
      extract_block(precond_matrix, 0, n_u, sparsity_u, block_u);
      extract_block(precond_matrix, n_u, n, sparsity_p, block_p);
      trilinos_u.reinit(block_u);
      trilinos_p.reinit(block_p);
      initialize_elasticity_amg();
      TrilinosWrappers::PreconditionAMG::AdditionalData data_p;
      data_p.elliptic = true;
      data_p.smoother_sweeps = 2;
      data_p.aggregation_threshold = 0.02;
      amg_p = std::make_unique<TrilinosWrappers::PreconditionAMG>();
      amg_p->initialize(trilinos_p, data_p);
      factorized = true;
    }
    // Solve (D A D) y = D b, x = D y: the residual of both equations counts equally.
    Vector<double> b_scaled(rhs), y(solution);
    b_scaled.scale(scaling);
    for (std::size_t i = 0; i < y.size(); ++i) {
      y[i] /= scaling[i];
    }
    const ScaledOperator op(matrix, scaling);
    const BlockPreconditioner prec(matrix, *amg_u, *amg_p, n_u, scaling);
    SolverControl control(10000, prm.solver.linear_tolerance * b_scaled.l2_norm());
    // Flexible GMRES: the preconditioner contains a matrix product and two AMG cycles, and FGMRES
    // stays correct should any of them vary between applications.
    SolverFGMRES<Vector<double>> gmres(control, SolverFGMRES<Vector<double>>::AdditionalData(200));
    gmres.solve(op, y, b_scaled, prec);
    y.scale(scaling);
    solution = y;
    stats.linear_iterations += control.last_step();
  }
  constraints.distribute(solution);
  stats.solve_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int dim>
void BiotSolver<dim>::Impl::step(double c_storage, double c_coupling, double c_flow) {
  stats = SolveStatistics();
  old_solution = solution;
  if (!prm.material.plasticity) {
    assemble(c_storage, c_coupling, c_flow);
    solve_linear();
    last_iterations = 1;
    return;
  }
  // Fixed-point (initial stress) iteration with Aitken relaxation on the displacement block.
  Vector<double> x = solution, r(solution.size()), r_prev(solution.size());
  double omega = 1.0;
  const auto& s = prm.solver;
  for (unsigned int it = 0; it < s.max_nonlinear_iterations; ++it) {
    solution = x;
    assemble(c_storage, c_coupling, c_flow);
    solve_linear();
    r = solution;
    r -= x;
    if (it > 0) {
      double num = 0.0, den = 0.0;
      for (std::size_t i = 0; i < n_u; ++i) {
        const double d = r[i] - r_prev[i];
        num += r_prev[i] * d;
        den += d * d;
      }
      if (den > 0.0) {
        omega = std::clamp(-omega * num / den, 0.05, 5.0);
      }
    }
    double step_norm = 0.0, total_norm = 0.0;
    for (std::size_t i = 0; i < solution.size(); ++i) {
      x[i] += omega * r[i];
    }
    for (std::size_t i = 0; i < n_u; ++i) {
      step_norm += omega * omega * r[i] * r[i];
      total_norm += (x[i] - old_solution[i]) * (x[i] - old_solution[i]);
    }
    r_prev = r;
    last_iterations = it + 1;
    if (std::sqrt(step_norm) <= s.nonlinear_tolerance * std::sqrt(total_norm) ||
        total_norm == 0.0) {
      // Plastic stress of the accepted iterate.
      solution = x;
      assemble(c_storage, c_coupling, c_flow);
      solution = x;
      tau_committed = tau_iter;
      return;
    }
  }
  throw std::runtime_error("FEM: Mohr-Coulomb iteration did not converge in " +
                           std::to_string(s.max_nonlinear_iterations) + " iterations");
}

// ---- Public interface -----------------------------------------------------------------------

template <int dim>
BiotSolver<dim>::BiotSolver(BiotParameters parameters) {
  // Before any Trilinos object exists: their constructors query MPI.
  ensure_mpi_initialized();
  impl_ = std::make_unique<Impl>(std::move(parameters));
  impl_->prm.check(dim);
  impl_->setup();
}

template <int dim>
BiotSolver<dim>::~BiotSolver() = default;

template <int dim>
void BiotSolver<dim>::set_boundary_conditions(const BoundaryConditions& conditions) {
  conditions.check(impl_->prm.mesh, dim);
  impl_->prm.boundary = conditions;
  impl_->setup_constraints();
}

template <int dim>
void BiotSolver<dim>::set_point_forces(const std::vector<std::array<double, 3>>& points,
                                       const std::vector<std::array<double, 3>>& forces) {
  if (points.size() != forces.size()) {
    throw std::invalid_argument("BiotSolver::set_point_forces: points and forces differ in size");
  }
  auto& im = *impl_;
  im.point_force_rhs.reinit(im.dof_handler.n_dofs());
  for (std::size_t k = 0; k < points.size(); ++k) {
    Point<dim> x, f;
    for (int d = 0; d < dim; ++d) {
      x[d] = points[k][d];
      f[d] = forces[k][d];
    }
    const double magnitude = f.norm();
    if (magnitude == 0.0) {
      continue;
    }
    Vector<double> one(im.dof_handler.n_dofs());
    try {
      VectorTools::create_point_source_vector(*im.mapping, im.dof_handler, x, f / magnitude, one);
    } catch (...) {
      throw std::out_of_range("BiotSolver::set_point_forces: point outside the mesh");
    }
    im.point_force_rhs.add(magnitude, one);
  }
}

template <int dim>
const BiotParameters& BiotSolver<dim>::parameters() const {
  return impl_->prm;
}

template <int dim>
void BiotSolver<dim>::solve_steady() {
  bool has_pressure = false;
  for (const auto& c : impl_->prm.boundary.hydraulic) {
    has_pressure = has_pressure || c.type == HydraulicType::pressure;
  }
  if (!has_pressure) {
    throw std::invalid_argument(not_allowed("FEM boundary conditions/Hydraulic", "",
                                            "a steady solve needs a pressure condition on at "
                                            "least one boundary"));
  }
  impl_->step(0.0, 0.0, 1.0);
  impl_->last_dt = 0.0;
}

template <int dim>
void BiotSolver<dim>::solve_undrained() {
  impl_->step(1.0, 1.0, 0.0);
  impl_->last_dt = 0.0;
}

template <int dim>
void BiotSolver<dim>::advance(double dt) {
  if (!(dt > 0.0)) {
    throw std::invalid_argument(
        not_allowed("FEM solver/Time step", std::to_string(dt), "the time step must be positive"));
  }
  impl_->step(1.0, 1.0, dt);
  impl_->time += dt;
  impl_->last_dt = dt;
}

template <int dim>
void BiotSolver<dim>::run() {
  const auto& s = impl_->prm.solver;
  if (s.mode == Mode::steady) {
    solve_steady();
    return;
  }
  if (s.undrained_initial_step) {
    solve_undrained();
  }
  for (unsigned int n = 0; n < s.n_time_steps; ++n) {
    advance(s.time_step);
  }
}

template <int dim>
double BiotSolver<dim>::time() const {
  return impl_->time;
}
template <int dim>
std::size_t BiotSolver<dim>::n_dofs() const {
  return impl_->dof_handler.n_dofs();
}
template <int dim>
std::size_t BiotSolver<dim>::n_displacement_dofs() const {
  return impl_->n_u;
}
template <int dim>
std::size_t BiotSolver<dim>::n_cells() const {
  return impl_->tria.n_active_cells();
}

template <int dim>
std::vector<FieldSample> BiotSolver<dim>::evaluate(
    const std::vector<std::array<double, 3>>& points) const {
  auto& im = *impl_;
  if (!im.cache) {
    im.cache = std::make_unique<GridTools::Cache<dim>>(im.tria, *im.mapping);
  }
  std::vector<FieldSample> out(points.size());
  typename Triangulation<dim>::active_cell_iterator hint;
  for (std::size_t k = 0; k < points.size(); ++k) {
    Point<dim> x;
    for (int d = 0; d < dim; ++d) {
      x[d] = points[k][d];
    }
    const auto found = GridTools::find_active_cell_around_point(*im.cache, x, hint);
    if (found.first == im.tria.end() || found.first.state() != IteratorState::valid) {
      throw std::out_of_range("FEM evaluate: point outside the mesh");
    }
    hint = found.first;
    const typename DoFHandler<dim>::active_cell_iterator cell(
        &im.tria, found.first->level(), found.first->index(), &im.dof_handler);
    const Quadrature<dim> unit(found.second);
    FEValues<dim> fe_values(*im.mapping, *im.fe, unit, update_values | update_gradients);
    fe_values.reinit(cell);
    std::vector<Vector<double>> values(1, Vector<double>(dim + 1));
    std::vector<std::vector<Tensor<1, dim>>> grads(1, std::vector<Tensor<1, dim>>(dim + 1));
    fe_values.get_function_values(im.solution, values);
    fe_values.get_function_gradients(im.solution, grads);
    Tensor<2, dim> grad_u;
    for (int d = 0; d < dim; ++d) {
      out[k].displacement[d] = values[0][d];
      grad_u[d] = grads[0][d];
      out[k].pressure_gradient[d] = grads[0][dim][d];
    }
    out[k].pressure = values[0][dim];
    const Voigt* tau = nullptr;
    if (im.prm.material.plasticity) {
      // Plastic stress of the nearest quadrature point of the cell.
      const QGauss<dim> cell_quadrature(im.degree_u + 1);
      FEValues<dim> qv(*im.mapping, *im.fe, cell_quadrature, update_quadrature_points);
      qv.reinit(cell);
      unsigned int nearest = 0;
      for (unsigned int q = 1; q < cell_quadrature.size(); ++q) {
        if (qv.quadrature_point(q).distance(x) < qv.quadrature_point(nearest).distance(x)) {
          nearest = q;
        }
      }
      tau = &im.tau_committed[cell->active_cell_index() * im.n_q_cell + nearest];
    }
    to_voigt(total_stress<dim>(grad_u, out[k].pressure, im.prm.material, im.prm.initial, tau),
             out[k].pressure, im.prm.material.biot_coefficient, out[k].total_stress,
             out[k].effective_stress);
    Voigt eff_tension;
    for (int c = 0; c < 6; ++c) {
      eff_tension[c] = -out[k].effective_stress[c];
    }
    out[k].yield_function =
        mohr_coulomb_yield(eff_tension, mohr_coulomb_properties(im.prm.material));
  }
  return out;
}

template <int dim>
void BiotSolver<dim>::pressure_nodes(std::vector<std::array<double, 3>>& points,
                                     std::vector<double>& pressures) const {
  const auto& im = *impl_;
  std::map<types::global_dof_index, Point<dim>> support;
  DoFTools::map_dofs_to_support_points(*im.mapping, im.dof_handler, support);
  points.clear();
  pressures.clear();
  for (const auto& [dof, x] : support) {
    if (dof >= im.n_u) {
      points.push_back(to_array(x));
      pressures.push_back(im.solution[dof]);
    }
  }
}

template <int dim>
double BiotSolver<dim>::boundary_flux(BoundaryId boundary) const {
  // Consistent (residual) flux: with w = 1 at the pressure nodes of the boundary and 0 elsewhere,
  // the mass balance gives  int_G q_out w = -int (storage rate) w - int (k/mu) grad p . grad w,
  // which converges faster than the gradient of p evaluated on the boundary.
  const auto& im = *impl_;
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);
  const IndexSet dofs = DoFTools::extract_boundary_dofs(
      im.dof_handler, im.fe->component_mask(p_ex), {static_cast<types::boundary_id>(boundary)});
  Vector<double> weight(im.dof_handler.n_dofs());
  for (const auto i : dofs) {
    weight[i] = 1.0;
  }
  const QGauss<dim> quadrature(im.degree_u + 1);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature,
                   update_values | update_gradients | update_JxW_values);
  const unsigned int n_q = quadrature.size();
  std::vector<Tensor<1, dim>> grad_p(n_q), grad_w(n_q);
  std::vector<double> w(n_q), p_new(n_q), p_old(n_q), div_new(n_q), div_old(n_q);
  PoroelasticCoefficients coef;
  evaluate_linear_poroelastic(im.prm.material, n_q, coef);
  const bool transient = im.last_dt > 0.0;
  double flux = 0.0;
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    fv[p_ex].get_function_values(weight, w);
    bool touches = false;
    for (const double v : w) {
      touches = touches || v != 0.0;
    }
    if (!touches) {
      continue;
    }
    fv[p_ex].get_function_gradients(weight, grad_w);
    fv[p_ex].get_function_gradients(im.solution, grad_p);
    if (transient) {
      fv[p_ex].get_function_values(im.solution, p_new);
      fv[p_ex].get_function_values(im.old_solution, p_old);
      fv[u_ex].get_function_divergences(im.solution, div_new);
      fv[u_ex].get_function_divergences(im.old_solution, div_old);
    }
    for (unsigned int q = 0; q < n_q; ++q) {
      double integrand = -coef.mobility[q] * (grad_p[q] * grad_w[q]);
      if (transient) {
        integrand -= (coef.inverse_biot_modulus[q] * (p_new[q] - p_old[q]) +
                      coef.biot_coefficient[q] * (div_new[q] - div_old[q])) /
                     im.last_dt * w[q];
      }
      flux += integrand * fv.JxW(q);
    }
  }
  // Prescribed flux on other boundaries sharing nodes with this one is not subtracted: named
  // boundaries with flux conditions should not touch the one measured.
  return flux;
}

template <int dim>
std::array<double, 3> BiotSolver<dim>::boundary_force(BoundaryId boundary) const {
  const auto& im = *impl_;
  const QGauss<dim - 1> face_quadrature(im.degree_u + 1);
  FEFaceValues<dim> fv(
      *im.mapping, *im.fe, face_quadrature,
      update_values | update_gradients | update_normal_vectors | update_JxW_values);
  std::vector<Vector<double>> values(face_quadrature.size(), Vector<double>(dim + 1));
  std::vector<std::vector<Tensor<1, dim>>> grads(face_quadrature.size(),
                                                 std::vector<Tensor<1, dim>>(dim + 1));
  std::array<double, 3> force{{0.0, 0.0, 0.0}};
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() ||
          cell->face(f)->boundary_id() != static_cast<types::boundary_id>(boundary)) {
        continue;
      }
      fv.reinit(cell, f);
      fv.get_function_values(im.solution, values);
      fv.get_function_gradients(im.solution, grads);
      for (unsigned int q = 0; q < face_quadrature.size(); ++q) {
        Tensor<2, dim> grad_u;
        for (int d = 0; d < dim; ++d) {
          grad_u[d] = grads[q][d];
        }
        const auto st = total_stress<dim>(grad_u, values[q][dim], im.prm.material, im.prm.initial);
        const auto n = fv.normal_vector(q);
        for (int i = 0; i < dim; ++i) {
          for (int j = 0; j < dim; ++j) {
            force[i] += st.s[i][j] * n[j] * fv.JxW(q);
          }
        }
      }
    }
  }
  return force;
}

template <int dim>
ErrorNorms BiotSolver<dim>::errors(const ExactSolution& exact) const {
  const auto& im = *impl_;
  const QGauss<dim> quadrature(im.degree_u + 2);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature,
                   update_values | update_quadrature_points | update_JxW_values);
  std::vector<Vector<double>> values(quadrature.size(), Vector<double>(dim + 1));
  ErrorNorms e;
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    fv.get_function_values(im.solution, values);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const auto x = to_array(fv.quadrature_point(q));
      const double w = fv.JxW(q);
      if (exact.displacement) {
        const auto u = exact.displacement(x);
        for (int d = 0; d < dim; ++d) {
          e.displacement_l2 += (values[q][d] - u[d]) * (values[q][d] - u[d]) * w;
          e.displacement_l2_exact += u[d] * u[d] * w;
        }
      }
      if (exact.pressure) {
        const double p = exact.pressure(x);
        e.pressure_l2 += (values[q][dim] - p) * (values[q][dim] - p) * w;
        e.pressure_l2_exact += p * p * w;
      }
    }
  }
  e.displacement_l2 = std::sqrt(e.displacement_l2);
  e.displacement_l2_exact = std::sqrt(e.displacement_l2_exact);
  e.pressure_l2 = std::sqrt(e.pressure_l2);
  e.pressure_l2_exact = std::sqrt(e.pressure_l2_exact);
  return e;
}

template <int dim>
std::string BiotSolver<dim>::vtu() const {
  const auto& im = *impl_;
  DataOut<dim> data_out;
  data_out.attach_dof_handler(im.dof_handler);
  std::vector<std::string> names(dim, "displacement");
  names.push_back("pressure");
  std::vector<DataComponentInterpretation::DataComponentInterpretation> kinds(
      dim, DataComponentInterpretation::component_is_part_of_vector);
  kinds.push_back(DataComponentInterpretation::component_is_scalar);
  data_out.add_data_vector(im.solution, names, DataOut<dim>::type_dof_data, kinds);
  std::vector<Voigt> cell_tau;
  Vector<float> plastic_strain(im.tria.n_active_cells());
  if (im.prm.material.plasticity) {
    cell_tau.assign(im.tria.n_active_cells(), Voigt{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}});
    const double two_g = 2.0 * im.prm.material.shear_modulus();
    for (std::size_t c = 0; c < cell_tau.size(); ++c) {
      double norm = 0.0;
      for (unsigned int q = 0; q < im.n_q_cell; ++q) {
        const Voigt& t = im.tau_committed[c * im.n_q_cell + q];
        for (int k = 0; k < 6; ++k) {
          cell_tau[c][k] += t[k] / im.n_q_cell;
        }
      }
      for (int k = 0; k < 6; ++k) {
        norm += cell_tau[c][k] * cell_tau[c][k] * (k < 3 ? 1.0 : 2.0);
      }
      plastic_strain[c] = static_cast<float>(std::sqrt(norm) / two_g);
    }
    data_out.add_data_vector(plastic_strain, "plastic_strain", DataOut<dim>::type_cell_data);
  }
  StressPostprocessor<dim> stress(im.prm.material, im.prm.initial,
                                  im.prm.material.plasticity ? &cell_tau : nullptr);
  data_out.add_data_vector(im.solution, stress);
  data_out.build_patches(*im.mapping, im.degree_u, DataOut<dim>::curved_inner_cells);
  std::ostringstream out;
  data_out.write_vtu(out);
  return out.str();
}

template <int dim>
void BiotSolver<dim>::plastic_points(std::vector<std::array<double, 3>>& points,
                                     std::vector<double>& plastic_strain) const {
  const auto& im = *impl_;
  points.clear();
  plastic_strain.clear();
  if (!im.prm.material.plasticity) {
    return;
  }
  const QGauss<dim> quadrature(im.degree_u + 1);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature, update_quadrature_points);
  const double two_g = 2.0 * im.prm.material.shear_modulus();
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const Voigt& t = im.tau_committed[cell->active_cell_index() * im.n_q_cell + q];
      double norm = 0.0;
      for (int k = 0; k < 6; ++k) {
        norm += t[k] * t[k] * (k < 3 ? 1.0 : 2.0);
      }
      points.push_back(to_array(fv.quadrature_point(q)));
      plastic_strain.push_back(std::sqrt(norm) / two_g);
    }
  }
}

template <int dim>
unsigned int BiotSolver<dim>::last_nonlinear_iterations() const {
  return impl_->last_iterations;
}

template <int dim>
SolveStatistics BiotSolver<dim>::last_statistics() const {
  SolveStatistics s = impl_->stats;
  s.nonlinear_iterations = impl_->last_iterations;
  return s;
}

template <int dim>
BiotState BiotSolver<dim>::save_state() const {
  BiotState s;
  s.solution.assign(impl_->solution.begin(), impl_->solution.end());
  s.old_solution.assign(impl_->old_solution.begin(), impl_->old_solution.end());
  s.time = impl_->time;
  s.plastic_stress.reserve(6 * impl_->tau_committed.size());
  for (const auto& t : impl_->tau_committed) {
    s.plastic_stress.insert(s.plastic_stress.end(), t.begin(), t.end());
  }
  return s;
}

template <int dim>
void BiotSolver<dim>::restore_state(const BiotState& state) {
  if (state.solution.size() != impl_->solution.size()) {
    throw std::invalid_argument("BiotSolver::restore_state: state has the wrong size");
  }
  std::copy(state.solution.begin(), state.solution.end(), impl_->solution.begin());
  std::copy(state.old_solution.begin(), state.old_solution.end(), impl_->old_solution.begin());
  impl_->time = state.time;
  if (state.plastic_stress.size() == 6 * impl_->tau_committed.size()) {
    for (std::size_t i = 0; i < impl_->tau_committed.size(); ++i) {
      std::copy(state.plastic_stress.begin() + 6 * i, state.plastic_stress.begin() + 6 * i + 6,
                impl_->tau_committed[i].begin());
    }
  }
}

template class BiotSolver<2>;
template class BiotSolver<3>;

}  // namespace sandbridge::fem
