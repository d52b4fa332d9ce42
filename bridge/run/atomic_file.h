#pragma once
// Atomic output: a result file is either absent or complete, never truncated.

#include <filesystem>
#include <string>

namespace sandbridge::bridge {

/// Writes content to a temporary file beside path, flushes it to disk, then renames it over path.
/// Throws std::runtime_error naming the path when the write fails.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace sandbridge::bridge
