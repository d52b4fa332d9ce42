#pragma once
// Checkpoint files in HDF5: one group per Checkpointable section ("/dem", "/scene", ...), its
// arrays as datasets and its nested sections as subgroups, plus a "/checkpoint" group with the
// format version, the program version, the step, the time and the case parameters the run was
// started with. A file is written under a temporary name, flushed to disk and renamed, so that a
// checkpoint file is either complete or absent, and the previous one stays until then.
//
// A checkpoint cannot lie: every dataset carries the CRC-32 of its values as the attribute
// "crc32", checked whenever the dataset is read, and the file is written with the HDF5 1.8
// object formats, whose metadata (superblock, object headers, link and attribute storage) HDF5
// checksums itself. A changed byte anywhere in what a resume reads is therefore found and
// reported as CheckpointDamaged, naming the file and the dataset, instead of resuming with
// other values (or crashing inside HDF5).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/core/checkpointable.h"

namespace sandbridge::dem {

/// Layout version of checkpoint files: raised whenever a section changes what it stores, so
/// that an old checkpoint is refused with a clear message instead of being misread.
/// 2: a CRC-32 per dataset and checksummed HDF5 metadata.
constexpr std::int64_t checkpoint_format_version = 2;

/// A checkpoint whose bytes are not those that were written: a checksum that does not match, a
/// dataset without one, or a file HDF5 cannot read. The message names the file and, where known,
/// the dataset. A resume may fall back to an older checkpoint on this error (and only on this one:
/// another format version or a missing section is not damage).
class CheckpointDamaged : public CheckpointError {
 public:
  using CheckpointError::CheckpointError;
};

/// CRC-32 of ISO-HDLC / IEEE 802.3 (reflected polynomial 0xEDB88320, initial value and final
/// xor 0xFFFFFFFF; crc32("123456789") = 0xCBF43926), the checksum of zlib and PNG. It finds every
/// change confined to 32 consecutive bits and any other with probability 1 - 2^-32. Pass the
/// previous result as `crc` to continue over several buffers.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

struct CheckpointHeader {
  std::int64_t format_version = checkpoint_format_version;
  std::string program_version;  ///< e.g. "0.4.0"
  std::string git_revision;     ///< of the program that wrote it
  std::int64_t step = 0;        ///< what the writer counts as progress (DEM steps)
  double time = 0.0;            ///< s
  std::string parameters;       ///< the case parameters as a .prm text
};

/// Writes every section atomically to path: assembled in memory, written to path + ".partial",
/// flushed to disk and renamed. Throws std::runtime_error naming the path and the system's reason
/// (a full disk: "no space left on device") when the file cannot be written; nothing is left at
/// path + ".partial" then, and a file already at path is untouched.
void write_checkpoint(const std::filesystem::path& path, const CheckpointHeader& header,
                      const std::vector<const Checkpointable*>& sections);

/// Reads the header; throws CheckpointError when the file is not a checkpoint or has another
/// format version, CheckpointDamaged when the header does not match its checksums.
CheckpointHeader read_checkpoint_header(const std::filesystem::path& path);

/// Reads every dataset of the file, whatever section it belongs to, and checks it against its
/// checksum; returns the header. Throws CheckpointError as read_checkpoint_header, and
/// CheckpointDamaged naming the first dataset that does not match (or that HDF5 cannot read).
CheckpointHeader verify_checkpoint(const std::filesystem::path& path);

/// Restores every section from path (after checking the header as read_checkpoint_header);
/// throws CheckpointError when a section is missing or does not fit, CheckpointDamaged when a
/// dataset read does not match its checksum.
void read_checkpoint(const std::filesystem::path& path,
                     const std::vector<Checkpointable*>& sections);

}  // namespace sandbridge::dem
