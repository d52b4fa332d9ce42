#include <deal.II/base/parameter_handler.h>

#include <filesystem>
#include <iostream>

#include "apps/cli/case_reader.h"
#include "apps/cli/commands.h"
#include "bridge/run/run_context.h"
#include "bridge/scenes/scene.h"

namespace sandbridge::apps {

namespace fs = std::filesystem;

namespace {

void print_usage() {
  std::cout
      << "usage: sandbridge run CASE.prm|CASE.json [--output DIR] [--set \"Section/Key=value\"]..."
         " [--overwrite] [--quiet]\n\n"
         "Runs the scene a case file names and writes into DIR (default results/<case "
         "name>): summary.json, log.txt, parameters.prm, CSV tables, plots/*.png and field "
         "snapshots. An existing non-empty DIR is refused unless --overwrite is given.\n\n"
         "scenes:\n";
  for (const auto& scene : bridge::all_scenes())
    std::printf("  %-22s %s\n", scene.name.c_str(), scene.summary.c_str());
}

struct RunOptions {
  std::string case_file;
  std::string output;
  std::vector<std::string> overrides;
  bool overwrite = false;
  bool quiet = false;
};

// Returns false (after printing why) when the arguments are not usable.
bool parse_options(const Arguments& args, RunOptions& options) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&](const char* flag) -> const std::string* {
      if (i + 1 >= args.size()) {
        std::cerr << "sandbridge run: " << flag << " needs a value\n";
        return nullptr;
      }
      return &args[++i];
    };
    if (a == "--output" || a == "-o") {
      const auto* v = value("--output");
      if (!v)
        return false;
      options.output = *v;
    } else if (a == "--set") {
      const auto* v = value("--set");
      if (!v)
        return false;
      options.overrides.push_back(*v);
    } else if (a == "--overwrite") {
      options.overwrite = true;
    } else if (a == "--quiet") {
      options.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "sandbridge run: unknown option '" << a << "' (try --help)\n";
      return false;
    } else if (options.case_file.empty()) {
      options.case_file = a;
    } else {
      std::cerr << "sandbridge run: more than one case file ('" << options.case_file << "', '" << a
                << "')\n";
      return false;
    }
  }
  if (options.case_file.empty()) {
    std::cerr << "sandbridge run: no case file given (try --help)\n";
    return false;
  }
  if (options.output.empty())
    options.output = (fs::path("results") / fs::path(options.case_file).stem()).string();
  return true;
}

// A folder sandbridge may write into: new, empty, or (with --overwrite) an earlier run's output.
// Never deletes a folder that does not look like one of ours.
void prepare_output(const RunOptions& options) {
  const fs::path dir = options.output;
  if (!fs::exists(dir) || (fs::is_directory(dir) && fs::is_empty(dir)))
    return;
  if (!fs::is_directory(dir))
    throw CaseError("--output '" + dir.string() + "' exists and is not a folder");
  if (!options.overwrite)
    throw CaseError("--output '" + dir.string() +
                    "' exists and is not empty; choose another folder or pass --overwrite");
  const bool ours = fs::exists(dir / "summary.json") || fs::exists(dir / "log.txt") ||
                    fs::exists(dir / "log.txt.partial");
  if (!ours)
    throw CaseError("--output '" + dir.string() +
                    "' holds files that are not a sandbridge run; refusing to overwrite them");
  fs::remove_all(dir);
}

}  // namespace

int run_command(const Arguments& args) {
  for (const auto& a : args)
    if (a == "--help" || a == "-h") {
      print_usage();
      return 0;
    }
  RunOptions options;
  if (!parse_options(args, options))
    return 2;

  CaseReader reader;
  const bridge::Scene* scene = nullptr;
  const auto scenes = bridge::all_scenes();
  try {
    reader.read_file(options.case_file);
    for (const auto& o : options.overrides)
      reader.set_override(o);
    const std::string name = reader.handler().get("Scene");
    for (const auto& s : scenes)
      if (s.name == name)
        scene = &s;
    if (!scene) {
      std::string names, nearest;
      std::size_t best = std::string::npos;
      for (const auto& s : scenes) {
        names += (names.empty() ? "" : ", ") + s.name;
        if (edit_distance(name, s.name) < best) {
          best = edit_distance(name, s.name);
          nearest = s.name;
        }
      }
      throw CaseError(options.case_file + ": parameter 'Scene' = '" + name +
                      "' is not allowed: expected one of " + names +
                      (name.empty() || best > 4 ? "" : "; did you mean '" + nearest + "'?"));
    }
    if (scene->check)
      scene->check(reader.handler());  // bad input fails before any work
    prepare_output(options);
  } catch (const CaseError& e) {
    std::cerr << "sandbridge run: error: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sandbridge run: error: " << options.case_file << ": " << e.what() << "\n";
    return 2;
  }

  bridge::RunContext context(options.output, options.quiet);
  context.log(version_string() + ": scene '" + scene->name + "' from " + options.case_file);
  context.write_text("parameters.prm", reader.values_as_prm());
  nlohmann::json info;
  info["case"] = options.case_file;
  info["scene"] = scene->name;
  info["version"] = SANDBRIDGE_VERSION;
  info["git_revision"] = SANDBRIDGE_GIT_REVISION;
  info["overrides"] = options.overrides;
  info["parameters"] = reader.values_as_json();
  try {
    scene->run(reader.handler(), context);
  } catch (const std::invalid_argument& e) {
    context.log(std::string("error: ") + e.what());
    std::cerr << "sandbridge run: error: " << options.case_file << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    context.log(std::string("error: the run failed: ") + e.what());
    std::cerr << "sandbridge run: error: the run failed: " << e.what() << "\n";
    return 1;
  }
  context.finish(info);
  return 0;
}

}  // namespace sandbridge::apps
