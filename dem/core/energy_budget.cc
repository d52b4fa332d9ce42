#include "dem/core/energy_budget.h"

#include <algorithm>
#include <cmath>

namespace sandbridge::dem {

double EnergyBudget::balance_error() const {
  const double now = kinetic + strain + contact_damping + friction + local_damping;
  const double scale = std::max(initial + std::abs(external_work), 1.0e-300);
  return (now - initial - external_work) / scale;
}

}  // namespace sandbridge::dem
