// The meshes of BiotSolver: a full or quarter annulus around a well (2D, or extruded along z in
// 3D) on circular manifolds, or a rectangular column; and the named boundary ids their faces
// carry, which the boundary conditions refer to.

#include "fem/biot_solver_impl.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

namespace {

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

}  // namespace

namespace detail {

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

void make_mesh(const MeshParameters& m, Triangulation<2>& tria) {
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

void make_mesh(const MeshParameters& m, Triangulation<3>& tria) {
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

}  // namespace detail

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

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                                                         \
  template void BiotSolver<dim>::Impl::require_boundary(BoundaryId, const std::string&) const;   \
  template void BiotSolver<dim>::Impl::require_circular_boundary(BoundaryId, const std::string&) \
      const;
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
