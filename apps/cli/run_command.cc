#include <deal.II/base/parameter_handler.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "apps/cli/case_reader.h"
#include "apps/cli/commands.h"
#include "bridge/run/checkpointer.h"
#include "bridge/run/run_context.h"
#include "bridge/run/stop_request.h"
#include "bridge/scenes/scene.h"
#include "dem/core/parameters.h"
#include "dem/io/checkpoint_file.h"
#include "git_revision.h"

namespace sandbridge::apps {

namespace {

/// "2026-12-22T05:10:00Z".
std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return text;
}

/// Host name, CPU model and hardware threads: what a timing in this summary ran on.
nlohmann::json host_description() {
  nlohmann::json host;
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) == 0)
    host["name"] = name;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      host["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  host["hardware_threads"] = std::thread::hardware_concurrency();
  return host;
}

}  // namespace

namespace fs = std::filesystem;

namespace {

void print_usage() {
  std::cout
      << "usage: sandbridge run CASE.prm|CASE.json [--output DIR] [--set \"Section/Key=value\"]..."
         " [--overwrite] [--quiet]\n"
         "       sandbridge run --resume DIR [--quiet]\n\n"
         "Runs the scene a case file names and writes into DIR (default results/<case "
         "name>): summary.json, log.txt, parameters.prm, CSV tables, plots/*.png and field "
         "snapshots. An existing non-empty DIR is refused unless --overwrite is given.\n\n"
         "--resume DIR continues an interrupted run from its newest checkpoint "
         "(DIR/checkpoints, written at the case's \"Checkpoint\" interval) with the parameters in "
         "DIR/parameters.prm; on the same thread count the results are bit-identical to a run "
         "that was never interrupted.\n\n"
         "scenes:\n";
  for (const auto& scene : bridge::all_scenes())
    std::printf("  %-22s %s\n", scene.name.c_str(), scene.summary.c_str());
}

struct RunOptions {
  std::string case_file;
  std::string resume;  ///< folder of an interrupted run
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
    } else if (a == "--resume") {
      const auto* v = value("--resume");
      if (!v)
        return false;
      options.resume = *v;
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
  if (!options.resume.empty()) {
    if (!options.case_file.empty() || !options.output.empty() || !options.overrides.empty() ||
        options.overwrite) {
      std::cerr << "sandbridge run: --resume DIR takes the case, the output folder and the "
                   "parameters from DIR; a case file, --output, --set or --overwrite cannot be "
                   "given with it\n";
      return false;
    }
    options.output = options.resume;
    options.case_file = (fs::path(options.resume) / "parameters.prm").string();
    return true;
  }
  if (options.case_file.empty()) {
    std::cerr << "sandbridge run: no case file given (try --help)\n";
    return false;
  }
  if (options.output.empty())
    options.output = (fs::path("results") / fs::path(options.case_file).stem()).string();
  return true;
}

/// An exclusive lock on an output folder for as long as this process runs: flock() on the
/// folder itself, which --overwrite empties but keeps, so that the lock holds through it. The
/// holder's process id is in DIR/.lock, for the message a second run gets.
class OutputFolderLock {
 public:
  static constexpr const char* kFile = ".lock";

  explicit OutputFolderLock(const fs::path& dir) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0)
      throw CaseError("--output '" + dir.string() + "' cannot be opened: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      std::ifstream in(dir / kFile);
      std::string pid;
      std::getline(in, pid);
      ::close(fd_);
      fd_ = -1;
      throw CaseError("--output '" + dir.string() + "' is in use by another sandbridge run" +
                      (pid.empty() ? std::string() : " (process " + pid + ")") +
                      "; wait for it to end or choose another folder");
    }
    // The first file written into the folder: a folder that takes no files is refused here, as
    // bad input, rather than failing the run once it has started.
    errno = 0;
    std::ofstream holder(dir / kFile);
    holder << ::getpid() << "\n";
    holder.flush();
    if (!holder) {
      const int why = errno;
      ::close(fd_);
      fd_ = -1;
      throw CaseError("--output '" + dir.string() + "' is not writable: " +
                      (why != 0 ? std::strerror(why) : "a file cannot be created in it"));
    }
  }
  ~OutputFolderLock() {
    if (fd_ >= 0)
      ::close(fd_);  // releases the lock; a stale .lock file is ignored by the next run
  }
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Whether a folder holds nothing but (possibly) the lock file of an earlier run.
bool holds_nothing(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename() != OutputFolderLock::kFile)
      return false;
  return true;
}

// A folder sandbridge may write into: new, empty, or (with --overwrite) an earlier run's output.
// Never deletes a folder that does not look like one of ours, nor one another run is writing.
// Returns the lock on it, held until the run ends.
std::unique_ptr<OutputFolderLock> prepare_output_folder(const RunOptions& options) {
  const fs::path dir = options.output;
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw CaseError("--output '" + dir.string() + "' exists and is not a folder");
  const bool existed = fs::exists(dir);
  std::error_code error;
  fs::create_directories(dir, error);
  if (error)
    throw CaseError("--output '" + dir.string() + "' cannot be created: " + error.message());
  auto lock = std::make_unique<OutputFolderLock>(dir);
  if (!existed || holds_nothing(dir))
    return lock;
  if (!options.overwrite)
    throw CaseError("--output '" + dir.string() +
                    "' exists and is not empty; choose another folder or pass --overwrite");
  const bool ours = fs::exists(dir / "summary.json") || fs::exists(dir / "log.txt") ||
                    fs::exists(dir / "log.txt.partial");
  if (!ours)
    throw CaseError("--output '" + dir.string() +
                    "' holds files that are not a sandbridge run; refusing to overwrite them");
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename() != OutputFolderLock::kFile)
      fs::remove_all(entry.path());
  return lock;
}

// Any file-system error on the way (a parent that is a file, a folder that cannot be listed) is
// a folder the user chose that cannot be used: bad input, named as the option.
std::unique_ptr<OutputFolderLock> prepare_output(const RunOptions& options) {
  try {
    return prepare_output_folder(options);
  } catch (const fs::filesystem_error& e) {
    throw CaseError("--output '" + options.output + "' cannot be used: " + e.code().message());
  }
}

// The first line where two texts differ, as "line N: 'a' against 'b'".
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream in_a(a), in_b(b);
  std::string line_a, line_b;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(in_a, line_a));
    const bool more_b = static_cast<bool>(std::getline(in_b, line_b));
    if (!more_a && !more_b)
      return "none";
    if (!more_a)
      line_a = "(end of file)";
    if (!more_b)
      line_b = "(end of file)";
    if (line_a != line_b || !more_a || !more_b)
      return "line " + std::to_string(line) + ": '" + line_a + "' against '" + line_b + "'";
  }
}

// Where the value an input error names was set: the case file's line or the --set override, so
// that an override is not blamed on the file; the case file when the error names no parameter
// that was set (a default, or a quantity derived from several).
std::string source_of_error(const CaseReader& reader, const RunOptions& options,
                            const std::invalid_argument& error) {
  if (const auto* input = dynamic_cast<const dem::InputError*>(&error)) {
    const std::string source = reader.source_of(input->parameter());
    if (!source.empty())
      return source;
  }
  return options.case_file;
}

/// Whether the summary.json of an output folder records a run that failed or was stopped by a
/// signal (which --resume may continue from its newest checkpoint).
bool failed_run(const fs::path& summary) {
  std::ifstream in(summary);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() &&
         (j.value("status", "") == "failed" || j.value("status", "") == "interrupted");
}

// The checkpoint an interrupted run continues from, after checking that the run can be
// continued: parameters.prm present and unchanged, a checkpoint there, written by this version.
// It is the newest intact one, read through against its checksums; a damaged newer one is passed
// over, and `damaged` says so ("checkpoint X is damaged (...); resuming from Y"). Throws
// CaseError when there is none, or none intact.
fs::path checkpoint_to_resume(const RunOptions& options, std::string& warning,
                              std::string& damaged) {
  const fs::path dir = options.resume;
  if (!fs::is_directory(dir))
    throw CaseError("--resume '" + dir.string() + "' is not a folder");
  if (!fs::exists(dir / "parameters.prm"))
    throw CaseError("--resume '" + dir.string() +
                    "' holds no parameters.prm: it is not the folder of a sandbridge run");
  if (fs::exists(dir / "summary.json") && !failed_run(dir / "summary.json"))
    throw CaseError("--resume '" + dir.string() +
                    "' holds a run that finished (summary.json); there is nothing to resume");
  const std::vector<fs::path> files = bridge::checkpoints_newest_first(dir);
  if (files.empty())
    throw CaseError("--resume '" + dir.string() + "': no checkpoint in '" +
                    (dir / "checkpoints").string() +
                    "'; the run wrote none before it stopped (set \"Checkpoint/interval steps\" "
                    "or \"Checkpoint/interval seconds\" in the case to have them)");
  fs::path file;
  dem::CheckpointHeader header;
  std::string passed_over;
  for (const fs::path& candidate : files) {
    try {
      header = dem::verify_checkpoint(candidate);
      file = candidate;
      break;
    } catch (const dem::CheckpointDamaged& e) {
      // Damage, found by a checksum or by HDF5: the one before it may still be whole.
      passed_over +=
          "checkpoint " + candidate.filename().string() + " is damaged (" + e.what() + "); ";
    } catch (const dem::CheckpointError& e) {
      // Another format version, a missing section: an older file would not do better.
      throw CaseError(std::string("--resume: ") + e.what());
    }
  }
  if (file.empty())
    throw CaseError("--resume '" + dir.string() + "': no intact checkpoint: " + passed_over +
                    "the run cannot be continued; start it again");
  if (!passed_over.empty())
    damaged = passed_over + "resuming from " + file.string();
  if (header.program_version != SANDBRIDGE_VERSION)
    throw CaseError("--resume: checkpoint '" + file.string() + "' was written by sandbridge " +
                    header.program_version + "; this is sandbridge " + SANDBRIDGE_VERSION +
                    ", which cannot continue it");
  if (header.git_revision != SANDBRIDGE_GIT_REVISION)
    warning = "warning: checkpoint written by git revision " + header.git_revision +
              ", resumed by " + SANDBRIDGE_GIT_REVISION +
              "; the results may differ from an uninterrupted run in the last digits";
  std::ifstream in(dir / "parameters.prm");
  std::stringstream parameters;
  parameters << in.rdbuf();
  if (parameters.str() != header.parameters)
    throw CaseError("--resume: '" + (dir / "parameters.prm").string() +
                    "' differs from the parameters the checkpoint was written with (" +
                    first_difference(header.parameters, parameters.str()) +
                    "); put the original back, or start a new run with the changed case");
  return file;
}

// A run that failed on a full disk says so, whichever writer met the full disk first (some name
// only the file they could not write): when the output folder's file system has (next to)
// nothing left, the message adds it, in the words people search for.
std::string with_full_disk(const std::string& message, const fs::path& dir) {
  std::string lower = message;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  struct statvfs disk;
  if (lower.find("no space left") != std::string::npos || ::statvfs(dir.c_str(), &disk) != 0)
    return message;
  const auto free_bytes = static_cast<unsigned long long>(disk.f_bavail) * disk.f_frsize;
  if (free_bytes >= (1ull << 20))
    return message;
  return message + " (no space left on device: the file system of '" + dir.string() + "' has " +
         std::to_string(free_bytes) + " bytes free)";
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
  fs::path resume_from;
  std::string resume_warning, resume_damaged;
  std::unique_ptr<OutputFolderLock> output_lock;
  const auto scenes = bridge::all_scenes();
  try {
    if (!options.resume.empty()) {
      // A live run's folder is refused before anything in it is read.
      if (fs::is_directory(options.resume))
        output_lock = std::make_unique<OutputFolderLock>(options.resume);
      resume_from = checkpoint_to_resume(options, resume_warning, resume_damaged);
      if (!resume_damaged.empty())
        std::cerr << "sandbridge run: " << resume_damaged << "\n";
    }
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
    if (options.resume.empty())
      output_lock = prepare_output(options);
  } catch (const CaseError& e) {
    std::cerr << "sandbridge run: error: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sandbridge run: error: " << source_of_error(reader, options, e) << ": "
              << e.what() << "\n";
    return 2;
  }

  const bool resuming = !resume_from.empty();
  bridge::RunContext context(options.output, options.quiet, resuming);
  // A resumed run records the parameters it was checked against, so that it can resume again.
  std::string parameters = reader.values_as_prm();
  if (resuming) {
    std::ifstream in(fs::path(options.resume) / "parameters.prm");
    std::stringstream text;
    text << in.rdbuf();
    parameters = text.str();
  }
  context.set_identity({SANDBRIDGE_VERSION, SANDBRIDGE_GIT_REVISION, parameters});
  if (resuming) {
    context.log(version_string() + ": resuming scene '" + scene->name + "' in " + options.resume);
    if (!resume_damaged.empty())
      context.log_to_file(resume_damaged);  // already on standard error
    if (!resume_warning.empty())
      context.log(resume_warning);
    context.set_resume_checkpoint(resume_from);
  } else {
    context.log(version_string() + ": scene '" + scene->name + "' from " + options.case_file);
    context.write_text("parameters.prm", parameters);
  }
  nlohmann::json info;
  info["case"] = options.case_file;
  info["scene"] = scene->name;
  info["version"] = SANDBRIDGE_VERSION;
  info["git_revision"] = SANDBRIDGE_GIT_REVISION;
  info["overrides"] = options.overrides;
  if (resuming)
    info["resumed_from"] = resume_from.string();
  {
    dealii::ParameterHandler scene_parameters;
    scene->declare_parameters(scene_parameters);
    info["parameters"] = reader.values_as_json(scene_parameters);
  }
  info["started_utc"] = utc_now();
  info["host"] = host_description();
  // A run that fails after it started still writes summary.json, with the error, the phase it
  // failed in and what it had measured; when that cannot be written either (a full disk), the
  // error stands as it is.
  const auto record_failure = [&](const std::string& message) {
    try {
      context.fail(info, message);
    } catch (const std::exception& e) {
      std::cerr << "sandbridge run: error: the failure could not be recorded in summary.json: "
                << e.what() << "\n";
    }
  };
  bridge::install_stop_handlers();
  try {
    scene->run(reader.handler(), context);
    context.set_phase("checking the results");
    context.check_results_are_finite();
  } catch (const std::invalid_argument& e) {
    context.log_to_file(std::string("error: ") + e.what());
    std::cerr << "sandbridge run: error: " << source_of_error(reader, options, e) << ": "
              << e.what() << "\n";
    record_failure(e.what());
    return 2;
  } catch (const bridge::StopRequested& e) {
    std::cerr << "sandbridge run: " << e.what() << "\n";
    try {
      context.interrupt(info, e.what());
    } catch (const std::exception& w) {
      std::cerr << "sandbridge run: error: summary.json could not be written: " << w.what() << "\n";
    }
    return 128 + e.signal();
  } catch (const dem::CheckpointError& e) {
    context.log_to_file(std::string("error: ") + e.what());
    std::cerr << "sandbridge run: error: " << e.what() << "\n";
    // A checkpoint refused on resuming leaves the interrupted run as it was, resumable.
    if (!resuming)
      record_failure(e.what());
    return 1;
  } catch (const std::exception& e) {
    const std::string message = with_full_disk(e.what(), options.output);
    context.log_to_file("error: the run failed: " + message);
    std::cerr << "sandbridge run: error: the run failed in phase '" << context.phase()
              << "': " << message << "\n";
    record_failure(message);
    return 1;
  }
  context.finish(info);
  return 0;
}

}  // namespace sandbridge::apps
