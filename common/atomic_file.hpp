#pragma once
// Output files are written to a temporary name beside the target and renamed into place, so a
// failed or interrupted run never leaves a half-written file.
#include <string>

namespace etdmpc {

/// Writes `contents` to `path` atomically (temporary file, fsync, rename). Creates missing parent
/// directories. Throws std::runtime_error on I/O failure, leaving no file at `path`.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace etdmpc
