// Point location for BiotSolver: the cell of each point and the rank that evaluates it (the
// lowest rank that owns a cell around it), points on a named boundary placed on its faces, and
// the pressure component of a field at located points, the same answer on every rank.

#include "fem/biot_solver_impl.h"

#include <deal.II/base/bounding_box.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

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

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                                                          \
  template std::pair<DoFHandler<dim>::active_cell_iterator, Point<dim>>                           \
  BiotSolver<dim>::Impl::locate(const Point<dim>&) const;                                         \
  template std::vector<BiotSolver<dim>::Impl::Located> BiotSolver<dim>::Impl::locate_points(      \
      const std::vector<Point<dim>>&, const char*) const;                                         \
  template std::vector<BiotSolver<dim>::Impl::Located> BiotSolver<dim>::Impl::locate_on_boundary( \
      BoundaryId, const std::vector<std::array<double, 3>>&, const char*) const;                  \
  template std::vector<double> BiotSolver<dim>::Impl::pressure_component_at(                      \
      const TrilinosVector&, const std::vector<Located>&) const;
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
