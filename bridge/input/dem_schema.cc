#include "bridge/input/dem_schema.h"

#include <deal.II/base/parameter_handler.h>

namespace sandbridge::bridge {

namespace {

std::unique_ptr<dealii::Patterns::PatternBase> pattern_of(const dem::ParameterEntry& entry) {
  using namespace dealii::Patterns;
  switch (entry.kind) {
    case dem::ParameterKind::real:
      return std::make_unique<Double>(entry.lower, entry.upper);
    case dem::ParameterKind::integer:
      return std::make_unique<Integer>(static_cast<int>(entry.lower),
                                       static_cast<int>(entry.upper));
    case dem::ParameterKind::boolean:
      return std::make_unique<Bool>();
    case dem::ParameterKind::selection: {
      std::string choices;
      for (const auto& c : entry.choices)
        choices += (choices.empty() ? "" : "|") + c;
      return std::make_unique<Selection>(choices);
    }
    case dem::ParameterKind::text:
      return std::make_unique<Anything>();
  }
  return std::make_unique<Anything>();
}

std::string documentation_of(const dem::ParameterEntry& entry) {
  if (entry.units.empty())
    return entry.documentation;
  return entry.documentation + " Units: " + entry.units + ".";
}

// Walks into the entry's subsection, runs f, walks back out.
template <class Handler, class F>
void in_section(Handler& prm, const dem::ParameterEntry& entry, F&& f) {
  for (const auto& s : entry.section)
    prm.enter_subsection(s);
  f();
  for (std::size_t i = 0; i < entry.section.size(); ++i)
    prm.leave_subsection();
}

}  // namespace

void declare_schema(const dem::ParameterSchema& schema, dealii::ParameterHandler& prm) {
  for (const auto& entry : schema.entries())
    in_section(prm, entry, [&] {
      prm.declare_entry(entry.name, entry.default_value, *pattern_of(entry),
                        documentation_of(entry));
    });
}

dem::ParameterValues values_of_schema(const dem::ParameterSchema& schema,
                                      const dealii::ParameterHandler& prm) {
  dem::ParameterValues values;
  // ParameterHandler's getters are non-const; reading does not change what was parsed.
  auto& handler = const_cast<dealii::ParameterHandler&>(prm);
  for (const auto& entry : schema.entries()) {
    std::string path;
    for (const auto& s : entry.section)
      path += s + "/";
    in_section(handler, entry, [&] { values.set(path + entry.name, handler.get(entry.name)); });
  }
  return values;
}

}  // namespace sandbridge::bridge
