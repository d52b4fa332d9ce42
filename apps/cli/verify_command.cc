#include <algorithm>
#include <cstdio>
#include <iostream>

#include "apps/cli/case_reader.h"
#include "apps/cli/commands.h"
#include "bridge/verify/verification.h"

namespace sandbridge::apps {

namespace {

void print_usage(const std::vector<bridge::VerificationCase>& cases) {
  std::cout << "usage: sandbridge verify [NAME|all] [--list]\n\n"
               "Runs built-in verification cases against closed forms and published values and "
               "prints quantity, computed, exact, error, tolerance and pass. Exits 1 if any "
               "fails.\n\ncases:\n";
  for (const auto& c : cases)
    std::printf("  %-24s %s\n", c.name.c_str(), c.description.c_str());
}

}  // namespace

int verify_command(const Arguments& args) {
  const auto cases = bridge::all_verification_cases();
  std::string selected = "all";
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") {
      print_usage(cases);
      return 0;
    }
    if (a == "--list") {
      for (const auto& c : cases)
        std::cout << c.name << "\n";
      return 0;
    }
    if (!a.empty() && a[0] == '-') {
      std::cerr << "sandbridge verify: unknown option '" << a << "' (try --help)\n";
      return 2;
    }
    selected = a;
  }
  std::vector<const bridge::VerificationCase*> to_run;
  for (const auto& c : cases)
    if (selected == "all" || c.name == selected)
      to_run.push_back(&c);
  if (to_run.empty()) {
    std::string nearest;
    std::size_t best = std::string::npos;
    for (const auto& c : cases)
      if (edit_distance(selected, c.name) < best) {
        best = edit_distance(selected, c.name);
        nearest = c.name;
      }
    std::cerr << "sandbridge verify: no case named '" << selected << "'"
              << (nearest.empty() ? "" : "; did you mean '" + nearest + "'?")
              << " (`sandbridge verify --list`)\n";
    return 2;
  }

  // Run everything first so the table can be laid out to its widest entries.
  struct Outcome {
    const bridge::VerificationCase* c;
    std::vector<bridge::VerificationRow> rows;
    std::string failure;
  };
  std::vector<Outcome> outcomes;
  int name_width = 4, quantity_width = 8;
  for (const auto* c : to_run) {
    Outcome o{c, {}, ""};
    try {
      o.rows = c->run();
    } catch (const std::exception& e) {
      o.failure = e.what();
    }
    name_width = std::max(name_width, static_cast<int>(c->name.size()));
    for (const auto& r : o.rows)
      quantity_width = std::max(quantity_width, static_cast<int>(r.quantity.size()));
    outcomes.push_back(std::move(o));
  }
  int n_pass = 0, n_fail = 0;
  std::printf("%-*s  %-*s %14s %14s %10s %10s %5s\n", name_width, "case", quantity_width,
              "quantity", "computed", "exact", "error", "tolerance", "pass");
  for (const auto& o : outcomes) {
    if (!o.failure.empty()) {
      std::printf("%-*s  failed to run: %s\n", name_width, o.c->name.c_str(), o.failure.c_str());
      ++n_fail;
      continue;
    }
    for (const auto& r : o.rows) {
      std::printf("%-*s  %-*s %14.6g %14.6g %9.2e%s %9.2e%s %5s\n", name_width, o.c->name.c_str(),
                  quantity_width, r.quantity.c_str(), r.computed, r.exact, r.error,
                  r.relative ? "r" : "a", r.tolerance, r.relative ? "r" : "a",
                  r.pass() ? "yes" : "NO");
      (r.pass() ? n_pass : n_fail)++;
    }
  }
  std::printf("(error and tolerance: r relative, a absolute)\n");
  std::printf("verify: %d passed, %d failed\n", n_pass, n_fail);
  return n_fail == 0 ? 0 : 1;
}

}  // namespace sandbridge::apps
