#include "apps/cli/case_reader.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "bridge/scenes/scene.h"

namespace sandbridge::apps {

namespace {

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos)
    return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(path);
  while (std::getline(in, part, '/'))
    parts.push_back(trim(part));
  return parts;
}

// Walks deal.II's JSON description of the declared parameters: subsections are objects without
// a "value" key, entries are objects with one.
void collect_entries(const nlohmann::json& node, const std::string& prefix,
                     std::vector<DeclaredEntry>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->is_object())
      continue;
    const std::string path = prefix.empty() ? it.key() : prefix + "/" + it.key();
    if (it->contains("value")) {
      DeclaredEntry e;
      e.path = path;
      e.default_value = it->value("default_value", "");
      e.pattern = it->value("pattern_description", "");
      e.documentation = it->value("documentation", "");
      out.push_back(std::move(e));
    } else {
      collect_entries(*it, path, out);
    }
  }
}

nlohmann::json handler_as_json(const dealii::ParameterHandler& prm) {
  std::ostringstream out;
  prm.print_parameters(out, dealii::ParameterHandler::OutputStyle::JSON);
  return nlohmann::json::parse(out.str());
}

// Keys that left the sections they were once set in. A case written for an older version sets
// them where they no longer are; the edit-distance guess would point at an unrelated key of the
// same section, so such a key is answered with where it went.
struct MovedKey {
  const char* old_name;
  const char* new_path;
  std::vector<const char*> old_sections;
};

const std::vector<MovedKey>& moved_keys() {
  static const std::vector<const char*> rig_sections = {
      "Sanding test",          "Calibration",  "Consolidation", "Oedometer",
      "Undrained compression", "SDP triaxial", "Walls"};
  static const std::vector<const char*> sdp_rig_sections = {"Oedometer", "Undrained compression",
                                                            "SDP triaxial"};
  static const std::vector<MovedKey> table = {
      {"unbalanced force tolerance", "Equilibrium/unbalanced force tolerance", rig_sections},
      {"stress tolerance", "Equilibrium/stress tolerance", rig_sections},
      {"max equilibrium steps", "Equilibrium/max steps", rig_sections},
      {"max steps", "Equilibrium/max steps", rig_sections},
      {"servo max velocity", "Equilibrium/servo max velocity", rig_sections},
      {"friction", "Contact/friction", sdp_rig_sections},
  };
  return table;
}

// Where an unknown key moved to, or "" when it is not one that moved.
std::string moved_to(const std::vector<std::string>& parts) {
  if (parts.size() < 2)
    return "";
  for (const auto& moved : moved_keys()) {
    if (parts.back() != moved.old_name)
      continue;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      for (const char* section : moved.old_sections)
        if (parts[i] == section)
          return moved.new_path;
  }
  return "";
}

// Whether a text reads as a nonzero real too small for a normal double (|x| < DBL_MIN): strtod
// flags it with ERANGE although it holds a value, and the DEM's reader refuses what strtod
// flags, so such a value is refused here once, for every scene, with the reason.
bool is_subnormal_real(const std::string& text) {
  if (text.empty())
    return false;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno == ERANGE && std::abs(value) < DBL_MIN;
}

}  // namespace

namespace {
std::size_t edit_distance_with(const std::string& a, const std::string& b, bool ignore_case) {
  const auto same = [ignore_case](char x, char y) {
    return ignore_case ? std::tolower(static_cast<unsigned char>(x)) ==
                             std::tolower(static_cast<unsigned char>(y))
                       : x == y;
  };
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] =
          std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The candidate nearest to text: fewest edits ignoring case, then fewest counting case.
std::string nearest_of(const std::string& text, const std::vector<std::string>& candidates) {
  std::string best;
  std::pair<std::size_t, std::size_t> best_score{std::string::npos, std::string::npos};
  for (const auto& c : candidates) {
    const std::pair<std::size_t, std::size_t> score{edit_distance_with(text, c, true),
                                                    edit_distance_with(text, c, false)};
    if (score < best_score) {
      best_score = score;
      best = c;
    }
  }
  // Suggest only what is plausibly a typo: at most a third of the name differs.
  return best_score.first <= std::max<std::size_t>(3, text.size() / 3) ? best : "";
}
}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  return edit_distance_with(a, b, true);
}

CaseReader::CaseReader() : prm_(std::make_unique<dealii::ParameterHandler>()) {
  std::string names;
  for (const auto& scene : bridge::all_scenes()) {
    names += (names.empty() ? "" : "|") + scene.name;
    scene.declare_parameters(*prm_);
  }
  // No default scene: a case file must say what it runs. Checked in run_command.
  prm_->declare_entry("Scene", "", dealii::Patterns::Anything(),
                      "Which scene to run, one of: " + names + ".");
  collect_entries(handler_as_json(*prm_), "", declared_);
}

CaseReader::~CaseReader() = default;

std::string CaseReader::nearest_path(const std::string& path) const {
  std::vector<std::string> paths;
  for (const auto& entry : declared_)
    paths.push_back(entry.path);
  return nearest_of(path, paths);
}

std::string CaseReader::nearest_section(const std::string& section) const {
  std::set<std::string> sections;
  for (const auto& entry : declared_)
    for (auto slash = entry.path.find('/'); slash != std::string::npos;
         slash = entry.path.find('/', slash + 1))
      sections.insert(entry.path.substr(0, slash));
  return nearest_of(section, {sections.begin(), sections.end()});
}

void CaseReader::set_value(const std::string& path, const std::string& value,
                           const std::string& where) {
  const auto entry = std::find_if(declared_.begin(), declared_.end(),
                                  [&](const DeclaredEntry& e) { return e.path == path; });
  const auto parts = split_path(path);
  if (entry == declared_.end()) {
    const std::string moved = moved_to(parts);
    const std::string nearest = nearest_path(path);
    const std::string hint = !moved.empty()     ? "; it moved to '" + moved + "'"
                             : !nearest.empty() ? "; did you mean '" + nearest + "'?"
                                                : "";
    throw CaseError(where + ": unknown parameter '" + path + "'" + hint +
                    " (`sandbridge params` lists them all)");
  }
  if (entry->pattern.rfind("[Double", 0) == 0 && is_subnormal_real(value))
    throw CaseError(where + ": parameter '" + path + "' = '" + value +
                    "' is out of range: nonzero values of magnitude below 2.2e-308 (the "
                    "smallest normal double) are not accepted; give 0 or a value of larger "
                    "magnitude within " +
                    entry->pattern);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i)
    prm_->enter_subsection(parts[i]);
  try {
    prm_->set(parts.back(), value);
  } catch (const std::exception&) {
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      prm_->leave_subsection();
    throw CaseError(where + ": parameter '" + path + "' = '" + value +
                    "' is not allowed: expected " + entry->pattern);
  }
  for (std::size_t i = 0; i + 1 < parts.size(); ++i)
    prm_->leave_subsection();
  sources_[path] = where;
}

std::string CaseReader::source_of(const std::string& parameter) const {
  if (const auto exact = sources_.find(parameter); exact != sources_.end())
    return exact->second;
  if (parameter.find('/') != std::string::npos)
    return "";
  std::string found;
  for (const auto& [path, where] : sources_) {
    const auto slash = path.rfind('/');
    if (slash != std::string::npos && path.compare(slash + 1, std::string::npos, parameter) == 0) {
      if (!found.empty())
        return "";  // ambiguous: several sections have this key
      found = where;
    }
  }
  return found;
}

void CaseReader::read_file(const std::string& path) {
  // A folder opens as a stream that reads nothing, which would leave every parameter at its
  // default and fail later on the empty Scene.
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw CaseError("'" + path + "' is a folder, not a case file (.prm or .json)");
  std::ifstream probe(path);
  if (!probe)
    throw CaseError("cannot open case file '" + path + "'");
  const bool json = path.size() > 5 && path.substr(path.size() - 5) == ".json";
  if (json)
    read_json(path);
  else
    read_prm(path);
}

namespace {
// Editors on Windows start a UTF-8 file with a byte-order mark; it is no part of the first line.
void skip_byte_order_mark(std::string& first_line) {
  static const std::string bom = "\xEF\xBB\xBF";
  if (first_line.compare(0, bom.size(), bom) == 0)
    first_line.erase(0, bom.size());
}
}  // namespace

void CaseReader::read_prm(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> sections;
  std::string line;
  int line_number = 0;
  int first_line = 0;
  std::string pending;
  // The line each parameter was set on: setting one twice in a file is a mistake (one of the
  // two would be ignored), unlike a --set override of it.
  std::map<std::string, int> set_on_line;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1)
      skip_byte_order_mark(line);
    if (pending.empty())
      first_line = line_number;
    const auto comment = line.find('#');
    if (comment != std::string::npos)
      line.erase(comment);
    line = trim(line);
    if (!line.empty() && line.back() == '\\') {  // continued on the next line
      pending += line.substr(0, line.size() - 1) + " ";
      continue;
    }
    line = trim(pending + line);
    pending.clear();
    if (line.empty())
      continue;
    const std::string where = path + ":" + std::to_string(first_line);

    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "subsection") {
      const std::string name = trim(line.substr(keyword.size()));
      std::string prefix;
      for (const auto& s : sections)
        prefix += s + "/";
      prefix += name + "/";
      const bool known = std::any_of(declared_.begin(), declared_.end(), [&](const auto& e) {
        return e.path.compare(0, prefix.size(), prefix) == 0;
      });
      if (!known) {
        const std::string nearest = nearest_section(prefix.substr(0, prefix.size() - 1));
        const std::string hint = nearest.empty() ? "" : "; did you mean '" + nearest + "'?";
        throw CaseError(where + ": unknown subsection '" + prefix.substr(0, prefix.size() - 1) +
                        "'" + hint);
      }
      sections.push_back(name);
    } else if (keyword == "end") {
      if (sections.empty())
        throw CaseError(where + ": 'end' without an open subsection");
      sections.pop_back();
    } else if (keyword == "set") {
      const auto equals = line.find('=');
      if (equals == std::string::npos)
        throw CaseError(where + ": expected 'set NAME = VALUE', got '" + line + "'");
      const std::string name = trim(line.substr(3, equals - 3));
      const std::string value = trim(line.substr(equals + 1));
      std::string full;
      for (const auto& s : sections)
        full += s + "/";
      full += name;
      const auto [earlier, first_time] = set_on_line.emplace(full, first_line);
      if (!first_time)
        throw CaseError(where + ": parameter '" + full + "' is set twice in " + path +
                        ", on lines " + std::to_string(earlier->second) + " and " +
                        std::to_string(first_line) + "; keep one");
      set_value(full, value, where);
    } else {
      throw CaseError(where + ": expected 'subsection', 'set' or 'end', got '" + line + "'");
    }
  }
  if (!sections.empty())
    throw CaseError(path + ": subsection '" + sections.back() + "' is not closed with 'end'");
}

void CaseReader::read_json(const std::string& path) {
  std::ifstream in(path);
  nlohmann::json document;
  // nlohmann keeps the last of two equal keys in an object; a case file must not say a
  // parameter twice, so the keys of each open object are collected while parsing.
  std::vector<std::set<std::string>> keys_of_open_objects;
  std::vector<std::string> key_path;
  const auto refuse_duplicate_keys = [&](int depth, nlohmann::json::parse_event_t event,
                                         nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys_of_open_objects.emplace_back();
    } else if (event == Event::object_end) {
      keys_of_open_objects.pop_back();
    } else if (event == Event::key) {
      const std::string key = parsed.get<std::string>();
      key_path.resize(static_cast<std::size_t>(std::max(depth - 1, 0)));
      key_path.push_back(key);
      if (!keys_of_open_objects.back().insert(key).second) {
        std::string full;
        for (const auto& k : key_path)
          full += (full.empty() ? "" : "/") + k;
        throw CaseError(path + ": parameter '" + full +
                        "' is given twice in the same object; "
                        "keep one");
      }
    }
    return true;
  };
  try {
    document = nlohmann::json::parse(in, refuse_duplicate_keys);
  } catch (const nlohmann::json::parse_error& e) {
    throw CaseError(path + ": not valid JSON: " + e.what());
  }
  std::function<void(const nlohmann::json&, const std::string&)> walk =
      [&](const nlohmann::json& node, const std::string& prefix) {
        for (auto it = node.begin(); it != node.end(); ++it) {
          const std::string key = prefix.empty() ? it.key() : prefix + "/" + it.key();
          if (it->is_object()) {
            walk(*it, key);
          } else {
            const std::string value = it->is_string() ? it->get<std::string>() : it->dump();
            set_value(key, value, path + ": " + key);
          }
        }
      };
  if (!document.is_object())
    throw CaseError(path + ": the top level must be a JSON object");
  walk(document, "");
}

void CaseReader::set_override(const std::string& assignment) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos)
    throw CaseError("--set '" + assignment + "': expected \"Section/Key=value\"");
  set_value(trim(assignment.substr(0, equals)), trim(assignment.substr(equals + 1)),
            "--set '" + assignment + "'");
}

namespace {

/// 6e7 as a number, true as a boolean, "annulus" as text.
nlohmann::json typed_value(const std::string& text) {
  if (text == "true" || text == "false")
    return text == "true";
  if (!text.empty()) {
    char* end = nullptr;
    const double number = std::strtod(text.c_str(), &end);
    if (end == text.c_str() + text.size() && std::isfinite(number)) {
      if (number == std::floor(number) && text.find_first_of(".eE") == std::string::npos &&
          std::abs(number) < 9.0e15)
        return static_cast<long long>(number);
      return number;
    }
  }
  return text;
}

}  // namespace

nlohmann::json CaseReader::values_as_json(const dealii::ParameterHandler& scene_parameters) const {
  nlohmann::json values = nlohmann::json::object();
  for (const auto& entry : declared_) {
    const auto parts = split_path(entry.path);
    if (parts.size() > 1 && !scene_parameters.subsection_path_exists({parts.front()}))
      continue;  // a section of another scene
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      prm_->enter_subsection(parts[i]);
    nlohmann::json* node = &values;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      node = &(*node)[parts[i]];
    (*node)[parts.back()] = typed_value(prm_->get(parts.back()));
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      prm_->leave_subsection();
  }
  return values;
}

std::string CaseReader::values_as_prm() const {
  std::ostringstream out;
  prm_->print_parameters(out, dealii::ParameterHandler::OutputStyle::ShortPRM);
  return out.str();
}

}  // namespace sandbridge::apps
