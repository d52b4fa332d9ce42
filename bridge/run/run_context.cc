#include "bridge/run/run_context.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <vector>

#include "bridge/run/atomic_file.h"

#ifndef SANDBRIDGE_PLOT_SCRIPT
#define SANDBRIDGE_PLOT_SCRIPT "apps/plot/plot.py"
#endif
#ifndef SANDBRIDGE_PYTHON
#define SANDBRIDGE_PYTHON "python3"
#endif

namespace sandbridge::bridge {

namespace {
// The log is written under a temporary name and renamed when the run finishes, so a log.txt
// always belongs to a run that ended (a killed run leaves log.txt.partial).
const char* const partial_log_name = "log.txt.partial";

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text)
    quoted += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}
}  // namespace

std::string CsvTable::to_string() const {
  std::ostringstream out;
  for (std::size_t i = 0; i < columns.size(); ++i)
    out << (i ? "," : "") << columns[i];
  out << "\n";
  for (const auto& row : rows) {
    if (row.size() != columns.size())
      throw std::logic_error("CsvTable: a row has " + std::to_string(row.size()) + " values for " +
                             std::to_string(columns.size()) + " columns");
    for (std::size_t i = 0; i < row.size(); ++i)
      out << (i ? "," : "") << format_number(row[i]);
    out << "\n";
  }
  return out.str();
}

RunContext::RunContext(std::filesystem::path output_dir, bool quiet, bool resume)
    : output_dir_(std::move(output_dir)), quiet_(quiet), start_(std::chrono::steady_clock::now()) {
  std::filesystem::create_directories(output_dir_ / "plots");
  // A resumed run that had failed ended its log: it is continued like an interrupted one.
  if (resume && !std::filesystem::exists(output_dir_ / partial_log_name) &&
      std::filesystem::exists(output_dir_ / "log.txt"))
    std::filesystem::rename(output_dir_ / "log.txt", output_dir_ / partial_log_name);
  // A resumed run continues the interrupted run's log (its times restart from zero).
  log_stream_.open(output_dir_ / partial_log_name, resume ? std::ios::app : std::ios::trunc);
  if (!log_stream_)
    throw std::runtime_error("cannot create the log in '" + output_dir_.string() + "'");
}

RunContext::~RunContext() {
  if (!finished_)
    log_stream_.close();  // leaves log.txt.partial: the run did not end
}

double RunContext::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void RunContext::log(const std::string& message) {
  log_to_file(message);
  if (!quiet_)
    std::cout << message << std::endl;
}

void RunContext::log_to_file(const std::string& message) {
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "[%9.3f s] ", elapsed_seconds());
  log_stream_ << stamp << message << "\n";
  log_stream_.flush();
}

Progress RunContext::progress(const std::string& label, const std::string& unit, long total) {
  phase_ = label;
  return Progress(label, unit, total, [this](const std::string& line) { log(line); });
}

void RunContext::write_text(const std::string& relative_path, const std::string& content) {
  const auto path = output_dir_ / relative_path;
  std::filesystem::create_directories(path.parent_path());
  write_file_atomically(path, content);
}

void RunContext::write_csv(const std::string& relative_path, const CsvTable& table) {
  write_text(relative_path, table.to_string());
}

void RunContext::plot(const std::string& name, const PlotSpec& spec) {
  nlohmann::json j;
  j["title"] = spec.title;
  j["xlabel"] = spec.xlabel;
  j["ylabel"] = spec.ylabel;
  j["vertical_lines"] = spec.vertical_lines;
  j["x_scale"] = spec.x_scale;
  j["y_scale"] = spec.y_scale;
  j["equal_aspect"] = spec.equal_aspect;
  j["circles"] = spec.circles;
  j["output"] = (output_dir_ / "plots" / (name + ".png")).string();
  for (const auto& s : spec.series)
    j["series"].push_back({{"csv", (output_dir_ / s.csv).string()},
                           {"x", s.x},
                           {"y", s.y},
                           {"label", s.label},
                           {"style", s.style}});
  const std::string spec_path = "plots/" + name + ".json";
  write_text(spec_path, j.dump(2));

  const char* script_override = std::getenv("SANDBRIDGE_PLOT_SCRIPT");
  const std::string script = script_override ? script_override : SANDBRIDGE_PLOT_SCRIPT;
  const std::string command = std::string(SANDBRIDGE_PYTHON) + " " + shell_quote(script) + " " +
                              shell_quote((output_dir_ / spec_path).string()) + " 2>&1";
  auto scope = timer_.scope("plots");
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  if (pipe) {
    char buffer[256];
    while (std::fgets(buffer, sizeof buffer, pipe))
      output += buffer;
  }
  const int status = pipe ? ::pclose(pipe) : -1;
  if (status != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    log("warning: plot '" + name + "' was not drawn (" + command + "): " + output);
  else
    log("plot: " + (output_dir_ / "plots" / (name + ".png")).string());
}

namespace {
void collect_non_finite(const nlohmann::json& j, const std::string& path,
                        std::vector<std::string>& out) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    out.push_back(path);
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      collect_non_finite(it.value(), path.empty() ? it.key() : path + "/" + it.key(), out);
  } else if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k)
      collect_non_finite(j[k], path + "[" + std::to_string(k) + "]", out);
  }
}
}  // namespace

void RunContext::check_results_are_finite() const {
  std::vector<std::string> bad;
  collect_non_finite(results_, "", bad);
  if (bad.empty())
    return;
  std::string list;
  for (std::size_t k = 0; k < bad.size() && k < 8; ++k)
    list += (k ? ", " : "") + bad[k];
  if (bad.size() > 8)
    list += " and " + std::to_string(bad.size() - 8) + " more";
  throw std::runtime_error(std::to_string(bad.size()) +
                           " result(s) are not finite numbers (NaN or infinite): " + list +
                           "; the solution overflowed or a solve failed (check the loads, moduli "
                           "and sizes of the case against physically meaningful values)");
}

void RunContext::finish(nlohmann::json run_info) {
  run_info["status"] = "completed";
  write_summary(std::move(run_info));
}

void RunContext::fail(nlohmann::json run_info, const std::string& error) {
  run_info["status"] = "failed";
  run_info["error"] = error;
  run_info["failed_in_phase"] = phase_;
  log("the run failed in phase '" + phase_ + "'; summary.json holds what was measured before");
  write_summary(std::move(run_info));
}

void RunContext::interrupt(nlohmann::json run_info, const std::string& message) {
  run_info["status"] = "interrupted";
  run_info["error"] = message;
  run_info["failed_in_phase"] = phase_;
  log(message + " (in phase '" + phase_ + "')");
  write_summary(std::move(run_info));
}

void RunContext::write_summary(nlohmann::json run_info) {
  const double wall = elapsed_seconds();
  run_info["results"] = results_;
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& row : timer_.rows())
    timings[row.phase] = {{"seconds", row.seconds}, {"calls", row.calls}};
  run_info["timings"] = timings;
  run_info["wall_time_seconds"] = wall;
  write_text("summary.json", run_info.dump(2) + "\n");
  log("timing per phase:\n" + timer_.table(wall));
  log("results: " + output_dir_.string());
  log_stream_.close();
  std::filesystem::rename(output_dir_ / partial_log_name, output_dir_ / "log.txt");
  finished_ = true;
}

}  // namespace sandbridge::bridge
