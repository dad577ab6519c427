#pragma once
// For the fuzz targets whose reader takes a file name (a cells file, an export input): the input
// is written to one scratch file per process, $TMPDIR/etdmpc-fuzz-<what>-<pid><extension>,
// removed at exit.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace etdmpc::fuzz {

inline std::filesystem::path& scratch_path() {
  static std::filesystem::path path;
  return path;
}

/// Chooses the scratch file (call from LLVMFuzzerInitialize).
inline void init_scratch_file(const std::string& what, const std::string& extension) {
  scratch_path() = std::filesystem::temp_directory_path() /
                   ("etdmpc-fuzz-" + what + "-" + std::to_string(::getpid()) + extension);
  std::atexit([] {
    std::error_code ignored;
    std::filesystem::remove(scratch_path(), ignored);
  });
}

/// Writes the input to the scratch file and returns its name.
inline std::string write_scratch_file(const std::uint8_t* data, std::size_t size) {
  std::ofstream out(scratch_path(), std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();  // the scratch folder is gone or full: not a finding in the readers
  return scratch_path().string();
}

}  // namespace etdmpc::fuzz
