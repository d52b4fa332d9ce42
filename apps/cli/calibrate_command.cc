// sandbridge calibrate CASE.prm: runs the dem-calibration scene of a case (as `sandbridge run`
// does, with the same options and output folder) and prints the comparison of the macro
// properties obtained with the case's targets. `sandbridge calibrate --resume DIR` continues an
// interrupted calibration from its newest checkpoint, as `sandbridge run --resume DIR` does.

#include <deal.II/base/parameter_handler.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/cli/case_reader.h"
#include "apps/cli/commands.h"
#include "bridge/calibrate/calibration.h"

namespace sandbridge::apps {

namespace fs = std::filesystem;

namespace {

void print_usage() {
  std::cout
      << "usage: sandbridge calibrate CASE.prm|CASE.json [--output DIR] [--set "
         "\"Section/Key=value\"]... [--overwrite] [--quiet]\n"
         "       sandbridge calibrate --resume DIR [--quiet]\n\n"
         "Packs, consolidates and bonds a cylindrical DEM sample of the case's material, runs an "
         "unconfined compression test and triaxial tests at the case's confinements, and "
         "reports Young's modulus (secant at 50 % of the peak), Poisson's ratio, UCS, cohesion "
         "and friction angle (Mohr-Coulomb fit of the peaks) against the case's targets. The "
         "case names Scene = "
      << bridge::calibration_scene_name()
      << "; outputs as `sandbridge run`: summary.json, stress-strain CSVs, plots/*.png.\n\n"
         "--resume DIR continues an interrupted calibration from its newest checkpoint "
         "(DIR/checkpoints, written after the preparation and after each test when the case's "
         "\"Checkpoint\" interval is set) with the parameters in DIR/parameters.prm; the "
         "preparation and the completed tests are not repeated.\n";
}

}  // namespace

int calibrate_command(const Arguments& args) {
  std::string case_file, output, resume;
  std::vector<std::string> overrides;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      print_usage();
      return 0;
    }
    if ((args[i] == "--output" || args[i] == "-o" || args[i] == "--set" || args[i] == "--resume") &&
        i + 1 < args.size()) {
      (args[i] == "--set"      ? overrides.emplace_back()
       : args[i] == "--resume" ? resume
                               : output) = args[i + 1];
      ++i;
    } else if (!args[i].empty() && args[i][0] != '-' && case_file.empty()) {
      case_file = args[i];
    }
  }
  // A resumed run's case and output folder are those of DIR (`run` refuses a case file, --output
  // or --set given with --resume).
  if (!resume.empty() && case_file.empty() && output.empty() && overrides.empty()) {
    output = resume;
    case_file = (fs::path(resume) / "parameters.prm").string();
  }
  // The case must be a calibration; everything else (options, checks, the run) is `run`'s (also
  // the message when DIR is not the folder of a run).
  if (!case_file.empty() && (resume.empty() || fs::exists(case_file))) {
    try {
      CaseReader reader;
      reader.read_file(case_file);
      for (const auto& o : overrides)
        reader.set_override(o);
      const std::string scene = reader.handler().get("Scene");
      if (scene != bridge::calibration_scene_name()) {
        std::cerr << "sandbridge calibrate: error: " << case_file << ": parameter 'Scene' = '"
                  << scene << "' is not allowed: sandbridge calibrate runs '"
                  << bridge::calibration_scene_name() << "' cases\n";
        return 2;
      }
    } catch (const std::exception& e) {
      std::cerr << "sandbridge calibrate: error: " << e.what() << "\n";
      return 2;
    }
  }
  const int code = run_command(args);
  if (code != 0 || case_file.empty())
    return code;
  if (output.empty())
    output = (fs::path("results") / fs::path(case_file).stem()).string();
  std::ifstream in(fs::path(output) / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  if (summary.is_discarded() || !summary.contains("results")) {
    std::cerr << "sandbridge calibrate: error: no readable summary.json in " << output << "\n";
    return 1;
  }
  std::cout << "\ncalibration of " << case_file << " against its targets:\n"
            << bridge::calibration_table(summary.at("results"));
  return 0;
}

}  // namespace sandbridge::apps
