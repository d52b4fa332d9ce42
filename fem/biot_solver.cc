#include "fem/biot_solver.h"

#include <deal.II/base/bounding_box.h>
#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/distributed/tria.h>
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
#include <deal.II/lac/block_sparsity_pattern.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_block_sparse_matrix.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/vector_tools.h>

#include <Epetra_MultiVector.h>
#include <mpi.h>
#include <p4est.h>
#include <sc.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "fem/angular_interpolant.h"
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

/// Trilinos and p4est need MPI. A program that did not initialise it (a test, a serial tool) gets
/// MPI and p4est initialised here and MPI finalised at exit. (deal.II's MPI_InitFinalize is not
/// used as a function static: its destructor would run after deal.II's own vector pools are gone.)
void ensure_mpi_initialized() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    MPI_Init(nullptr, nullptr);
    sc_init(MPI_COMM_WORLD, 0, 0, nullptr, SC_LP_SILENT);
    p4est_init(nullptr, SC_LP_SILENT);
    std::atexit([] {
      int finalized = 0;
      MPI_Finalized(&finalized);
      if (!finalized) {
        MPI_Finalize();
      }
    });
  }
}

using TrilinosVector = TrilinosWrappers::MPI::Vector;

/// Locally owned entries of a Trilinos vector, in the order of their global indices: with the
/// component-wise numbering, first this rank's displacement dofs, then its pressure dofs.
double* local_values(TrilinosVector& v) {
  return v.begin();
}
const double* local_values(const TrilinosVector& v) {
  return v.begin();
}

/// D A D for the Krylov solver: the scaled system has O(1) rows in both equations.
class ScaledOperator {
 public:
  ScaledOperator(const TrilinosWrappers::SparseMatrix& a, const TrilinosVector& d) : a_(a), d_(d) {}
  void vmult(TrilinosVector& dst, const TrilinosVector& src) const {
    TrilinosVector tmp(src);
    tmp.scale(d_);
    a_.vmult(dst, tmp);
    dst.scale(d_);
  }

 private:
  const TrilinosWrappers::SparseMatrix& a_;
  const TrilinosVector& d_;
};

/// (D P D)^(-1) with the block upper triangular P = [A_uu  A_up; 0  S]: one AMG cycle on the
/// elastic block A_uu and one on the fixed-stress approximation S of the (positive) Schur
/// complement. With exact block solves, P^(-1) K differs from the identity only through S minus
/// the true Schur complement, so the Krylov count does not grow with the mesh once the AMG cycles
/// are mesh independent. All work is on locally owned entries; the product with A_up goes
/// through the distributed system matrix.
class BlockPreconditioner {
 public:
  BlockPreconditioner(const TrilinosWrappers::SparseMatrix& system,
                      const TrilinosWrappers::PreconditionAMG& amg_u,
                      const TrilinosWrappers::PreconditionAMG& amg_p,
                      const std::vector<IndexSet>& owned_blocks, const TrilinosVector& d,
                      MPI_Comm comm)
      : system_(system),
        amg_u_(amg_u),
        amg_p_(amg_p),
        owned_blocks_(owned_blocks),
        d_(d),
        comm_(comm) {}
  void vmult(TrilinosVector& dst, const TrilinosVector& src) const {
    const std::size_t n_u = owned_blocks_[0].n_elements(), n_p = owned_blocks_[1].n_elements();
    TrilinosVector su(owned_blocks_[0], comm_), yu(owned_blocks_[0], comm_);
    TrilinosVector sp(owned_blocks_[1], comm_), yp(owned_blocks_[1], comm_);
    TrilinosVector x(src), ax(src);
    const double* s = local_values(src);
    const double* d = local_values(d_);
    double* sp_v = local_values(sp);
    for (std::size_t k = 0; k < n_p; ++k) {
      sp_v[k] = s[n_u + k] / d[n_u + k];
    }
    amg_p_.vmult(yp, sp);
    // r_u - A_up y_p.
    x = 0.0;
    double* x_v = local_values(x);
    const double* yp_v = local_values(yp);
    for (std::size_t k = 0; k < n_p; ++k) {
      x_v[n_u + k] = yp_v[k];
    }
    system_.vmult(ax, x);
    const double* ax_v = local_values(ax);
    double* su_v = local_values(su);
    for (std::size_t k = 0; k < n_u; ++k) {
      su_v[k] = s[k] / d[k] - ax_v[k];
    }
    amg_u_.vmult(yu, su);
    const double* yu_v = local_values(yu);
    double* out = local_values(dst);
    for (std::size_t k = 0; k < n_u; ++k) {
      out[k] = yu_v[k] / d[k];
    }
    for (std::size_t k = 0; k < n_p; ++k) {
      out[n_u + k] = yp_v[k] / d[n_u + k];
    }
  }

 private:
  const TrilinosWrappers::SparseMatrix& system_;
  const TrilinosWrappers::PreconditionAMG& amg_u_;
  const TrilinosWrappers::PreconditionAMG& amg_p_;
  const std::vector<IndexSet>& owned_blocks_;
  const TrilinosVector& d_;
  MPI_Comm comm_;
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

/// a : D : b for strains in Voigt order (tensor shear components): the shear entries count twice
/// in the double contraction a : (D b).
double voigt_contract(const Voigt& a, const VoigtMatrix& d, const Voigt& b) {
  double out = 0.0;
  for (int k = 0; k < 6; ++k) {
    if (a[k] == 0.0) {
      continue;
    }
    double db = 0.0;
    for (int l = 0; l < 6; ++l) {
      db += d[k][l] * b[l];
    }
    out += (k < 3 ? 1.0 : 2.0) * a[k] * db;
  }
  return out;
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
  MPI_Comm comm = MPI_COMM_WORLD;
  parallel::distributed::Triangulation<dim> tria{MPI_COMM_WORLD};
  std::unique_ptr<MappingQ<dim>> mapping;
  std::unique_ptr<FESystem<dim>> fe;
  DoFHandler<dim> dof_handler;
  unsigned int degree_u = 2;
  std::size_t n_u = 0;  ///< displacement dofs (global); they are numbered before the pressure
  IndexSet owned, relevant;
  std::vector<IndexSet> owned_blocks, relevant_blocks;  ///< displacement, pressure
  AffineConstraints<double> constraints;
  TrilinosWrappers::SparseMatrix matrix;
  TrilinosVector rhs;
  TrilinosVector owned_solution;          ///< locally owned entries of the solution
  TrilinosVector solution, old_solution;  ///< ghosted: locally relevant entries, for evaluation
  SolverControl direct_control;
  std::unique_ptr<TrilinosWrappers::SolverDirect> direct;
  TrilinosWrappers::BlockSparseMatrix precond_matrix;  ///< iterative: [A 0; 0 S]
  std::unique_ptr<TrilinosWrappers::PreconditionAMG> amg_u, amg_p;
  std::vector<double> rigid_body_modes;  ///< near null space of A_uu, mode-major, owned rows
  TrilinosVector scaling;                ///< D = diag(P)^(-1/2), balances the two equations
  SolveStatistics stats;
  bool factorized = false;
  std::array<double, 3> matrix_key{{-1.0, -1.0, -1.0}};
  /// Rigid platens: master dof and the normal force on it (on the rank that owns the master).
  std::vector<std::pair<types::global_dof_index, double>> platen_forces;
  /// Point forces on this rank's cells: the cell's dofs and the load on each.
  std::vector<std::pair<std::vector<types::global_dof_index>, Vector<double>>> point_loads;
  double time = 0.0;
  double last_dt = 0.0;  ///< 0 after a steady or undrained solve
  /// Plasticity: tau = C : eps_p at every quadrature point (cell-major, indexed by the local
  /// active cell index; only locally owned cells are kept current), committed and current.
  unsigned int n_q_cell = 0;
  std::vector<Voigt> tau_committed, tau_iter;
  unsigned int last_iterations = 0;
  /// Newton: displacement residual norms of the last solve (last_nonlinear_residuals).
  std::vector<double> last_residuals;
  /// assemble(): the consistent tangent as the matrix and the right-hand side of the Newton
  /// step, instead of the elastic matrix and the initial-stress right-hand side.
  bool newton_assembly = false;
  mutable std::unique_ptr<GridTools::Cache<dim>> cache;

  explicit Impl(BiotParameters p) : prm(std::move(p)) {}

  void setup();
  void setup_constraints();
  /// u = 0 in one component at three outer points (BoundaryConditions::pin_rigid_body_modes).
  void pin_rigid_body_modes();
  void assemble(double c_storage, double c_coupling, double c_flow);
  void solve_linear();
  void initialize_elasticity_amg();
  void step(double c_storage, double c_coupling, double c_flow);
  void step_fixed_point(double c_storage, double c_coupling, double c_flow);
  void step_newton(double c_storage, double c_coupling, double c_flow);
  /// This rank's locally owned cell that contains x and the reference coordinates of x in it, or
  /// an end iterator when the point is not in a cell this rank owns.
  std::pair<typename DoFHandler<dim>::active_cell_iterator, Point<dim>> locate(
      const Point<dim>& x) const;
  /// A point's evaluating rank and, on that rank, its cell and reference coordinates.
  struct Located {
    unsigned int owner = 0;
    typename DoFHandler<dim>::active_cell_iterator cell;
    Point<dim> unit;
  };
  /// For every point the rank that evaluates it (the lowest rank owning a cell around it) and,
  /// on that rank, the cell. Throws std::out_of_range on every rank if a point lies in no cell.
  std::vector<Located> locate_points(const std::vector<Point<dim>>& points, const char* what) const;
  /// locate_points() for points on a named boundary: each is moved onto the boundary along its
  /// normal (it must lie within 1e-6 mesh_scale() of it, else std::out_of_range names it) and
  /// found in a cell with a face on the boundary, its reference coordinates placed on that face.
  std::vector<Located> locate_on_boundary(BoundaryId boundary,
                                          const std::vector<std::array<double, 3>>& points,
                                          const char* what) const;
  /// The pressure component (Q1) of a ghosted vector at located points, on every rank. Shape
  /// values at a reference point need no mapping: v = sum_i v_i N_i(unit).
  std::vector<double> pressure_component_at(const TrilinosVector& field,
                                            const std::vector<Located>& located) const;
  /// Nodal outward flux densities q_i at the pressure nodes of a boundary (zero elsewhere),
  /// ghosted (boundary_flux_density_at).
  TrilinosVector nodal_boundary_flux_density(BoundaryId boundary) const;
  /// Length scale of the mesh: the outer radius, or the column's larger side (m).
  double mesh_scale() const {
    return prm.mesh.geometry == Geometry::column ? std::max(prm.mesh.width, prm.mesh.height)
                                                 : prm.mesh.outer_radius;
  }
  /// Throws unless the mesh has the boundary (std::invalid_argument naming `what`).
  void require_boundary(BoundaryId boundary, const std::string& what) const;
  /// Throws unless the boundary is a circle of an annulus or quarter annulus.
  void require_circular_boundary(BoundaryId boundary, const std::string& what) const;
  unsigned int rank() const { return Utilities::MPI::this_mpi_process(comm); }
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
  // the elasticity AMG expects (initialize_elasticity_amg). Component-wise numbering puts all
  // displacement dofs before all pressure dofs, each rank owning a contiguous range in each.
  std::vector<unsigned int> block_component(dim + 1, 0);
  block_component[dim] = 1;
  DoFRenumbering::component_wise(dof_handler, block_component);
  const auto per_block = DoFTools::count_dofs_per_fe_block(dof_handler, block_component);
  n_u = per_block[0];
  const auto n = dof_handler.n_dofs();
  owned = dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
  owned_blocks = {owned.get_view(0, n_u), owned.get_view(n_u, n)};
  relevant_blocks = {relevant.get_view(0, n_u), relevant.get_view(n_u, n)};

  owned_solution.reinit(owned, comm);
  rhs.reinit(owned, comm);
  for (const auto i : owned) {
    if (i >= n_u) {
      owned_solution[i] = prm.initial.pore_pressure;
    }
  }
  owned_solution.compress(VectorOperation::insert);
  solution.reinit(owned, relevant, comm);
  solution = owned_solution;
  old_solution = solution;
  n_q_cell = QGauss<dim>(degree_u + 1).size();
  if (prm.material.plasticity) {
    tau_committed.assign(tria.n_active_cells() * n_q_cell, Voigt{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}});
    tau_iter = tau_committed;
  }
  setup_constraints();
}

template <int dim>
void BiotSolver<dim>::Impl::pin_rigid_body_modes() {
  if (dim != 2 || prm.mesh.geometry != Geometry::annulus) {
    throw std::invalid_argument(
        "BiotSolver: pinning the rigid body modes needs a full annulus in 2D");
  }
  // (point on the outer circle, displacement component held there)
  const double r = prm.mesh.outer_radius;
  const std::array<std::pair<Point<dim>, unsigned int>, 3> pins = {
      {{Point<dim>(r, 0.0), 1u}, {Point<dim>(0.0, r), 0u}, {Point<dim>(-r, 0.0), 1u}}};
  const unsigned int per_vertex = fe->n_dofs_per_vertex();
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (cell->is_artificial()) {
      continue;
    }
    for (const unsigned int v : cell->vertex_indices()) {
      for (const auto& [where, component] : pins) {
        if (cell->vertex(v).distance(where) > 1e-9 * r) {
          continue;
        }
        for (unsigned int j = 0; j < per_vertex; ++j) {
          const unsigned int local = v * per_vertex + j;
          if (fe->system_to_component_index(local).first != component) {
            continue;
          }
          const auto dof = cell->vertex_dof_index(v, j);
          if (relevant.is_element(dof) && !constraints.is_constrained(dof)) {
            constraints.add_line(dof);
          }
        }
      }
    }
  }
}

template <int dim>
void BiotSolver<dim>::Impl::setup_constraints() {
  constraints.clear();
  constraints.reinit(relevant);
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
  if (prm.boundary.pin_rigid_body_modes) {
    pin_rigid_body_modes();
  }
  // Rigid platens last: every normal displacement on the platen follows one master dof, the
  // lowest unconstrained one over all ranks.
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
      if (!constraints.is_constrained(i)) {
        master = std::min(master, i);
      }
    }
    master = Utilities::MPI::min(master, comm);
    for (const auto i : dofs) {
      if (i == master || constraints.is_constrained(i)) {
        continue;
      }
      constraints.add_line(i);
      constraints.add_entry(i, master, 1.0);
    }
    if (master != numbers::invalid_dof_index && owned.is_element(master)) {
      // Compression positive: the force pushes against the outward normal.
      platen_forces.emplace_back(master, -c.value * normal_sign(c.boundary));
    }
  }
  constraints.close();

  // The factorisation refers to the matrix: release it before the matrix is rebuilt.
  direct.reset();
  amg_u.reset();
  amg_p.reset();
  DynamicSparsityPattern dsp(relevant);
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, owned, comm, relevant);
  matrix.reinit(owned, owned, dsp, comm);
  if (prm.solver.linear_solver == LinearSolver::iterative) {
    // Diagonal blocks only: displacement-displacement and pressure-pressure.
    Table<2, DoFTools::Coupling> coupling(dim + 1, dim + 1);
    for (int a = 0; a <= dim; ++a) {
      for (int b = 0; b <= dim; ++b) {
        coupling[a][b] = (a < dim) == (b < dim) ? DoFTools::always : DoFTools::none;
      }
    }
    BlockDynamicSparsityPattern bdsp(relevant_blocks);
    DoFTools::make_sparsity_pattern(dof_handler, coupling, bdsp, constraints, false,
                                    Utilities::MPI::this_mpi_process(comm));
    SparsityTools::distribute_sparsity_pattern(bdsp, owned, comm, relevant);
    precond_matrix.reinit(owned_blocks, bdsp, comm);
  }
  factorized = false;
}

template <int dim>
void BiotSolver<dim>::Impl::assemble(double c_storage, double c_coupling, double c_flow) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::array<double, 3> key{{c_storage, c_coupling, c_flow}};
  const bool plastic = prm.material.plasticity;
  const bool newton = plastic && newton_assembly;
  // The tangent changes with the iterate: Newton assembles (and factorises) every iteration.
  const bool assemble_matrix = !factorized || key != matrix_key || newton;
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
  std::vector<Tensor<1, dim>> grad_p(dofs_per_cell), phi_u(dofs_per_cell);
  std::vector<double> old_div(n_q), old_p(n_q);
  Tensor<1, dim> body_force;
  for (int d = 0; d < dim; ++d) {
    body_force[d] = prm.sources.body_force[d];
  }
  const double fluid_source = prm.sources.fluid_source;
  std::vector<SymmetricTensor<2, dim>> eps_now(n_q);
  std::vector<Voigt> eps_voigt(dofs_per_cell);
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
    if (!cell->is_locally_owned()) {
      continue;
    }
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
      // Plasticity. Initial-stress iteration: the plastic stress tau = C : eps_p of the current
      // iterate enters the right-hand side; the matrix stays elastic. Newton: the skeleton's
      // stress sigma'(eps) = return(trial) is linearised about the iterate eps_k,
      //   sigma'(eps) ~ sigma'(eps_k) + D (eps - eps_k),  D = d sigma' / d eps (consistent),
      // so the matrix takes D and the right-hand side the stress
      //   tau_N = D eps_k + sigma'_0 - sigma'(eps_k)
      // in place of tau (with D = C, tau_N = tau: an elastic point enters both alike).
      SymmetricTensor<2, dim> tau_q;
      bool tangent_q = false;
      VoigtMatrix tangent{};
      if (plastic) {
        const std::size_t idx = cell->active_cell_index() * n_q + q;
        const Voigt eps_k = strain_voigt<dim>(eps_now[q]);
        const Voigt trial_total =
            elastic_trial(s0_eff, eps_k, coef.lame_lambda[q], coef.shear_modulus[q]);
        Voigt trial = trial_total;
        for (int c = 0; c < 6; ++c) {
          trial[c] -= tau_committed[idx][c];
        }
        Voigt ret;
        if (newton) {
          const MohrCoulombResult r = mohr_coulomb_return_with_tangent(trial, mc);
          ret = r.stress;
          tangent_q = r.type != MohrCoulombReturnType::elastic;
          if (tangent_q) {
            tangent = mohr_coulomb_algorithmic_tangent(r.dstress_dtrial, coef.lame_lambda[q],
                                                       coef.shear_modulus[q]);
          }
        } else {
          bool yielded = false;
          ret = mohr_coulomb_return(trial, mc, yielded);
        }
        Voigt& tau = tau_iter[idx];
        for (int c = 0; c < 6; ++c) {
          tau[c] = trial_total[c] - ret[c];
        }
        Voigt rhs_stress = tau;
        if (tangent_q) {
          for (int k = 0; k < 6; ++k) {
            double d_eps = 0.0;
            for (int l = 0; l < 6; ++l) {
              d_eps += tangent[k][l] * eps_k[l];
            }
            rhs_stress[k] = d_eps + s0_eff[k] - ret[k];
          }
        }
        tau_q[0][0] = rhs_stress[0];
        tau_q[1][1] = rhs_stress[1];
        tau_q[0][1] = rhs_stress[3];
        if (dim == 3) {
          tau_q[dim - 1][dim - 1] = rhs_stress[2];
          tau_q[0][dim - 1] = rhs_stress[4];
          tau_q[1][dim - 1] = rhs_stress[5];
        }
      }
      for (unsigned int k = 0; k < dofs_per_cell; ++k) {
        eps[k] = fe_values[u_ex].symmetric_gradient(k, q);
        div[k] = fe_values[u_ex].divergence(k, q);
        phi_p[k] = fe_values[p_ex].value(k, q);
        phi_u[k] = fe_values[u_ex].value(k, q);
        grad_p[k] = fe_values[p_ex].gradient(k, q);
        if (tangent_q) {
          eps_voigt[k] = strain_voigt<dim>(eps[k]);
        }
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
          const double skeleton = tangent_q ? voigt_contract(eps_voigt[i], tangent, eps_voigt[j])
                                            : two_g * (eps[i] * eps[j]) + lambda * div[i] * div[j];
          cell_matrix(i, j) +=
              (skeleton - alpha * div[i] * phi_p[j] + coupling * phi_p[i] * div[j] +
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
        // Body force f on the displacement test functions; the fluid source q enters the mass
        // balance scaled like the flow term (dt in a transient step, none when undrained).
        cell_rhs(i) += (-(sigma0 * eps[i]) + (tau_q * eps[i]) - alpha * p0 * div[i] +
                        body_force * phi_u[i] + c_flow * fluid_source * phi_p[i] +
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
            const double sigma_n =
                c.normal_stress_function
                    ? c.normal_stress_function(to_array(fe_face_values.quadrature_point(q)))
                    : c.value;
            t = -sigma_n * n;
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
        // Outward flux q_n: the boundary term int_G q_n w of the (sign-flipped) mass balance.
        fe_face_values.reinit(cell, f);
        for (unsigned int q = 0; q < n_fq; ++q) {
          const double q_n = c.flux_function
                                 ? c.flux_function(to_array(fe_face_values.quadrature_point(q)))
                                 : c.value;
          for (unsigned int i = 0; i < dofs_per_cell; ++i) {
            cell_rhs(i) -= c_flow * q_n * fe_face_values[p_ex].value(i, q) * fe_face_values.JxW(q);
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
  for (const auto& [dofs, load] : point_loads) {
    constraints.distribute_local_to_global(load, dofs, rhs);
  }
  for (const auto& [dof, force] : platen_forces) {
    rhs(dof) += force;
  }
  rhs.compress(VectorOperation::add);
  if (assemble_matrix) {
    matrix.compress(VectorOperation::add);
    if (iterative) {
      precond_matrix.compress(VectorOperation::add);
    }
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
  const IndexSet& rows = owned_blocks[0];
  const std::size_t n_rows = rows.n_elements();
  rigid_body_modes.assign(n_modes * n_rows, 0.0);
  std::map<types::global_dof_index, Point<dim>> support;
  DoFTools::map_dofs_to_support_points(*mapping, dof_handler, support);
  for (int d = 0; d < dim; ++d) {
    const IndexSet component =
        DoFTools::extract_dofs(dof_handler, fe->component_mask(FEValuesExtractors::Scalar(d)));
    for (const auto i : component) {
      if (!rows.is_element(i)) {
        continue;
      }
      const std::size_t row = rows.index_within_set(i);
      const Point<dim>& x = support.at(i);
      rigid_body_modes[d * n_rows + row] = 1.0;
      // Rotation about the axis normal to the plane (a, b): u_a = -x_b, u_b = x_a.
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
        rigid_body_modes[(dim + r) * n_rows + row] = value;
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
  data.set_parameters(list, unused_modes, precond_matrix.block(0, 0));
  list.set("PDE equations", dim);
  list.set("null space: type", "pre-computed");
  list.set("null space: dimension", static_cast<int>(n_modes));
  list.set("null space: vectors", rigid_body_modes.data());
  amg_u = std::make_unique<TrilinosWrappers::PreconditionAMG>();
  amg_u->initialize(precond_matrix.block(0, 0), list);
}

template <int dim>
void BiotSolver<dim>::Impl::solve_linear() {
  const auto t0 = std::chrono::steady_clock::now();
  if (prm.solver.linear_solver == LinearSolver::direct) {
    // MUMPS through Amesos: works on the distributed matrix; factorised once per matrix.
    if (!factorized) {
      direct.reset();
      direct = std::make_unique<TrilinosWrappers::SolverDirect>(
          direct_control, TrilinosWrappers::SolverDirect::AdditionalData(false, "Amesos_Mumps"));
      direct->initialize(matrix);
      factorized = true;
    }
    direct->solve(owned_solution, rhs);
  } else {
    if (!factorized) {
      scaling.reinit(owned, comm);
      double* d = local_values(scaling);
      std::size_t k = 0;
      for (const auto i : owned) {
        const double diag = i < n_u ? precond_matrix.block(0, 0).diag_element(i)
                                    : precond_matrix.block(1, 1).diag_element(i - n_u);
        d[k++] = 1.0 / std::sqrt(std::abs(diag));
      }
      initialize_elasticity_amg();
      TrilinosWrappers::PreconditionAMG::AdditionalData data_p;
      data_p.elliptic = true;
      data_p.smoother_sweeps = 2;
      data_p.aggregation_threshold = 0.02;
      amg_p = std::make_unique<TrilinosWrappers::PreconditionAMG>();
      amg_p->initialize(precond_matrix.block(1, 1), data_p);
      factorized = true;
    }
    // Solve (D A D) y = D b, x = D y: the residual of both equations counts equally.
    TrilinosVector b_scaled(rhs), y(owned_solution);
    b_scaled.scale(scaling);
    {
      double* yv = local_values(y);
      const double* d = local_values(scaling);
      for (unsigned int k = 0; k < owned.n_elements(); ++k) {
        yv[k] /= d[k];
      }
    }
    const ScaledOperator op(matrix, scaling);
    const BlockPreconditioner prec(matrix, *amg_u, *amg_p, owned_blocks, scaling, comm);
    SolverControl control(10000, prm.solver.linear_tolerance * b_scaled.l2_norm());
    // Flexible GMRES: the preconditioner contains a matrix product and two AMG cycles, and FGMRES
    // stays correct should any of them vary between applications.
    SolverFGMRES<TrilinosVector> gmres(control, SolverFGMRES<TrilinosVector>::AdditionalData(200));
    gmres.solve(op, y, b_scaled, prec);
    y.scale(scaling);
    owned_solution = y;
    stats.linear_iterations += control.last_step();
  }
  constraints.distribute(owned_solution);
  solution = owned_solution;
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
  last_residuals.clear();
  if (prm.solver.nonlinear_solver == NonlinearSolver::newton) {
    step_newton(c_storage, c_coupling, c_flow);
  } else {
    step_fixed_point(c_storage, c_coupling, c_flow);
  }
}

template <int dim>
void BiotSolver<dim>::Impl::step_fixed_point(double c_storage, double c_coupling, double c_flow) {
  // Fixed-point (initial stress) iteration with Aitken relaxation on the displacement block.
  // Sums over the displacement entries run over this rank's share and are added over ranks.
  newton_assembly = false;
  const std::size_t n_u_owned = owned_blocks[0].n_elements();
  const TrilinosVector start(owned_solution);
  TrilinosVector x(owned_solution), r(owned_solution), r_prev(owned_solution);
  double omega = 1.0;
  const auto& s = prm.solver;
  for (unsigned int it = 0; it < s.max_nonlinear_iterations; ++it) {
    solution = x;
    assemble(c_storage, c_coupling, c_flow);
    solve_linear();
    r = owned_solution;
    r -= x;
    const double* rv = local_values(r);
    const double* rp = local_values(r_prev);
    if (it > 0) {
      std::vector<double> sums(2, 0.0);
      for (std::size_t i = 0; i < n_u_owned; ++i) {
        const double d = rv[i] - rp[i];
        sums[0] += rp[i] * d;
        sums[1] += d * d;
      }
      Utilities::MPI::sum(sums, comm, sums);
      if (sums[1] > 0.0) {
        omega = std::clamp(-omega * sums[0] / sums[1], 0.05, 5.0);
      }
    }
    x.add(omega, r);
    std::vector<double> norms(2, 0.0);  // step, total
    const double* xv = local_values(x);
    const double* sv = local_values(start);
    for (std::size_t i = 0; i < n_u_owned; ++i) {
      norms[0] += omega * omega * rv[i] * rv[i];
      norms[1] += (xv[i] - sv[i]) * (xv[i] - sv[i]);
    }
    Utilities::MPI::sum(norms, comm, norms);
    r_prev = r;
    last_iterations = it + 1;
    if (std::sqrt(norms[0]) <= s.nonlinear_tolerance * std::sqrt(norms[1]) || norms[1] == 0.0) {
      // Plastic stress of the accepted iterate.
      solution = x;
      assemble(c_storage, c_coupling, c_flow);
      owned_solution = x;
      solution = x;
      tau_committed = tau_iter;
      return;
    }
  }
  throw NonlinearSolveError("FEM: the Mohr-Coulomb fixed-point iteration did not converge in " +
                            std::to_string(s.max_nonlinear_iterations) +
                            " iterations (Maximum nonlinear iterations)");
}

template <int dim>
void BiotSolver<dim>::Impl::step_newton(double c_storage, double c_coupling, double c_flow) {
  // Newton on the global residual r(x) = b - A(x): assemble() at the iterate x gives the tangent
  // J(x) and the right-hand side b_N = b - A(x) + J(x) x, so r = b_N - J x, and solving
  // J y = b_N gives the next iterate y (inhomogeneous constraints applied as in the linear
  // solves). Norms over the displacement rows that no constraint fixes; the pressure rows are
  // linear and are met by every solve.
  const std::size_t n_u_owned = owned_blocks[0].n_elements();
  const auto& s = prm.solver;
  // A residual this small relative to the right-hand side is at the rounding level of the
  // direct solver, or within the iterative solver's tolerance: it cannot be reduced further.
  const double floor_factor =
      s.linear_solver == LinearSolver::direct ? 1e-11 : 10.0 * s.linear_tolerance;
  // A residual that grows by this factor over the first one is divergence, not the transient
  // growth of a Newton step that changes the active set.
  const double divergence_factor = 1e6;
  TrilinosVector x(owned_solution), r(owned_solution), b(owned_solution);
  double r0 = 0.0;
  newton_assembly = true;
  for (unsigned int it = 0;; ++it) {
    solution = x;
    assemble(c_storage, c_coupling, c_flow);
    matrix.vmult(r, x);
    r.sadd(-1.0, 1.0, rhs);
    b = rhs;
    constraints.set_zero(r);
    constraints.set_zero(b);
    std::vector<double> sums(2, 0.0);  // |r_u|^2, |b_u|^2
    const double* rv = local_values(r);
    const double* bv = local_values(b);
    for (std::size_t i = 0; i < n_u_owned; ++i) {
      sums[0] += rv[i] * rv[i];
      sums[1] += bv[i] * bv[i];
    }
    Utilities::MPI::sum(sums, comm, sums);
    const double norm = std::sqrt(sums[0]), force = std::sqrt(sums[1]);
    if (it == 0) {
      r0 = norm;
    }
    last_residuals.push_back(norm);
    last_iterations = it;
    if (norm <= s.nonlinear_tolerance * r0 || norm <= floor_factor * force) {
      // assemble() at x has left the plastic stress of the accepted iterate in tau_iter.
      newton_assembly = false;
      owned_solution = x;
      solution = x;
      tau_committed = tau_iter;
      return;
    }
    std::ostringstream state;
    state << "displacement residual " << r0 << " at the start, " << norm << " after " << it
          << " Newton iterations, tolerance " << s.nonlinear_tolerance << " relative";
    if (!std::isfinite(norm) || norm > divergence_factor * r0) {
      newton_assembly = false;
      throw NonlinearSolveError("FEM: the Mohr-Coulomb Newton iteration diverged (" + state.str() +
                                ")");
    }
    if (it == s.max_nonlinear_iterations) {
      newton_assembly = false;
      throw NonlinearSolveError("FEM: the Mohr-Coulomb Newton iteration did not converge in " +
                                std::to_string(s.max_nonlinear_iterations) +
                                " iterations (Maximum nonlinear iterations; " + state.str() + ")");
    }
    solve_linear();
    x = owned_solution;
  }
}

template <int dim>
std::pair<typename DoFHandler<dim>::active_cell_iterator, Point<dim>> BiotSolver<dim>::Impl::locate(
    const Point<dim>& x) const {
  if (!cache) {
    cache = std::make_unique<GridTools::Cache<dim>>(tria, *mapping);
  }
  const typename DoFHandler<dim>::active_cell_iterator none = dof_handler.end();
  std::pair<typename Triangulation<dim>::active_cell_iterator, Point<dim>> found;
  try {
    found = GridTools::find_active_cell_around_point(*cache, x);
  } catch (...) {
    return {none, Point<dim>()};
  }
  if (found.first == tria.end() || found.first.state() != IteratorState::valid) {
    return {none, Point<dim>()};
  }
  auto to_dof_cell = [&](const typename Triangulation<dim>::active_cell_iterator& c) {
    return
        typename DoFHandler<dim>::active_cell_iterator(&tria, c->level(), c->index(), &dof_handler);
  };
  if (found.first->is_locally_owned()) {
    return {to_dof_cell(found.first), found.second};
  }
  // On a face or vertex shared with an owned cell the search may have returned a neighbour.
  const auto all = GridTools::find_all_active_cells_around_point(
      *mapping, static_cast<const Triangulation<dim>&>(tria), x, 1e-10, found);
  for (const auto& [cell, unit] : all) {
    if (cell->is_locally_owned()) {
      return {to_dof_cell(cell), unit};
    }
  }
  return {none, Point<dim>()};
}

template <int dim>
std::vector<typename BiotSolver<dim>::Impl::Located> BiotSolver<dim>::Impl::locate_points(
    const std::vector<Point<dim>>& points, const char* what) const {
  const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
  std::vector<Located> out(points.size());
  std::vector<unsigned int> owner(points.size(), n_ranks);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto [cell, unit] = locate(points[k]);
    if (cell != dof_handler.end()) {
      owner[k] = rank();
      out[k].cell = cell;
      out[k].unit = unit;
    }
  }
  if (n_ranks > 1) {
    Utilities::MPI::min(owner, comm, owner);
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (owner[k] == n_ranks) {
      std::ostringstream msg;
      msg << what << ": point (";
      for (int d = 0; d < dim; ++d) {
        msg << (d ? ", " : "") << points[k][d];
      }
      msg << ") m is outside the mesh";
      throw std::out_of_range(msg.str());
    }
    out[k].owner = owner[k];
  }
  return out;
}

template <int dim>
void BiotSolver<dim>::Impl::require_boundary(BoundaryId boundary, const std::string& what) const {
  const auto present = prm.mesh.boundaries(dim);
  if (std::find(present.begin(), present.end(), boundary) != present.end()) {
    return;
  }
  std::string allowed = "a boundary of this mesh:";
  for (const auto b : present) {
    allowed += " '" + boundary_name(b) + "'";
  }
  throw std::invalid_argument(not_allowed(what + "/boundary", boundary_name(boundary), allowed));
}

template <int dim>
void BiotSolver<dim>::Impl::require_circular_boundary(BoundaryId boundary,
                                                      const std::string& what) const {
  if (prm.mesh.geometry == Geometry::column) {
    throw std::invalid_argument(
        not_allowed(what + "/boundary", boundary_name(boundary),
                    "a circular boundary of an annulus or quarter annulus (FEM mesh/Geometry is "
                    "column): the values are interpolated in the polar angle"));
  }
  require_boundary(boundary, what);
  if (boundary != BoundaryId::well && boundary != BoundaryId::interface &&
      boundary != BoundaryId::outer) {
    throw std::invalid_argument(
        not_allowed(what + "/boundary", boundary_name(boundary),
                    "a circular boundary ('well', 'interface' or 'outer'): the values are "
                    "interpolated in the polar angle, which is constant on a plane boundary"));
  }
}

template <int dim>
std::vector<typename BiotSolver<dim>::Impl::Located> BiotSolver<dim>::Impl::locate_on_boundary(
    BoundaryId boundary, const std::vector<std::array<double, 3>>& points, const char* what) const {
  const auto id = static_cast<types::boundary_id>(boundary);
  const double scale = mesh_scale();
  const bool circle = prm.mesh.geometry != Geometry::column &&
                      (boundary == BoundaryId::well || boundary == BoundaryId::interface ||
                       boundary == BoundaryId::outer);
  const double radius =
      boundary == BoundaryId::outer ? prm.mesh.outer_radius : prm.mesh.inner_radius;
  // A plane boundary: its axis and position.
  int axis = -1;
  double plane = 0.0;
  if (!circle) {
    axis = normal_axis(boundary, dim);
    if (boundary == BoundaryId::right) {
      plane = prm.mesh.width;
    } else if (boundary == BoundaryId::back) {
      plane = prm.mesh.width;
    } else if (boundary == BoundaryId::top) {
      plane = prm.mesh.height;
    }
  }
  // This rank's cells with a face on the boundary, and their bounding boxes widened by a tenth
  // of the cell size (the curved faces bulge out of the vertices' box).
  std::vector<std::tuple<typename DoFHandler<dim>::active_cell_iterator, BoundingBox<dim>,
                         std::vector<unsigned int>>>
      candidates;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    std::vector<unsigned int> faces;
    for (const auto f : cell->face_indices()) {
      if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == id) {
        faces.push_back(f);
      }
    }
    if (!faces.empty()) {
      BoundingBox<dim> box = cell->bounding_box();
      box.extend(0.1 * cell->diameter());
      candidates.emplace_back(cell, box, faces);
    }
  }
  const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
  std::vector<Located> out(points.size());
  std::vector<unsigned int> owner(points.size(), n_ranks);
  auto describe = [&](std::size_t k) {
    std::ostringstream msg;
    msg << what << ": point (";
    for (int d = 0; d < dim; ++d) {
      msg << (d ? ", " : "") << points[k][d];
    }
    msg << ") m";
    return msg.str();
  };
  for (std::size_t k = 0; k < points.size(); ++k) {
    Point<dim> x;
    for (int d = 0; d < dim; ++d) {
      x[d] = points[k][d];
    }
    double distance = 0.0;
    if (circle) {
      const double r = std::hypot(x[0], x[1]);
      distance = std::abs(r - radius);
      if (r > 0.0) {
        x[0] *= radius / r;
        x[1] *= radius / r;
      }
    } else {
      distance = std::abs(x[axis] - plane);
      x[axis] = plane;
    }
    if (!(distance <= 1e-6 * scale)) {
      std::ostringstream msg;
      msg << describe(k) << " is " << distance << " m from boundary '" << boundary_name(boundary)
          << "' (at most 1e-6 times " << scale << " m is allowed)";
      throw std::out_of_range(msg.str());
    }
    for (const auto& [cell, box, faces] : candidates) {
      if (!box.point_inside(x)) {
        continue;
      }
      Point<dim> unit;
      try {
        unit = mapping->transform_real_to_unit_cell(cell, x);
      } catch (...) {
        continue;
      }
      // On one of the cell's boundary faces: the normal reference coordinate within 1 % of the
      // cell (the mapped faces approximate the exact circle to a higher order than that), the
      // others inside the face.
      bool found = false;
      for (const unsigned int f : faces) {
        const unsigned int normal = GeometryInfo<dim>::unit_normal_direction[f];
        const double side = f % 2 == 0 ? 0.0 : 1.0;
        bool inside = std::abs(unit[normal] - side) <= 1e-2;
        for (int d = 0; d < dim && inside; ++d) {
          inside =
              static_cast<unsigned int>(d) == normal || (unit[d] >= -1e-8 && unit[d] <= 1.0 + 1e-8);
        }
        if (inside) {
          for (int d = 0; d < dim; ++d) {
            unit[d] = std::clamp(unit[d], 0.0, 1.0);
          }
          unit[normal] = side;
          found = true;
          break;
        }
      }
      if (found) {
        owner[k] = rank();
        out[k].cell = cell;
        out[k].unit = unit;
        break;
      }
    }
  }
  if (n_ranks > 1) {
    Utilities::MPI::min(owner, comm, owner);
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (owner[k] == n_ranks) {
      throw std::out_of_range(describe(k) + " is not on a face of boundary '" +
                              boundary_name(boundary) + "'");
    }
    out[k].owner = owner[k];
  }
  return out;
}

template <int dim>
std::vector<double> BiotSolver<dim>::Impl::pressure_component_at(
    const TrilinosVector& field, const std::vector<Located>& located) const {
  const unsigned int dofs_per_cell = fe->n_dofs_per_cell();
  std::vector<unsigned int> pressure_shapes;
  for (unsigned int i = 0; i < dofs_per_cell; ++i) {
    if (fe->system_to_component_index(i).first == static_cast<unsigned int>(dim)) {
      pressure_shapes.push_back(i);
    }
  }
  Vector<double> local(dofs_per_cell);
  std::vector<double> out(located.size(), 0.0);
  for (std::size_t k = 0; k < located.size(); ++k) {
    if (located[k].owner != rank()) {
      continue;
    }
    located[k].cell->get_dof_values(field, local);
    for (const unsigned int i : pressure_shapes) {
      out[k] += local[i] * fe->shape_value_component(i, located[k].unit, dim);
    }
  }
  if (Utilities::MPI::n_mpi_processes(comm) > 1) {
    Utilities::MPI::sum(out, comm, out);
  }
  return out;
}

template <int dim>
TrilinosVector BiotSolver<dim>::Impl::nodal_boundary_flux_density(BoundaryId boundary) const {
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);
  const auto id = static_cast<types::boundary_id>(boundary);
  const IndexSet dofs =
      DoFTools::extract_boundary_dofs(dof_handler, fe->component_mask(p_ex), {id});
  const QGauss<dim> quadrature(degree_u + 1);
  const QGauss<dim - 1> face_quadrature(degree_u + 1);
  FEValues<dim> fv(*mapping, *fe, quadrature, update_values | update_gradients | update_JxW_values);
  FEFaceValues<dim> ffv(*mapping, *fe, face_quadrature, update_values | update_JxW_values);
  const unsigned int n_q = quadrature.size();
  const unsigned int dofs_per_cell = fe->n_dofs_per_cell();
  std::vector<types::global_dof_index> cell_dofs(dofs_per_cell);
  std::vector<Tensor<1, dim>> grad_p(n_q);
  std::vector<double> p_new(n_q), p_old(n_q), div_new(n_q), div_old(n_q);
  PoroelasticCoefficients coef;
  evaluate_linear_poroelastic(prm.material, n_q, coef);
  const bool transient = last_dt > 0.0;
  const double source = prm.sources.fluid_source;
  // Residual fluxes F_i and boundary masses m_i = int_G w_i, added over ranks.
  TrilinosVector flux(owned, comm), mass(owned, comm);
  std::vector<types::global_dof_index> rows;
  std::vector<double> f_values, m_values;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    cell->get_dof_indices(cell_dofs);
    std::vector<unsigned int> weighted;
    for (unsigned int i = 0; i < dofs_per_cell; ++i) {
      if (dofs.is_element(cell_dofs[i])) {
        weighted.push_back(i);
      }
    }
    if (weighted.empty()) {
      continue;
    }
    fv.reinit(cell);
    fv[p_ex].get_function_gradients(solution, grad_p);
    if (transient) {
      fv[p_ex].get_function_values(solution, p_new);
      fv[p_ex].get_function_values(old_solution, p_old);
      fv[u_ex].get_function_divergences(solution, div_new);
      fv[u_ex].get_function_divergences(old_solution, div_old);
    }
    rows.clear();
    f_values.assign(weighted.size(), 0.0);
    m_values.assign(weighted.size(), 0.0);
    for (std::size_t j = 0; j < weighted.size(); ++j) {
      const unsigned int i = weighted[j];
      rows.push_back(cell_dofs[i]);
      for (unsigned int q = 0; q < n_q; ++q) {
        const double w = fv[p_ex].value(i, q);
        double integrand = source * w - coef.mobility[q] * (grad_p[q] * fv[p_ex].gradient(i, q));
        if (transient) {
          integrand -= (coef.inverse_biot_modulus[q] * (p_new[q] - p_old[q]) +
                        coef.biot_coefficient[q] * (div_new[q] - div_old[q])) /
                       last_dt * w;
        }
        f_values[j] += integrand * fv.JxW(q);
      }
    }
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() != id) {
        continue;
      }
      ffv.reinit(cell, f);
      for (std::size_t j = 0; j < weighted.size(); ++j) {
        for (unsigned int q = 0; q < face_quadrature.size(); ++q) {
          m_values[j] += ffv[p_ex].value(weighted[j], q) * ffv.JxW(q);
        }
      }
    }
    flux.add(rows, f_values);
    mass.add(rows, m_values);
  }
  flux.compress(VectorOperation::add);
  mass.compress(VectorOperation::add);
  TrilinosVector density(owned, comm);
  for (const auto i : owned) {
    const double m = mass(i);
    if (i >= n_u && m > 0.0) {
      density(i) = flux(i) / m;
    }
  }
  density.compress(VectorOperation::insert);
  TrilinosVector ghosted(owned, relevant, comm);
  ghosted = density;
  return ghosted;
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
  std::vector<Point<dim>> x(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (int d = 0; d < dim; ++d) {
      x[k][d] = points[k][d];
    }
  }
  const auto located = im.locate_points(x, "BiotSolver::set_point_forces");
  im.point_loads.clear();
  const FEValuesExtractors::Vector u_ex(0);
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (located[k].owner != im.rank()) {
      continue;
    }
    Tensor<1, dim> f;
    for (int d = 0; d < dim; ++d) {
      f[d] = forces[k][d];
    }
    const auto& cell = located[k].cell;
    const Point<dim>& unit = located[k].unit;
    FEValues<dim> fv(*im.mapping, *im.fe, Quadrature<dim>(unit), update_values);
    fv.reinit(cell);
    Vector<double> load(im.fe->n_dofs_per_cell());
    for (unsigned int i = 0; i < load.size(); ++i) {
      load[i] = f * fv[u_ex].value(i, 0);
    }
    std::vector<types::global_dof_index> dofs(load.size());
    cell->get_dof_indices(dofs);
    im.point_loads.emplace_back(dofs, load);
  }
}

template <int dim>
void BiotSolver<dim>::set_boundary_flux_at_points(BoundaryId boundary,
                                                  const std::vector<std::array<double, 3>>& points,
                                                  const std::vector<double>& flux) {
  auto& im = *impl_;
  const std::string what = "BiotSolver::set_boundary_flux_at_points";
  im.require_circular_boundary(boundary, what);
  const AngularInterpolant q_n(points, flux, im.prm.mesh.geometry == Geometry::annulus, what);
  auto& conditions = im.prm.boundary.hydraulic;
  bool had_pressure = false;
  for (const auto& c : conditions) {
    had_pressure = had_pressure || (c.boundary == boundary && c.type == HydraulicType::pressure);
  }
  conditions.erase(
      std::remove_if(conditions.begin(), conditions.end(),
                     [&](const HydraulicCondition& c) { return c.boundary == boundary; }),
      conditions.end());
  HydraulicCondition c;
  c.boundary = boundary;
  c.type = HydraulicType::flux;
  c.flux_function = [q_n](const std::array<double, 3>& x) { return q_n(x); };
  conditions.push_back(c);
  if (had_pressure) {
    im.setup_constraints();  // the boundary's pressure nodes are free now
  }
}

template <int dim>
void BiotSolver<dim>::set_boundary_normal_stress_at_points(
    BoundaryId boundary, const std::vector<std::array<double, 3>>& points,
    const std::vector<double>& normal_stress) {
  auto& im = *impl_;
  const std::string what = "BiotSolver::set_boundary_normal_stress_at_points";
  im.require_circular_boundary(boundary, what);
  const AngularInterpolant sigma_n(points, normal_stress, im.prm.mesh.geometry == Geometry::annulus,
                                   what);
  auto& conditions = im.prm.boundary.mechanical;
  bool had_constraint = false;
  for (const auto& c : conditions) {
    had_constraint =
        had_constraint ||
        (c.boundary == boundary &&
         (c.type == MechanicalType::fixed || c.type == MechanicalType::roller ||
          c.type == MechanicalType::displacement || c.type == MechanicalType::rigid_platen));
  }
  conditions.erase(
      std::remove_if(conditions.begin(), conditions.end(),
                     [&](const MechanicalCondition& c) { return c.boundary == boundary; }),
      conditions.end());
  MechanicalCondition c;
  c.boundary = boundary;
  c.type = MechanicalType::normal_stress;
  c.normal_stress_function = [sigma_n](const std::array<double, 3>& x) { return sigma_n(x); };
  conditions.push_back(c);
  if (had_constraint) {
    im.setup_constraints();  // the boundary's displacements are free now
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
LoadPathStatistics BiotSolver<dim>::solve_load_path(
    const std::function<BoundaryConditions(double)>& loading, unsigned int n_steps,
    bool undrained) {
  if (n_steps == 0) {
    throw std::invalid_argument("BiotSolver::solve_load_path: n_steps must be at least 1");
  }
  const double nominal = 1.0 / n_steps;
  const double min_fraction = impl_->prm.solver.min_load_step_fraction;
  LoadPathStatistics stats;
  double level = 0.0, size = nominal;
  // Levels are compared with a margin of rounding: the last increment ends at exactly 1.
  while (level < 1.0 - 1e-12) {
    const double target = std::min(1.0, level + size);
    const BiotState saved = save_state();
    set_boundary_conditions(loading(target));
    try {
      if (undrained) {
        solve_undrained();
      } else {
        solve_steady();
      }
    } catch (const NonlinearSolveError& e) {
      stats.nonlinear_iterations += last_nonlinear_iterations();
      stats.linear_iterations += last_statistics().linear_iterations;
      restore_state(saved);
      const double fraction = (target - level) / nominal;
      if (0.5 * fraction < min_fraction * (1.0 - 1e-12)) {
        std::ostringstream msg;
        msg << "FEM: the loading stops at load level " << level
            << " (0: the initial state, 1: the final loading): the increment to " << target << ", "
            << fraction
            << " of a load step, failed, and Minimum load step fraction = " << min_fraction
            << " allows no smaller one. " << e.what();
        throw NonlinearSolveError(msg.str());
      }
      ++stats.cuts;
      size = 0.5 * (target - level);
      continue;
    }
    stats.nonlinear_iterations += last_nonlinear_iterations();
    stats.linear_iterations += last_statistics().linear_iterations;
    ++stats.increments;
    stats.smallest_increment = std::min(stats.smallest_increment, (target - level) / nominal);
    level = target;
    size = std::min(nominal, 2.0 * size);
  }
  return stats;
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
  return impl_->tria.n_global_active_cells();
}

template <int dim>
std::vector<FieldSample> BiotSolver<dim>::evaluate(
    const std::vector<std::array<double, 3>>& points) const {
  auto& im = *impl_;
  std::vector<Point<dim>> xs(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (int d = 0; d < dim; ++d) {
      xs[k][d] = points[k][d];
    }
  }
  const auto located = im.locate_points(xs, "FEM evaluate");
  std::vector<FieldSample> out(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (located[k].owner != im.rank()) {
      continue;
    }
    const Point<dim>& x = xs[k];
    const auto& cell = located[k].cell;
    const Quadrature<dim> unit(located[k].unit);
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
  if (Utilities::MPI::n_mpi_processes(im.comm) == 1) {
    return out;
  }
  // Every rank returns every sample: the owner's values, summed with zeros elsewhere.
  constexpr std::size_t n_fields = 20;
  std::vector<double> flat(n_fields * out.size(), 0.0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    double* f = &flat[n_fields * k];
    const FieldSample& s = out[k];
    std::copy(s.displacement.begin(), s.displacement.end(), f);
    f[3] = s.pressure;
    std::copy(s.pressure_gradient.begin(), s.pressure_gradient.end(), f + 4);
    std::copy(s.total_stress.begin(), s.total_stress.end(), f + 7);
    std::copy(s.effective_stress.begin(), s.effective_stress.end(), f + 13);
    f[19] = s.yield_function;
  }
  Utilities::MPI::sum(flat, im.comm, flat);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double* f = &flat[n_fields * k];
    FieldSample& s = out[k];
    std::copy(f, f + 3, s.displacement.begin());
    s.pressure = f[3];
    std::copy(f + 4, f + 7, s.pressure_gradient.begin());
    std::copy(f + 7, f + 13, s.total_stress.begin());
    std::copy(f + 13, f + 19, s.effective_stress.begin());
    s.yield_function = f[19];
  }
  return out;
}

template <int dim>
std::vector<double> BiotSolver<dim>::pressure_at(
    const std::vector<std::array<double, 3>>& points) const {
  const auto& im = *impl_;
  std::vector<Point<dim>> xs(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (int d = 0; d < dim; ++d) {
      xs[k][d] = points[k][d];
    }
  }
  const auto located = im.locate_points(xs, "BiotSolver::pressure_at");
  return im.pressure_component_at(im.solution, located);
}

template <int dim>
std::vector<double> BiotSolver<dim>::boundary_flux_density_at(
    BoundaryId boundary, const std::vector<std::array<double, 3>>& points) const {
  const auto& im = *impl_;
  im.require_boundary(boundary, "BiotSolver::boundary_flux_density_at");
  const auto located =
      im.locate_on_boundary(boundary, points, "BiotSolver::boundary_flux_density_at");
  const TrilinosVector density = im.nodal_boundary_flux_density(boundary);
  // The Q1 trace: on a face, the shape functions of the nodes off the face vanish.
  return im.pressure_component_at(density, located);
}

template <int dim>
void BiotSolver<dim>::pressure_nodes(std::vector<std::array<double, 3>>& points,
                                     std::vector<double>& pressures) const {
  const auto& im = *impl_;
  std::map<types::global_dof_index, Point<dim>> support;
  DoFTools::map_dofs_to_support_points(*im.mapping, im.dof_handler, support);
  // (dof, x, y, z, p) of this rank's pressure dofs, gathered from all ranks, sorted by dof.
  std::vector<double> mine;
  for (const auto& [dof, x] : support) {
    if (dof >= im.n_u && im.owned.is_element(dof)) {
      const auto a = to_array(x);
      mine.insert(mine.end(), {static_cast<double>(dof), a[0], a[1], a[2], im.solution[dof]});
    }
  }
  std::vector<std::array<double, 5>> merged;
  for (const auto& part : Utilities::MPI::all_gather(im.comm, mine)) {
    for (std::size_t k = 0; k + 4 < part.size(); k += 5) {
      merged.push_back({{part[k], part[k + 1], part[k + 2], part[k + 3], part[k + 4]}});
    }
  }
  std::sort(merged.begin(), merged.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  points.clear();
  pressures.clear();
  for (const auto& v : merged) {
    points.push_back({{v[1], v[2], v[3]}});
    pressures.push_back(v[4]);
  }
}

template <int dim>
double BiotSolver<dim>::boundary_flux(BoundaryId boundary) const {
  // Consistent (residual) flux: with w = 1 at the pressure nodes of the boundary and 0 elsewhere,
  // the mass balance gives  int_G q_out w = -int (storage rate) w - int (k/mu) grad p . grad w,
  // which converges faster than the gradient of p evaluated on the boundary. Each rank integrates
  // over its own cells; the parts are added.
  const auto& im = *impl_;
  const FEValuesExtractors::Vector u_ex(0);
  const FEValuesExtractors::Scalar p_ex(dim);
  const IndexSet dofs = DoFTools::extract_boundary_dofs(
      im.dof_handler, im.fe->component_mask(p_ex), {static_cast<types::boundary_id>(boundary)});
  const QGauss<dim> quadrature(im.degree_u + 1);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature,
                   update_values | update_gradients | update_JxW_values);
  const unsigned int n_q = quadrature.size();
  const unsigned int dofs_per_cell = im.fe->n_dofs_per_cell();
  std::vector<types::global_dof_index> cell_dofs(dofs_per_cell);
  std::vector<Tensor<1, dim>> grad_p(n_q);
  std::vector<double> p_new(n_q), p_old(n_q), div_new(n_q), div_old(n_q);
  PoroelasticCoefficients coef;
  evaluate_linear_poroelastic(im.prm.material, n_q, coef);
  const bool transient = im.last_dt > 0.0;
  double flux = 0.0;
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    cell->get_dof_indices(cell_dofs);
    std::vector<unsigned int> weighted;
    for (unsigned int i = 0; i < dofs_per_cell; ++i) {
      if (dofs.is_element(cell_dofs[i])) {
        weighted.push_back(i);
      }
    }
    if (weighted.empty()) {
      continue;
    }
    fv.reinit(cell);
    fv[p_ex].get_function_gradients(im.solution, grad_p);
    if (transient) {
      fv[p_ex].get_function_values(im.solution, p_new);
      fv[p_ex].get_function_values(im.old_solution, p_old);
      fv[u_ex].get_function_divergences(im.solution, div_new);
      fv[u_ex].get_function_divergences(im.old_solution, div_old);
    }
    for (unsigned int q = 0; q < n_q; ++q) {
      double w = 0.0;
      Tensor<1, dim> grad_w;
      for (const unsigned int i : weighted) {
        w += fv[p_ex].value(i, q);
        grad_w += fv[p_ex].gradient(i, q);
      }
      double integrand = -coef.mobility[q] * (grad_p[q] * grad_w);
      if (transient) {
        integrand -= (coef.inverse_biot_modulus[q] * (p_new[q] - p_old[q]) +
                      coef.biot_coefficient[q] * (div_new[q] - div_old[q])) /
                     im.last_dt * w;
      }
      flux += integrand * fv.JxW(q);
    }
  }
  // Prescribed flux on other boundaries sharing nodes with this one is not subtracted: named
  // boundaries with flux conditions should not touch the one measured.
  return Utilities::MPI::sum(flux, im.comm);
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
  std::vector<double> force(3, 0.0);
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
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
  Utilities::MPI::sum(force, im.comm, force);
  return {{force[0], force[1], force[2]}};
}

template <int dim>
ErrorNorms BiotSolver<dim>::errors(const ExactSolution& exact) const {
  const auto& im = *impl_;
  const QGauss<dim> quadrature(im.degree_u + 2);
  FEValues<dim> fv(*im.mapping, *im.fe, quadrature,
                   update_values | update_quadrature_points | update_JxW_values);
  std::vector<Vector<double>> values(quadrature.size(), Vector<double>(dim + 1));
  std::vector<double> sq(4, 0.0);  // squared norms, in the order of ErrorNorms
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    fv.reinit(cell);
    fv.get_function_values(im.solution, values);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const auto x = to_array(fv.quadrature_point(q));
      const double w = fv.JxW(q);
      if (exact.displacement) {
        const auto u = exact.displacement(x);
        for (int d = 0; d < dim; ++d) {
          sq[0] += (values[q][d] - u[d]) * (values[q][d] - u[d]) * w;
          sq[1] += u[d] * u[d] * w;
        }
      }
      if (exact.pressure) {
        const double p = exact.pressure(x);
        sq[2] += (values[q][dim] - p) * (values[q][dim] - p) * w;
        sq[3] += p * p * w;
      }
    }
  }
  Utilities::MPI::sum(sq, im.comm, sq);
  ErrorNorms e;
  e.displacement_l2 = std::sqrt(sq[0]);
  e.displacement_l2_exact = std::sqrt(sq[1]);
  e.pressure_l2 = std::sqrt(sq[2]);
  e.pressure_l2_exact = std::sqrt(sq[3]);
  return e;
}

template <int dim>
std::string BiotSolver<dim>::output(const std::string& record_basename) const {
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
  if (record_basename.empty()) {
    data_out.write_vtu(out);
  } else {
    std::vector<std::string> pieces;
    for (unsigned int r = 0; r < n_ranks(); ++r) {
      pieces.push_back(record_basename + "." + std::to_string(r) + ".vtu");
    }
    data_out.write_pvtu_record(out, pieces);
  }
  return out.str();
}

template <int dim>
std::string BiotSolver<dim>::vtu() const {
  return output("");
}

template <int dim>
std::string BiotSolver<dim>::pvtu(const std::string& basename) const {
  return output(basename);
}

template <int dim>
unsigned int BiotSolver<dim>::n_ranks() const {
  return Utilities::MPI::n_mpi_processes(impl_->comm);
}

template <int dim>
unsigned int BiotSolver<dim>::rank() const {
  return impl_->rank();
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
  std::vector<double> mine;  // x, y, z, |eps_p| of this rank's quadrature points
  for (const auto& cell : im.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) {
      continue;
    }
    fv.reinit(cell);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const Voigt& t = im.tau_committed[cell->active_cell_index() * im.n_q_cell + q];
      double norm = 0.0;
      for (int k = 0; k < 6; ++k) {
        norm += t[k] * t[k] * (k < 3 ? 1.0 : 2.0);
      }
      const auto x = to_array(fv.quadrature_point(q));
      mine.insert(mine.end(), {x[0], x[1], x[2], std::sqrt(norm) / two_g});
    }
  }
  for (const auto& part : Utilities::MPI::all_gather(im.comm, mine)) {
    for (std::size_t k = 0; k + 3 < part.size(); k += 4) {
      points.push_back({{part[k], part[k + 1], part[k + 2]}});
      plastic_strain.push_back(part[k + 3]);
    }
  }
}

template <int dim>
unsigned int BiotSolver<dim>::last_nonlinear_iterations() const {
  return impl_->last_iterations;
}

template <int dim>
std::vector<double> BiotSolver<dim>::last_nonlinear_residuals() const {
  return impl_->last_residuals;
}

template <int dim>
SolveStatistics BiotSolver<dim>::last_statistics() const {
  SolveStatistics s = impl_->stats;
  s.nonlinear_iterations = impl_->last_iterations;
  return s;
}

template <int dim>
BiotState BiotSolver<dim>::save_state() const {
  const auto& im = *impl_;
  BiotState s;
  TrilinosVector old_owned(im.owned, im.comm);
  old_owned = im.old_solution;
  s.solution.assign(im.owned_solution.begin(), im.owned_solution.end());
  s.old_solution.assign(old_owned.begin(), old_owned.end());
  s.time = im.time;
  s.plastic_stress.reserve(6 * im.tau_committed.size());
  for (const auto& t : im.tau_committed) {
    s.plastic_stress.insert(s.plastic_stress.end(), t.begin(), t.end());
  }
  return s;
}

template <int dim>
void BiotSolver<dim>::restore_state(const BiotState& state) {
  auto& im = *impl_;
  if (state.solution.size() != im.owned.n_elements() ||
      state.old_solution.size() != im.owned.n_elements()) {
    throw std::invalid_argument("BiotSolver::restore_state: state has the wrong size");
  }
  std::copy(state.solution.begin(), state.solution.end(), im.owned_solution.begin());
  im.solution = im.owned_solution;
  TrilinosVector old_owned(im.owned, im.comm);
  std::copy(state.old_solution.begin(), state.old_solution.end(), old_owned.begin());
  im.old_solution = old_owned;
  im.time = state.time;
  if (state.plastic_stress.size() == 6 * im.tau_committed.size()) {
    for (std::size_t i = 0; i < im.tau_committed.size(); ++i) {
      std::copy(state.plastic_stress.begin() + 6 * i, state.plastic_stress.begin() + 6 * i + 6,
                im.tau_committed[i].begin());
    }
  }
}

template class BiotSolver<2>;
template class BiotSolver<3>;

}  // namespace sandbridge::fem
