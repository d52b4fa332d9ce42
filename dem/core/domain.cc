#include "dem/core/domain.h"

#include <cstdio>
#include <string>

namespace sandbridge::dem {

void Domain::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Domain");
  const char* axes[] = {"x", "y", "z"};
  for (const char* a : axes) {
    s.declare_real(std::string("lower ") + a, 0.0, -1.0e6, 1.0e6, "m",
                   std::string("Lower bound of the box along ") + a + ".");
    s.declare_real(std::string("upper ") + a, 1.0, -1.0e6, 1.0e6, "m",
                   std::string("Upper bound of the box along ") + a + ".");
    s.declare_bool(std::string("periodic ") + a, false,
                   std::string("Whether the box is periodic along ") + a + ".");
  }
  s.leave_subsection();
}

void Domain::parse_parameters(const ParameterValues& v_in) {
  ParameterValues v = v_in;
  v.enter_subsection("Domain");
  set({v.get_real("lower x"), v.get_real("lower y"), v.get_real("lower z")},
      {v.get_real("upper x"), v.get_real("upper y"), v.get_real("upper z")},
      {v.get_bool("periodic x"), v.get_bool("periodic y"), v.get_bool("periodic z")});
}

void Domain::set(const Vec3& lower, const Vec3& upper, std::array<bool, 3> periodic) {
  const double l[3] = {upper.x - lower.x, upper.y - lower.y, upper.z - lower.z};
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    if (!(l[a] > 0.0)) {
      char b[64];
      std::snprintf(b, sizeof b, "%.6g", l[a]);
      throw InputError(std::string("Domain/upper ") + names[a], b,
                       "an upper bound above the lower bound (length > 0)");
    }
  lower_ = lower;
  upper_ = upper;
  L_ = {l[0], l[1], l[2]};
  periodic_ = periodic;
  for (int sx = -1; sx <= 1; ++sx)
    for (int sy = -1; sy <= 1; ++sy)
      for (int sz = -1; sz <= 1; ++sz)
        shifts_[shift_index(sx, sy, sz)] = {sx * L_.x, sy * L_.y, sz * L_.z};
}

}  // namespace sandbridge::dem
