#pragma once
// Reading a case: every scene's parameters are declared in one deal.II ParameterHandler, then a
// .prm or .json file and --set overrides are applied line by line, so that each error can name
// the file, the line, the parameter, the value and what is allowed, and an unknown key can be
// answered with the nearest valid one.

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace dealii {
class ParameterHandler;
}

namespace sandbridge::apps {

/// A mistake in a case file or on the command line; the message is ready for the user.
class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DeclaredEntry {
  std::string path;  ///< "Section/Subsection/Name"
  std::string default_value;
  std::string pattern;  ///< deal.II's description of what is allowed
  std::string documentation;
};

class CaseReader {
 public:
  /// Declares the top-level "Scene" selector and every scene's parameters.
  CaseReader();
  ~CaseReader();

  /// Applies a .prm or .json file. Throws CaseError.
  void read_file(const std::string& path);
  /// Applies one "Section/Key=value" override. Throws CaseError.
  void set_override(const std::string& assignment);

  dealii::ParameterHandler& handler() { return *prm_; }
  const std::vector<DeclaredEntry>& declared() const { return declared_; }
  /// The parameter set as used, as nested JSON objects of strings.
  /// The values of the sections `scene_parameters` declares (and the top-level entries), typed:
  /// a value that reads wholly as a number is a number, "true"/"false" a boolean, the rest text.
  nlohmann::json values_as_json(const dealii::ParameterHandler& scene_parameters) const;
  /// The parameter set as used, as a .prm file.
  std::string values_as_prm() const;

  /// Where a parameter's value came from: "FILE:LINE" (or "FILE: KEY" for JSON) or
  /// "--set 'Path=value'", the last that set it; "" when it keeps its default. `parameter` is a
  /// path ("Sample/seed") or, as some checks name it, a bare key ("seed"), which is found when
  /// exactly one parameter of that key was set.
  std::string source_of(const std::string& parameter) const;

  /// The declared path nearest to a mistyped one (edit distance), or "" when none is close.
  std::string nearest_path(const std::string& path) const;
  /// Likewise for a subsection path ("Section/Subsection").
  std::string nearest_section(const std::string& section) const;

 private:
  void set_value(const std::string& path, const std::string& value, const std::string& where);
  void read_prm(const std::string& path);
  void read_json(const std::string& path);

  std::unique_ptr<dealii::ParameterHandler> prm_;
  std::vector<DeclaredEntry> declared_;
  std::map<std::string, std::string> sources_;  ///< path -> where it was last set
};

/// Edit distance (insertions, deletions, substitutions), case-insensitive.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace sandbridge::apps
