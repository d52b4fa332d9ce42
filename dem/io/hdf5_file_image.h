#pragma once
// Writing an HDF5 file so that it is complete or absent, and so that a full disk is an error
// with its reason rather than a crash: HDF5 builds the file in memory (the core driver, no
// backing store) and the image is written with write(2) under a temporary name, flushed and
// renamed. HDF5 1.10 keeps a file whose flush failed on a full disk open and crashes on it when
// the program exits; in memory nothing fails, and the disk's errors come with their errno.
// Shared by the checkpoint files and the particle snapshots.

#include <hdf5.h>

#include <filesystem>
#include <functional>
#include <string>

namespace sandbridge::dem {

/// HDF5 prints its error stack on every failed call; the errors here become exceptions with a
/// sentence instead, so the printing is off while this object lives.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors();
  ~QuietHdf5Errors();
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

/// A system error as the sentence of a message; a full disk says so in the words people search
/// for ("no space left on device").
std::string describe_system_error(int error);

/// Why the last HDF5 call failed, from the error stack it left (each HDF5 call clears it, so
/// call this right after the failure): the system error the file driver recorded, else the most
/// specific description HDF5 gives.
std::string hdf5_failure_reason();

/// fsync of a file or (flags O_RDONLY | O_DIRECTORY) a folder; throws std::runtime_error.
void sync_to_disk(const std::filesystem::path& path, int flags);

enum class Hdf5Metadata {
  library_default,
  /// The 1.8 object formats: HDF5 checksums the superblock, the object headers and the link
  /// storage and checks them on every read.
  checksummed,
};

/// Builds a file in memory, `fill` writing its content into the open file, and writes it to
/// `path` through path + ".partial" (write(2), fsync, rename, fsync of the folder). Throws
/// std::runtime_error naming `what` ("checkpoint", "snapshot") and the path, with the reason;
/// the partial file is removed on failure.
void write_hdf5_file_atomically(const std::filesystem::path& path, const std::string& what,
                                const std::function<void(hid_t file)>& fill,
                                Hdf5Metadata metadata = Hdf5Metadata::library_default);

}  // namespace sandbridge::dem
