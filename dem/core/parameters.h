#pragma once
// Parameter declarations for dem/ classes, without deal.II.
//
// dem/ must not include deal.II (docs/architecture.md), yet every class declares its own
// parameters where it uses them (typed, with ranges and units). A class fills a ParameterSchema in
// its static declare_parameters() and reads a ParameterValues in parse_parameters(). The bridge
// turns the schema into deal.II ParameterHandler entries and hands the parsed values back.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sandbridge::dem {

/// A number as input error messages show it (six significant digits).
std::string format_number(double value);

/// Bad user input: names the parameter, the value given and what is allowed.
class InputError : public std::invalid_argument {
 public:
  InputError(const std::string& parameter, const std::string& value, const std::string& allowed);
  const std::string& parameter() const { return parameter_; }

 private:
  std::string parameter_;
};

enum class ParameterKind { real, integer, boolean, selection, text };

struct ParameterEntry {
  std::vector<std::string> section;  ///< subsection path, outermost first
  std::string name;
  ParameterKind kind = ParameterKind::real;
  std::string default_value;
  double lower = 0.0;  ///< inclusive bounds for real and integer kinds
  double upper = 0.0;
  std::vector<std::string> choices;  ///< for selection
  std::string units;                 ///< "Pa", "m", "1" (dimensionless) or "" (not a quantity)
  std::string documentation;         ///< one sentence of meaning
};

/// The declarations of a set of classes. Subsections nest like the case file.
class ParameterSchema {
 public:
  void enter_subsection(const std::string& name) { section_.push_back(name); }
  void leave_subsection();

  void declare_real(const std::string& name, double default_value, double lower, double upper,
                    const std::string& units, const std::string& documentation);
  void declare_integer(const std::string& name, long default_value, long lower, long upper,
                       const std::string& documentation);
  void declare_bool(const std::string& name, bool default_value, const std::string& documentation);
  void declare_selection(const std::string& name, const std::string& default_value,
                         const std::vector<std::string>& choices, const std::string& documentation);
  void declare_text(const std::string& name, const std::string& default_value,
                    const std::string& documentation);

  const std::vector<ParameterEntry>& entries() const { return entries_; }

 private:
  void add(ParameterEntry entry);
  std::vector<std::string> section_;
  std::vector<ParameterEntry> entries_;
};

/// Parsed values by full path ("Section/Subsection/name"), with typed getters. The declared types
/// and ranges were enforced when the case file was read; the getters only convert.
class ParameterValues {
 public:
  void set(const std::string& full_path, const std::string& value) { values_[full_path] = value; }

  void enter_subsection(const std::string& name) { section_.push_back(name); }
  void leave_subsection();

  double get_real(const std::string& name) const;
  long get_integer(const std::string& name) const;
  bool get_bool(const std::string& name) const;
  std::string get_text(const std::string& name) const;

  /// "Section/Subsection/name" for a name in the current subsection, for error messages.
  std::string full_path(const std::string& name) const;

 private:
  const std::string& raw(const std::string& name) const;
  std::vector<std::string> section_;
  std::map<std::string, std::string> values_;
};

/// Values holding every declared default, keyed by full path: for tests and for programs that
/// build a model in code rather than from a case file.
ParameterValues default_values(const ParameterSchema& schema);

}  // namespace sandbridge::dem
