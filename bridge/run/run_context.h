#pragma once
// What a scene needs to report a run: an output folder, a log, key results, phase timings, CSV
// tables, plots. Every file goes through write_file_atomically.

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bridge/run/phase_timer.h"
#include "bridge/run/progress.h"

namespace sandbridge::bridge {

/// A table with a header line; column names carry their units, e.g. "r [m]".
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::string to_string() const;
};

/// One curve of a plot: columns x and y of a CSV file in the output folder.
struct PlotSeries {
  std::string csv;
  std::string x;
  std::string y;
  std::string label;
  std::string style = "-";  ///< matplotlib format string: "-", "o", "--", ...
};

struct PlotSpec {
  std::string title;
  std::string xlabel;
  std::string ylabel;
  std::vector<PlotSeries> series;
  std::vector<double> vertical_lines;  ///< x positions to mark, e.g. a plastic radius
  double x_scale = 1.0;                ///< factor applied to x values before drawing (1e3: m to mm)
  double y_scale = 1.0;         ///< factor applied to y values before drawing (1e-6: Pa to MPa)
  bool equal_aspect = false;    ///< same scale on both axes (maps of a section)
  std::vector<double> circles;  ///< radii of circles about the origin to draw, e.g. the well
};

/// What a checkpoint records about the run that wrote it.
struct RunIdentity {
  std::string program_version;
  std::string git_revision;
  std::string parameters;  ///< the case parameters as written to parameters.prm
};

class RunContext {
 public:
  /// Creates output_dir (which the caller has checked is new or may be overwritten) and the log.
  /// quiet: log to log.txt only, not to standard output. resume: output_dir holds an interrupted
  /// run whose log is continued.
  explicit RunContext(std::filesystem::path output_dir, bool quiet = false, bool resume = false);
  ~RunContext();
  RunContext(const RunContext&) = delete;
  RunContext& operator=(const RunContext&) = delete;

  const std::filesystem::path& output_dir() const { return output_dir_; }

  void set_identity(RunIdentity identity) { identity_ = std::move(identity); }
  const RunIdentity& identity() const { return identity_; }
  /// The checkpoint a resumed run continues from; empty for a run from the start.
  void set_resume_checkpoint(std::filesystem::path file) { resume_checkpoint_ = std::move(file); }
  const std::filesystem::path& resume_checkpoint() const { return resume_checkpoint_; }

  void log(const std::string& message);
  /// Writes to log.txt only: for a message the caller gives on standard error itself, so that the
  /// terminal shows it once.
  void log_to_file(const std::string& message);
  Progress progress(const std::string& label, const std::string& unit, long total);
  PhaseTimer& timer() { return timer_; }
  /// Key results for summary.json, e.g. results()["plastic_radius_m"] = 0.0105.
  nlohmann::json& results() { return results_; }

  void write_text(const std::string& relative_path, const std::string& content);
  void write_csv(const std::string& relative_path, const CsvTable& table);
  /// Draws plots/<name>.png from CSV files already written; a plotting failure is logged as a
  /// warning (the CSV data stay) rather than failing the run.
  void plot(const std::string& name, const PlotSpec& spec);

  /// Throws std::runtime_error naming every result that is a NaN or an infinity (a result that
  /// overflowed, or a comparison with one): such a run failed, whatever else it wrote.
  void check_results_are_finite() const;

  /// Names the phase the run is in now (progress() does too), for the summary of a failure.
  void set_phase(std::string phase) { phase_ = std::move(phase); }
  const std::string& phase() const { return phase_; }

  /// Writes summary.json (run_info merged with results and timings, "status": "completed"),
  /// logs the timing table and moves the log into place.
  void finish(nlohmann::json run_info);
  /// The same for a run that failed: "status": "failed", the error, the phase it failed in and
  /// the results and timings of the phases before it, so that a late failure loses nothing
  /// that was measured.
  void fail(nlohmann::json run_info, const std::string& error);
  /// The same for a run stopped by a signal: "status": "interrupted"; it can be resumed from its
  /// newest checkpoint.
  void interrupt(nlohmann::json run_info, const std::string& message);

  double elapsed_seconds() const;

 private:
  void write_summary(nlohmann::json run_info);

  std::filesystem::path output_dir_;
  RunIdentity identity_;
  std::filesystem::path resume_checkpoint_;
  bool quiet_;
  std::ofstream log_stream_;
  nlohmann::json results_ = nlohmann::json::object();
  PhaseTimer timer_;
  std::chrono::steady_clock::time_point start_;
  std::string phase_ = "start";
  bool finished_ = false;
};

}  // namespace sandbridge::bridge
