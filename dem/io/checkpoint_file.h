#pragma once
// Checkpoint files in HDF5: one group per Checkpointable section ("/dem", "/scene", ...), its
// arrays as datasets and its nested sections as subgroups, plus a "/checkpoint" group with the
// format version, the program version, the step, the time and the case parameters the run was
// started with. A file is written under a temporary name, flushed to disk and renamed, so that a
// checkpoint file is either complete or absent, and the previous one stays until then.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/core/checkpointable.h"

namespace sandbridge::dem {

/// Layout version of checkpoint files: raised whenever a section changes what it stores, so
/// that an old checkpoint is refused with a clear message instead of being misread.
constexpr std::int64_t checkpoint_format_version = 1;

struct CheckpointHeader {
  std::int64_t format_version = checkpoint_format_version;
  std::string program_version;  ///< e.g. "0.4.0"
  std::string git_revision;     ///< of the program that wrote it
  std::int64_t step = 0;        ///< what the writer counts as progress (DEM steps)
  double time = 0.0;            ///< s
  std::string parameters;       ///< the case parameters as a .prm text
};

/// Writes every section atomically to path (via path + ".partial"); throws std::runtime_error
/// naming the path when the file cannot be written.
void write_checkpoint(const std::filesystem::path& path, const CheckpointHeader& header,
                      const std::vector<const Checkpointable*>& sections);

/// Reads the header; throws CheckpointError when the file is not a checkpoint or has another
/// format version.
CheckpointHeader read_checkpoint_header(const std::filesystem::path& path);

/// Restores every section from path (after checking the header as read_checkpoint_header);
/// throws CheckpointError when a section is missing or does not fit.
void read_checkpoint(const std::filesystem::path& path,
                     const std::vector<Checkpointable*>& sections);

}  // namespace sandbridge::dem
