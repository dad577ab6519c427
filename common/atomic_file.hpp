#pragma once
// Output files are written to a temporary name beside the target and renamed into place, so a
// failed or interrupted run never leaves a half-written file. The temporary is named
// "<file>.tmp.<pid>"; a writer that was killed leaves it behind, and the next write of the same
// file removes every such temporary whose process is gone.
//
// Commands check their output locations with check_output_file / check_output_folder before they
// start any work, so a run is never lost at its end to a folder that cannot be written.
#include <string>

namespace etdmpc {

/// Writes `contents` to `path` atomically (temporary file, fsync, rename). Creates missing parent
/// directories. Throws std::runtime_error on I/O failure, leaving no file at `path`.
void write_file_atomically(const std::string& path, const std::string& contents);

/// Removes the temporaries "<path>.tmp.<pid>" of writers of `path` that are no longer running.
/// Returns how many it removed.
int remove_stale_temporaries(const std::string& path);

/// Throws InputError at `option` unless a file can be written at `path` now: it is no folder or
/// device, and its folder exists (or can be created) and takes a new file (tried).
void check_output_file(const std::string& path, const std::string& option);
/// Throws InputError at `option` unless `path` is a folder that takes new files, or can become
/// one (its nearest existing ancestor is a writable folder).
void check_output_folder(const std::string& path, const std::string& option);

}  // namespace etdmpc
