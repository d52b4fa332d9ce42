// VTU and PVTU output of BiotSolver: displacement, pressure, total and effective stress
// (compression positive) and, with plasticity, the cell-averaged plastic strain.

#include "fem/biot_solver_impl.h"

#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace sandbridge::fem {

using namespace dealii;
using namespace detail;

namespace {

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

#define SANDBRIDGE_BIOT_INSTANTIATE(dim)                                  \
  template std::string BiotSolver<dim>::output(const std::string&) const; \
  template std::string BiotSolver<dim>::vtu() const;                      \
  template std::string BiotSolver<dim>::pvtu(const std::string&) const;
SANDBRIDGE_BIOT_FOR_EACH_DIM(SANDBRIDGE_BIOT_INSTANTIATE)
#undef SANDBRIDGE_BIOT_INSTANTIATE

}  // namespace sandbridge::fem
