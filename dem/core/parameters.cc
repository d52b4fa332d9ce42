#include "dem/core/parameters.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace sandbridge::dem {

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

InputError::InputError(const std::string& parameter, const std::string& value,
                       const std::string& allowed)
    : std::invalid_argument("parameter '" + parameter + "' = '" + value +
                            "' is not allowed: " + allowed),
      parameter_(parameter) {}

void ParameterSchema::leave_subsection() {
  if (section_.empty())
    throw std::logic_error("ParameterSchema: leave_subsection at top level");
  section_.pop_back();
}

void ParameterSchema::add(ParameterEntry entry) {
  entry.section = section_;
  entries_.push_back(std::move(entry));
}

void ParameterSchema::declare_real(const std::string& name, double default_value, double lower,
                                   double upper, const std::string& units,
                                   const std::string& documentation) {
  ParameterEntry e;
  e.name = name;
  e.kind = ParameterKind::real;
  // Ten significant digits: std::to_string would print 1e-9 as 0.000000.
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", default_value);
  e.default_value = buffer;
  e.lower = lower;
  e.upper = upper;
  e.units = units;
  e.documentation = documentation;
  add(std::move(e));
}

void ParameterSchema::declare_integer(const std::string& name, long default_value, long lower,
                                      long upper, const std::string& documentation) {
  ParameterEntry e;
  e.name = name;
  e.kind = ParameterKind::integer;
  e.default_value = std::to_string(default_value);
  e.lower = static_cast<double>(lower);
  e.upper = static_cast<double>(upper);
  e.units = "1";
  e.documentation = documentation;
  add(std::move(e));
}

void ParameterSchema::declare_bool(const std::string& name, bool default_value,
                                   const std::string& documentation) {
  ParameterEntry e;
  e.name = name;
  e.kind = ParameterKind::boolean;
  e.default_value = default_value ? "true" : "false";
  e.documentation = documentation;
  add(std::move(e));
}

void ParameterSchema::declare_selection(const std::string& name, const std::string& default_value,
                                        const std::vector<std::string>& choices,
                                        const std::string& documentation) {
  ParameterEntry e;
  e.name = name;
  e.kind = ParameterKind::selection;
  e.default_value = default_value;
  e.choices = choices;
  e.documentation = documentation;
  add(std::move(e));
}

void ParameterSchema::declare_text(const std::string& name, const std::string& default_value,
                                   const std::string& documentation) {
  ParameterEntry e;
  e.name = name;
  e.kind = ParameterKind::text;
  e.default_value = default_value;
  e.documentation = documentation;
  add(std::move(e));
}

void ParameterValues::leave_subsection() {
  if (section_.empty())
    throw std::logic_error("ParameterValues: leave_subsection at top level");
  section_.pop_back();
}

std::string ParameterValues::full_path(const std::string& name) const {
  std::string path;
  for (const auto& s : section_)
    path += s + "/";
  return path + name;
}

const std::string& ParameterValues::raw(const std::string& name) const {
  const auto it = values_.find(full_path(name));
  if (it == values_.end())
    throw std::logic_error("ParameterValues: '" + full_path(name) + "' was never declared");
  return it->second;
}

double ParameterValues::get_real(const std::string& name) const {
  const std::string& text = raw(name);
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE)
    throw InputError(full_path(name), text, "a real number");
  return value;
}

long ParameterValues::get_integer(const std::string& name) const {
  const std::string& text = raw(name);
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE)
    throw InputError(full_path(name), text, "an integer");
  return value;
}

bool ParameterValues::get_bool(const std::string& name) const {
  const std::string& text = raw(name);
  if (text == "true")
    return true;
  if (text == "false")
    return false;
  throw InputError(full_path(name), text, "true or false");
}

std::string ParameterValues::get_text(const std::string& name) const {
  return raw(name);
}

ParameterValues default_values(const ParameterSchema& schema) {
  ParameterValues values;
  for (const auto& e : schema.entries()) {
    std::string path;
    for (const auto& s : e.section)
      path += s + "/";
    values.set(path + e.name, e.default_value);
  }
  return values;
}

}  // namespace sandbridge::dem
