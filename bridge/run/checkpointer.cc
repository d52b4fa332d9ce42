#include "bridge/run/checkpointer.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <regex>
#include <system_error>
#include <utility>

#include "bridge/run/run_context.h"
#include "bridge/run/stop_request.h"
#include "dem/io/checkpoint_file.h"

namespace sandbridge::bridge {

namespace fs = std::filesystem;

namespace {
const char* const checkpoint_folder = "checkpoints";
}

void CheckpointParameters::declare_parameters(dealii::ParameterHandler& prm) {
  prm.enter_subsection("Checkpoint");
  prm.declare_entry("interval steps", "0", dealii::Patterns::Integer(0),
                    "Steps between checkpoints of the full state (sandbridge run --resume DIR "
                    "continues from the newest); 0 means not by steps. Checked where the scene "
                    "checks convergence (every 100 steps in the DEM scenes; after each coupling "
                    "iteration in spf-sanding, counting its DEM steps from the dry state; after "
                    "each strain increment in sdp-triaxial-undrained, counting the loading steps "
                    "from the consolidated state, the undrained trial included; in dem-calibration "
                    "after the preparation and after each test, any interval > 0 turning them "
                    "on). Units: 1.");
  prm.declare_entry("interval seconds", "0", dealii::Patterns::Double(0.0),
                    "Wall-clock seconds between checkpoints; 0 means not by time. Units: s");
  prm.leave_subsection();
}

void CheckpointParameters::parse_parameters(const dealii::ParameterHandler& prm_in) {
  auto& prm = const_cast<dealii::ParameterHandler&>(prm_in);
  prm.enter_subsection("Checkpoint");
  interval_steps = prm.get_integer("interval steps");
  interval_seconds = prm.get_double("interval seconds");
  prm.leave_subsection();
}

std::string checkpoint_file_name(long step) {
  char name[64];
  std::snprintf(name, sizeof name, "checkpoint_%012ld.h5", step);
  return name;
}

std::vector<fs::path> checkpoints_newest_first(const fs::path& run_dir) {
  const fs::path dir = run_dir / checkpoint_folder;
  std::vector<std::pair<long, fs::path>> found;
  if (!fs::is_directory(dir))
    return {};
  static const std::regex complete("checkpoint_([0-9]{12})\\.h5");
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, m, complete))  // a .partial file is an interrupted write
      found.emplace_back(std::stol(m[1].str()), entry.path());
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<fs::path> files;
  for (auto& [step, path] : found)
    files.push_back(std::move(path));
  return files;
}

fs::path newest_checkpoint(const fs::path& run_dir) {
  const auto files = checkpoints_newest_first(run_dir);
  return files.empty() ? fs::path() : files.front();
}

void require_scene_name(const dem::SectionReader& in, const std::string& scene) {
  const std::string written = in.has("scene name") ? in.read_text("scene name") : "";
  if (written != scene)
    throw dem::CheckpointError(
        in.where() + ": the checkpoint was written by " +
        (written.empty() ? std::string("another scene (its scene section has no scene name)")
                         : "scene '" + written + "'") +
        "; this case runs scene '" + scene + "', which cannot continue it");
}

Checkpointer::Checkpointer(RunContext& context, const CheckpointParameters& parameters)
    : context_(context), parameters_(parameters), last_time_(std::chrono::steady_clock::now()) {}

bool Checkpointer::resuming() const {
  return !context_.resume_checkpoint().empty();
}

long Checkpointer::restore(const std::vector<dem::Checkpointable*>& sections) {
  const fs::path& file = context_.resume_checkpoint();
  auto scope = context_.timer().scope("checkpoints");
  dem::read_checkpoint(file, sections);
  last_step_ = dem::read_checkpoint_header(file).step;
  last_time_ = std::chrono::steady_clock::now();
  context_.log("resumed from " + file.string() + " at step " + std::to_string(last_step_));
  return last_step_;
}

bool Checkpointer::due(long step) const {
  const bool by_steps =
      parameters_.interval_steps > 0 && step - last_step_ >= parameters_.interval_steps;
  const bool by_time =
      parameters_.interval_seconds > 0.0 &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - last_time_).count() >=
          parameters_.interval_seconds;
  return by_steps || by_time;
}

bool Checkpointer::maybe_write(long step, double time,
                               const std::vector<const dem::Checkpointable*>& sections) {
  if (const int signal = stop_signal(); signal != 0) {
    // A signal asked the run to stop: a final checkpoint here, where the sections are whole.
    std::string file;
    if (parameters_.enabled()) {
      write(step, time, sections);
      file = (context_.output_dir() / checkpoint_folder / checkpoint_file_name(step)).string();
    }
    throw StopRequested(signal, file);
  }
  if (!due(step))
    return false;
  write(step, time, sections);
  return true;
}

void Checkpointer::write(long step, double time,
                         const std::vector<const dem::Checkpointable*>& sections) {
  auto scope = context_.timer().scope("checkpoints");
  const fs::path dir = context_.output_dir() / checkpoint_folder;
  const RunIdentity& id = context_.identity();
  dem::CheckpointHeader header;
  header.program_version = id.program_version;
  header.git_revision = id.git_revision;
  header.parameters = id.parameters;
  header.step = step;
  header.time = time;
  const fs::path file = dir / checkpoint_file_name(step);
  // The checkpoint the run could resume from now, which must survive whatever happens below.
  fs::path previous;
  for (const auto& p : checkpoints_newest_first(context_.output_dir()))
    if (p != file && p.filename() < file.filename()) {
      previous = p;
      break;
    }
  const std::string kept = previous.empty()
                               ? std::string("there is no earlier checkpoint")
                               : "the previous checkpoint '" + previous.string() + "' is kept";
  // Before the file appears: a signal that arrives once it is visible must wait for the next
  // checkpoint, not stop the run without one (the file would be there, the summary not).
  set_checkpointing(true);
  try {
    std::error_code error;
    fs::create_directories(dir, error);
    if (error)
      throw std::runtime_error(
          "cannot create '" + dir.string() + "': " +
          (error.value() == ENOSPC ? std::string("no space left on device") : error.message()));
    dem::write_checkpoint(file, header, sections);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint of step " + std::to_string(step) +
                             " not written: " + e.what() + "; " + kept);
  }
  // Read back before anything older goes: a file that does not give back what was written
  // (a failing disk, a file system that lost the data) must not replace a good one. The read
  // comes mostly from the page cache; it checks the whole write path up to there.
  try {
    dem::verify_checkpoint(file);
  } catch (const dem::CheckpointError& e) {
    std::error_code ignored;
    fs::remove(file, ignored);
    throw std::runtime_error("checkpoint '" + file.string() +
                             "' failed its read-back check and was removed (" + e.what() + "); " +
                             kept);
  }
  // The new file is complete and checked: all older ones but `previous` may go. Checkpoints of
  // higher steps go too: they are the damaged ones a resume fell back from; and the .partial
  // files of writes a kill interrupted, which nothing can resume from.
  std::vector<fs::path> older;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path& p = entry.path();
    const bool partial = p.extension() == ".partial" && p.stem().extension() == ".h5";
    if (p != file && p != previous && (p.extension() == ".h5" || partial))
      older.push_back(p);
  }
  for (const auto& path : older) {
    std::error_code error;
    if (!fs::remove(path, error) && error)
      context_.log("warning: old checkpoint '" + path.string() +
                   "' could not be removed: " + error.message());
  }
  last_step_ = step;
  last_time_ = std::chrono::steady_clock::now();
  context_.log("checkpoint: step " + std::to_string(step) + " in " + file.string());
}

}  // namespace sandbridge::bridge
