#include "common/resources.hpp"

#include <cstdlib>
#include <mutex>
#include <system_error>

#include "common/input_error.hpp"

#ifndef ETDMPC_SOURCE_DIR
#error \
    "ETDMPC_SOURCE_DIR (the source tree, the last place resources are looked for) must be defined by CMake"
#endif

namespace etdmpc {
namespace {

namespace fs = std::filesystem;

std::mutex& root_mutex() {
  static std::mutex m;
  return m;
}
std::string& explicit_root() {
  static std::string root;
  return root;
}

bool holds_data(const fs::path& folder) {
  std::error_code ec;
  return !folder.empty() && fs::is_directory(folder / "data", ec);
}

/// <folder of the running executable>/../share/etdmpc (Linux: /proc/self/exe).
fs::path installed_root() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe.parent_path().parent_path() / "share" / "etdmpc";
}

}  // namespace

void set_resource_root(const std::string& folder) {
  std::lock_guard<std::mutex> lock(root_mutex());
  explicit_root() = folder;
}

fs::path resource_root() {
  std::string configured;
  {
    std::lock_guard<std::mutex> lock(root_mutex());
    configured = explicit_root();
  }
  const char* env = std::getenv("ETDMPC_DATA_DIR");
  if (env != nullptr && *env != '\0') {
    if (holds_data(env)) return fs::path(env);
    throw InputError("ETDMPC_DATA_DIR", std::string(env) +
                                            " holds no data/ folder; point it at the folder "
                                            "holding etdmpc's data/ and tools/, or unset it");
  }
  for (const fs::path& candidate :
       {fs::path(configured), installed_root(), fs::path(ETDMPC_SOURCE_DIR)}) {
    if (holds_data(candidate)) return candidate;
  }
  throw InputError(
      "ETDMPC_DATA_DIR",
      "cannot find etdmpc's data/ (looked beside the program in ../share/etdmpc and in " +
          std::string(ETDMPC_SOURCE_DIR) +
          "); set ETDMPC_DATA_DIR to the folder holding data/ and tools/");
}

std::string resource_path(const std::string& relative) {
  return (resource_root() / relative).string();
}

std::string find_input_file(const std::string& file, const std::string& shipped_folder) {
  std::error_code ec;
  if (file.empty() || fs::exists(file, ec)) return file;
  if (fs::path(file).has_parent_path()) return file;  // a path, not a bare name: as given
  fs::path root;
  try {
    root = resource_root();
  } catch (const InputError&) {
    return file;
  }
  for (const std::string& name : {file, file + ".json"}) {
    const fs::path shipped = root / shipped_folder / name;
    if (fs::is_regular_file(shipped, ec)) return shipped.string();
  }
  return file;
}

}  // namespace etdmpc
