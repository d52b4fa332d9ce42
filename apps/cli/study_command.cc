// sandbridge study hybrid-vs-dem HYBRID.prm --dem DEM.prm: the same drilled, bonded cylinder run
// as pure DEM (scene spf-sanding, grains to the outer radius) and as the hybrid (scene
// hybrid-twc, grains only in a DEM zone, an FEM far field beyond) for several DEM-zone radii and
// seeds, each a `sandbridge run` of its own (DIR/runs/<name>), compared in the dry drilled state:
// grain count, wall time, sigma_theta error against Risnes where Risnes is elastic (all rings
// and points of a run), plastic radius, produced sand; and the hybrid minus pure DEM.
//
// Outputs: hybrid_vs_dem.csv (one row per run), hybrid_vs_dem_summary.csv (one row per model
// and radius: mean and standard deviation over the seeds), summary.json, log.txt and
// plots/hybrid_vs_dem.png (error against wall time). --resume DIR keeps the runs that completed.

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include <deal.II/base/parameter_handler.h>

#include "apps/cli/case_reader.h"
#include "apps/cli/commands.h"
#include "bridge/run/run_context.h"

namespace sandbridge::apps {

namespace fs = std::filesystem;

namespace {

constexpr const char* kHybridScene = "hybrid-twc";
constexpr const char* kDemScene = "spf-sanding";

void print_usage() {
  std::cout
      << "usage: sandbridge study hybrid-vs-dem HYBRID.prm --dem DEM.prm [--radii R1,R2,...]\n"
         "         [--seeds N] [--set \"Section/Key=value\"]... [--hybrid-set ...]... "
         "[--dem-set ...]...\n"
         "         [--output DIR] [--overwrite | --resume] [--quiet]\n\n"
         "Runs the drilled cylinder of DEM.prm (scene "
      << kDemScene << ") as pure DEM and that of HYBRID.prm (scene " << kHybridScene
      << ") as the hybrid with each DEM-zone radius R (m, Packing/outer radius; default: the "
         "case's), each for seeds 1..N (Packing/seed and Bonding/seed, default 3), in the dry "
         "drilled state (Sanding test/flow = false). --set applies to both cases, --hybrid-set "
         "and --dem-set to one. Writes DIR (default results/hybrid-vs-dem): runs/<name>/ (each "
         "run's own output), hybrid_vs_dem.csv, hybrid_vs_dem_summary.csv, summary.json and "
         "plots/hybrid_vs_dem.png. --resume DIR keeps the runs of DIR that completed and runs "
         "the rest.\n";
}

struct StudyOptions {
  std::string hybrid_case, dem_case, output = "results/hybrid-vs-dem";
  std::vector<double> radii;
  int seeds = 3;
  std::vector<std::string> common, hybrid_only, dem_only;
  bool overwrite = false, resume = false, quiet = false;
};

std::vector<double> parse_radii(const std::string& text) {
  std::vector<double> radii;
  std::stringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    std::size_t used = 0;
    double r = 0.0;
    try {
      r = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(r > 0.0) || !std::isfinite(r))
      throw CaseError("--radii: '" + item +
                      "' is not allowed: positive radii in metres separated by ','");
    radii.push_back(r);
  }
  if (radii.empty())
    throw CaseError("--radii: no radius given");
  return radii;
}

StudyOptions parse_options(const Arguments& args) {
  StudyOptions o;
  if (args.empty() || args[0] != "hybrid-vs-dem")
    throw CaseError("unknown study '" + (args.empty() ? std::string() : args[0]) +
                    "': the study is 'hybrid-vs-dem'");
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    if (a == "--overwrite") {
      o.overwrite = true;
    } else if (a == "--resume") {
      o.resume = true;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (has_value && a == "--dem") {
      o.dem_case = args[++i];
    } else if (has_value && a == "--radii") {
      o.radii = parse_radii(args[++i]);
    } else if (has_value && a == "--seeds") {
      const std::string v = args[++i];
      o.seeds = std::atoi(v.c_str());
      if (o.seeds < 1 || o.seeds > 100 || std::to_string(o.seeds) != v)
        throw CaseError("--seeds: '" + v + "' is not allowed: an integer from 1 to 100");
    } else if (has_value && (a == "--output" || a == "-o")) {
      o.output = args[++i];
    } else if (has_value && a == "--set") {
      o.common.push_back(args[++i]);
    } else if (has_value && a == "--hybrid-set") {
      o.hybrid_only.push_back(args[++i]);
    } else if (has_value && a == "--dem-set") {
      o.dem_only.push_back(args[++i]);
    } else if (!a.empty() && a[0] != '-' && o.hybrid_case.empty()) {
      o.hybrid_case = a;
    } else {
      throw CaseError("unknown or incomplete option '" + a + "' (try --help)");
    }
  }
  if (o.hybrid_case.empty() || o.dem_case.empty())
    throw CaseError("a hybrid case (HYBRID.prm) and a pure-DEM case (--dem DEM.prm) are needed");
  if (o.overwrite && o.resume)
    throw CaseError("--overwrite and --resume exclude each other");
  return o;
}

/// Reads a case with its overrides as `run` would, checks its scene; the reader for queries.
std::unique_ptr<CaseReader> read_case(const std::string& file, const std::string& scene,
                                      const std::vector<std::string>& a,
                                      const std::vector<std::string>& b) {
  auto reader = std::make_unique<CaseReader>();
  reader->read_file(file);
  for (const auto* list : {&a, &b})
    for (const auto& o : *list)
      reader->set_override(o);
  const std::string named = reader->handler().get("Scene");
  if (named != scene)
    throw CaseError(file + ": parameter 'Scene' = '" + named +
                    "' is not allowed: the study needs '" + scene + "' here");
  return reader;
}

double get_double(CaseReader& reader, const std::string& section, const std::string& key) {
  dealii::ParameterHandler& prm = reader.handler();
  prm.enter_subsection(section);
  const double v = prm.get_double(key);
  prm.leave_subsection();
  return v;
}

/// One run of the study and what it measured.
struct StudyRun {
  std::string name;
  bool hybrid = false;
  double radius = 0.0;  ///< m, the DEM zone (pure DEM: the sample)
  int seed = 1;
  std::vector<std::string> overrides;
  // Measured (from the run's summary.json).
  bool completed = false;
  double grains = 0.0, wall_seconds = 0.0, error = 0.0, plastic_radius = 0.0, sand_kg = 0.0;
  double plastic_radius_risnes = 0.0;
};

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Mean sigma_theta error of a run over every point where Risnes is elastic.
double run_error(const nlohmann::json& r, bool hybrid) {
  if (!hybrid)
    return r.at("dry").at("elastic_sigma_theta_mean_relative_error").get<double>();
  const nlohmann::json& e = r.at("elastic_sigma_theta_error");
  double sum = 0.0, n = 0.0;
  for (const char* zone : {"dem_zone", "far_field"}) {
    const double points = e.at(std::string(zone) + "_elastic_points").get<double>();
    if (points > 0.0) {
      sum += points * e.at(std::string(zone) + "_mean").get<double>();
      n += points;
    }
  }
  return n > 0.0 ? sum / n : std::nan("");
}

bool read_run(const fs::path& dir, StudyRun& run) {
  std::ifstream in(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  if (s.is_discarded() || s.value("status", "") != "completed")
    return false;
  const nlohmann::json& r = s.at("results");
  run.grains = r.at("grains").get<double>();
  run.wall_seconds = s.at("wall_time_seconds").get<double>();
  run.error = run_error(r, run.hybrid);
  const nlohmann::json& radii = run.hybrid ? r : r.at("dry");
  run.plastic_radius = radii.at("plastic_radius_dem_m").get<double>();
  run.plastic_radius_risnes = radii.at("plastic_radius_risnes_m").get<double>();
  run.sand_kg = r.at("produced_sand_kg").get<double>();
  run.completed = true;
  return true;
}

/// Both runs are judged against one Risnes solution: their cases must give the same material.
void require_same_reference(CaseReader& hybrid, CaseReader& dem) {
  for (const char* key : {"Cohesion", "Friction angle", "Poisson ratio", "Beta"}) {
    const double h = get_double(hybrid, "Analytic reference", key);
    const double d = get_double(dem, "Analytic reference", key);
    if (h != d) {
      std::ostringstream m;
      m << "parameter 'Analytic reference/" << key << "' is " << h << " in the hybrid case and "
        << d << " in the pure-DEM case: both are judged against one Risnes solution (give the "
        << "same value, e.g. with --set)";
      throw CaseError(m.str());
    }
  }
}

/// The last line a failed run printed (its error), for the study's log.
std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty())
      last = line;
  return last;
}

std::vector<StudyRun> plan_runs(const StudyOptions& o, CaseReader& hybrid) {
  std::vector<StudyRun> runs;
  std::vector<double> radii = o.radii;
  if (radii.empty())
    radii.push_back(get_double(hybrid, "Packing", "outer radius"));
  for (int seed = 1; seed <= o.seeds; ++seed) {
    const std::string s = std::to_string(seed);
    const std::vector<std::string> seeds = {"Packing/seed=" + s, "Bonding/seed=" + s,
                                            "Sanding test/flow=false"};
    StudyRun dem;
    dem.name = "dem-seed" + s;
    dem.seed = seed;
    dem.overrides = seeds;
    runs.push_back(dem);
    for (const double r : radii) {
      StudyRun h;
      std::ostringstream name;
      name << "hybrid-r" << r * 1e3 << "mm-seed" << s;
      h.name = name.str();
      h.hybrid = true;
      h.radius = r;
      h.seed = seed;
      h.overrides = seeds;
      std::ostringstream radius;
      radius.precision(12);
      radius << "Packing/outer radius=" << r;
      h.overrides.push_back(radius.str());
      runs.push_back(h);
    }
  }
  return runs;
}

/// Runs `sandbridge run` for one point of the study; returns its exit code.
int execute(const StudyRun& run, const StudyOptions& o, const fs::path& dir) {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  std::string command = quoted(self.string()) + " run " +
                        quoted(run.hybrid ? o.hybrid_case : o.dem_case) + " --quiet --overwrite" +
                        " --output " + quoted(dir.string());
  for (const auto* list : {&o.common, run.hybrid ? &o.hybrid_only : &o.dem_only, &run.overrides})
    for (const auto& s : *list)
      command += " --set " + quoted(s);
  command += " > " + quoted((dir.string() + ".out")) + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

struct Statistics {
  double mean = 0.0, spread = 0.0;  ///< spread: sample standard deviation (0 for one value)
};

Statistics statistics(const std::vector<double>& v) {
  Statistics s;
  if (v.empty())
    return s;
  for (const double x : v)
    s.mean += x / static_cast<double>(v.size());
  if (v.size() > 1) {
    for (const double x : v)
      s.spread += (x - s.mean) * (x - s.mean);
    s.spread = std::sqrt(s.spread / static_cast<double>(v.size() - 1));
  }
  return s;
}

nlohmann::json to_json(const Statistics& s) {
  return {{"mean", s.mean}, {"spread", s.spread}};
}

/// Per model and radius: the seeds' mean and spread, and the hybrid minus pure DEM.
nlohmann::json summarise(const std::vector<StudyRun>& runs, bridge::CsvTable& table) {
  table.columns = {"model [DEM 0 hybrid 1]",
                   "DEM zone radius [m]",
                   "seeds [1]",
                   "grains [1]",
                   "wall time [s]",
                   "sigma_theta error [1]",
                   "error spread [1]",
                   "plastic radius [m]",
                   "plastic radius spread [m]",
                   "produced sand [kg]",
                   "speed-up over pure DEM [1]"};
  std::vector<std::pair<bool, double>> configurations;
  for (const auto& r : runs)
    if (std::find(configurations.begin(), configurations.end(),
                  std::make_pair(r.hybrid, r.radius)) == configurations.end())
      configurations.emplace_back(r.hybrid, r.radius);
  nlohmann::json out = nlohmann::json::array();
  Statistics dem_error, dem_radius, dem_wall;
  for (const auto& [hybrid, radius] : configurations) {
    std::vector<double> grains, wall, error, rc, sand;
    for (const auto& r : runs)
      if (r.completed && r.hybrid == hybrid && r.radius == radius) {
        grains.push_back(r.grains);
        wall.push_back(r.wall_seconds);
        error.push_back(r.error);
        rc.push_back(r.plastic_radius);
        sand.push_back(r.sand_kg);
      }
    const Statistics e = statistics(error), p = statistics(rc), w = statistics(wall);
    if (!hybrid) {
      dem_error = e;
      dem_radius = p;
      dem_wall = w;
    }
    const double speed_up = w.mean > 0.0 ? dem_wall.mean / w.mean : 0.0;
    nlohmann::json j = {{"model", hybrid ? "hybrid" : "pure DEM"},
                        {"dem_zone_radius_m", radius},
                        {"completed_seeds", error.size()},
                        {"grains", to_json(statistics(grains))},
                        {"wall_seconds", to_json(w)},
                        {"sigma_theta_error", to_json(e)},
                        {"plastic_radius_m", to_json(p)},
                        {"produced_sand_kg", to_json(statistics(sand))}};
    if (hybrid)
      j["hybrid_minus_pure_dem"] = {{"sigma_theta_error_points", e.mean - dem_error.mean},
                                    {"plastic_radius_m", p.mean - dem_radius.mean},
                                    {"speed_up", speed_up}};
    out.push_back(j);
    table.rows.push_back({hybrid ? 1.0 : 0.0, radius, static_cast<double>(error.size()),
                          statistics(grains).mean, w.mean, e.mean, e.spread, p.mean, p.spread,
                          statistics(sand).mean, speed_up});
  }
  return out;
}

void write_outputs(bridge::RunContext& context, const std::vector<StudyRun>& runs) {
  bridge::CsvTable per_run;
  per_run.columns = {"model [DEM 0 hybrid 1]",
                     "DEM zone radius [m]",
                     "seed [1]",
                     "grains [1]",
                     "wall time [s]",
                     "sigma_theta error [1]",
                     "plastic radius [m]",
                     "plastic radius Risnes [m]",
                     "produced sand [kg]"};
  bridge::CsvTable dem_rows, hybrid_rows;
  dem_rows.columns = hybrid_rows.columns = per_run.columns;
  for (const auto& r : runs) {
    if (!r.completed)
      continue;
    const std::vector<double> row = {r.hybrid ? 1.0 : 0.0,
                                     r.radius,
                                     double(r.seed),
                                     r.grains,
                                     r.wall_seconds,
                                     r.error,
                                     r.plastic_radius,
                                     r.plastic_radius_risnes,
                                     r.sand_kg};
    per_run.rows.push_back(row);
    (r.hybrid ? hybrid_rows : dem_rows).rows.push_back(row);
  }
  context.write_csv("hybrid_vs_dem.csv", per_run);
  context.write_csv("hybrid_vs_dem_dem.csv", dem_rows);
  context.write_csv("hybrid_vs_dem_hybrid.csv", hybrid_rows);
  bridge::CsvTable summary_table;
  context.results()["configurations"] = summarise(runs, summary_table);
  context.write_csv("hybrid_vs_dem_summary.csv", summary_table);
  bridge::PlotSpec plot;
  plot.title = "Hybrid against pure DEM: sigma_theta error against Risnes and cost";
  plot.xlabel = "wall time [s]";
  plot.ylabel = "sigma_theta error [%]";
  plot.y_scale = 100.0;
  plot.series = {
      {"hybrid_vs_dem_dem.csv", "wall time [s]", "sigma_theta error [1]", "pure DEM", "s"},
      {"hybrid_vs_dem_hybrid.csv", "wall time [s]", "sigma_theta error [1]", "hybrid", "o"}};
  context.plot("hybrid_vs_dem", plot);
}

/// A folder the study may write into: new, empty, or one of its own with --overwrite/--resume.
void prepare_folder(const StudyOptions& o) {
  const fs::path dir = o.output;
  if (!fs::exists(dir) || fs::is_empty(dir))
    return;
  if (!fs::is_directory(dir))
    throw CaseError("--output '" + dir.string() + "' exists and is not a folder");
  const bool ours = fs::exists(dir / "runs");
  if (!ours)
    throw CaseError("--output '" + dir.string() +
                    "' holds files that are not a study; refusing to write into it");
  if (o.resume)
    return;
  if (!o.overwrite)
    throw CaseError("--output '" + dir.string() +
                    "' holds a study; pass --resume to keep its completed runs or --overwrite");
  fs::remove_all(dir);
}

}  // namespace

int study_command(const Arguments& args) {
  for (const auto& a : args)
    if (a == "--help" || a == "-h") {
      print_usage();
      return 0;
    }
  StudyOptions o;
  std::unique_ptr<CaseReader> hybrid;
  try {
    o = parse_options(args);
    hybrid = read_case(o.hybrid_case, kHybridScene, o.common, o.hybrid_only);
    const auto dem = read_case(o.dem_case, kDemScene, o.common, o.dem_only);
    require_same_reference(*hybrid, *dem);
    prepare_folder(o);
  } catch (const std::exception& e) {
    std::cerr << "sandbridge study: error: " << e.what() << "\n";
    return 2;
  }
  std::vector<StudyRun> runs = plan_runs(o, *hybrid);
  bridge::RunContext context(o.output, o.quiet, o.resume);
  fs::create_directories(fs::path(o.output) / "runs");
  int failed = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    StudyRun& run = runs[k];
    const fs::path dir = fs::path(o.output) / "runs" / run.name;
    const std::string head =
        "run " + std::to_string(k + 1) + "/" + std::to_string(runs.size()) + " " + run.name;
    if (o.resume && read_run(dir, run)) {
      context.log(head + ": kept from the earlier study");
      continue;
    }
    context.set_phase(run.name);
    const int code = execute(run, o, dir);
    if (code != 0 || !read_run(dir, run)) {
      ++failed;
      context.log(head + ": FAILED (exit " + std::to_string(code) +
                  "): " + last_line(dir.string() + ".out"));
      if (code == 2)
        break;  // bad input: every other run of the study would be refused alike
      continue;
    }
    std::ostringstream line;
    line << head << ": " << run.grains << " grains, " << run.wall_seconds
         << " s, sigma_theta error " << 100.0 * run.error << " %, plastic radius "
         << run.plastic_radius << " m (Risnes " << run.plastic_radius_risnes << " m)";
    context.log(line.str());
  }
  write_outputs(context, runs);
  context.results()["failed_runs"] = failed;
  const nlohmann::json info = {{"study", "hybrid-vs-dem"},
                               {"hybrid_case", o.hybrid_case},
                               {"dem_case", o.dem_case},
                               {"seeds", o.seeds}};
  if (failed > 0) {
    context.fail(info, std::to_string(failed) + " of the study's runs failed");
    std::cerr << "sandbridge study: " << failed << " run(s) failed; see " << o.output << "\n";
    return 1;
  }
  context.log("study: " + (fs::path(o.output) / "hybrid_vs_dem_summary.csv").string() + ", plot " +
              (fs::path(o.output) / "plots" / "hybrid_vs_dem.png").string());
  context.finish(info);
  return 0;
}

}  // namespace sandbridge::apps
