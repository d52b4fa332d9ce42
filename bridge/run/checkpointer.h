#pragma once
// Checkpoints of a run: the sections a scene names (the DEM engine, the scene's own phase
// state, its output series) written to DIR/checkpoints/checkpoint_<step>.h5 at a set interval
// of steps and/or wall-clock seconds, and restored by `sandbridge run --resume DIR`. Each file
// is written under a temporary name, renamed when complete and read back against its checksums;
// only then are the older ones removed, all but the one before it. So a run killed at any moment
// leaves a complete checkpoint at most one interval old, and a checkpoint damaged later on disk
// leaves the previous one to resume from (--resume falls back to it).

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/core/checkpointable.h"

namespace dealii {
class ParameterHandler;
}

namespace sandbridge::bridge {

class RunContext;

/// The "Checkpoint" subsection of a case file.
struct CheckpointParameters {
  long interval_steps = 0;        ///< 0: not by steps
  double interval_seconds = 0.0;  ///< s of wall-clock time; 0: not by time

  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
  bool enabled() const { return interval_steps > 0 || interval_seconds > 0.0; }
};

/// checkpoint_000000012000.h5 for step 12000.
std::string checkpoint_file_name(long step);
/// The complete checkpoints in run_dir/checkpoints (the names checkpoint_file_name gives, no
/// .partial files), the highest step first; empty when there are none.
std::vector<std::filesystem::path> checkpoints_newest_first(const std::filesystem::path& run_dir);
/// The newest complete checkpoint in run_dir/checkpoints (highest step), or an empty path.
std::filesystem::path newest_checkpoint(const std::filesystem::path& run_dir);

/// Throws dem::CheckpointError unless the scene section `in` has the entry "scene name" equal to
/// `scene`: a checkpoint of another scene is refused, naming the scene that wrote it (or that it
/// names none), before anything else is restored. Each scene writes the entry first.
void require_scene_name(const dem::SectionReader& in, const std::string& scene);

class Checkpointer {
 public:
  Checkpointer(RunContext& context, const CheckpointParameters& parameters);

  /// Whether the run continues from a checkpoint (sandbridge run --resume).
  bool resuming() const;
  /// Restores the sections from the checkpoint the context resumes from and returns its step;
  /// the intervals then count from that step and from now.
  long restore(const std::vector<dem::Checkpointable*>& sections);

  /// Writes a checkpoint when an interval has passed since the last one (or since the start);
  /// returns whether it wrote. Call where the sections hold everything needed to continue.
  bool maybe_write(long step, double time, const std::vector<const dem::Checkpointable*>& sections);
  /// Whether an interval has passed, so that maybe_write(step, ...) would write now.
  bool due(long step) const;
  /// Writes a checkpoint now, reads it back against its checksums and then removes the older
  /// ones but the newest of them. Throws std::runtime_error naming the file and the reason (a full
  /// disk says "no space left on device") when it cannot be written or read back; the older
  /// checkpoints are left as they were then, and the new file is removed.
  void write(long step, double time, const std::vector<const dem::Checkpointable*>& sections);

 private:
  RunContext& context_;
  CheckpointParameters parameters_;
  long last_step_ = 0;
  std::chrono::steady_clock::time_point last_time_;
};

}  // namespace sandbridge::bridge
