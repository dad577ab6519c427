#include "common/atomic_file.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "common/input_error.hpp"

namespace etdmpc {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTemporaryInfix = ".tmp.";

std::string temporary_name(const std::string& path) {
  return path + kTemporaryInfix + std::to_string(::getpid());
}

/// The pid a temporary of `file_name` was named after, or -1 when `entry` is not one.
long temporary_owner(const std::string& entry, const std::string& file_name) {
  const std::string prefix = file_name + kTemporaryInfix;
  if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) return -1;
  long pid = 0;
  for (std::size_t k = prefix.size(); k < entry.size(); ++k) {
    if (entry[k] < '0' || entry[k] > '9' || pid > 100000000) return -1;
    pid = pid * 10 + (entry[k] - '0');
  }
  return pid;
}

bool process_is_gone(long pid) {
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

/// The folder a file at `path` goes into ("." for a bare name).
fs::path folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

/// Checks that `folder` is, or can be created as, a folder this process can write in.
void check_folder_writable(const fs::path& folder, const std::string& option) {
  std::error_code error;
  fs::path existing = folder;
  while (!fs::exists(existing, error)) {
    if (!existing.has_parent_path() || existing.parent_path() == existing) {
      existing = ".";
      break;
    }
    existing = existing.parent_path();
  }
  if (!fs::is_directory(existing, error)) {
    throw InputError(option, existing.string() + " is a file, so " + folder.string() +
                                 " cannot be a folder; give another location");
  }
  if (::access(existing.c_str(), W_OK | X_OK) != 0) {
    throw InputError(option, "cannot write in " + existing.string() + ": " + std::strerror(errno) +
                                 "; give another location");
  }
}

/// Creates and removes a file in the existing `folder`: the only test that also catches
/// read-only file systems and quotas, whoever the user is.
void probe_folder(const fs::path& folder, const std::string& probe_name,
                  const std::string& option) {
  const std::string probe = (folder / probe_name).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return;  // a file of that name exists: the folder takes files
    throw InputError(option, "cannot write in " + folder.string() + ": " + std::strerror(errno) +
                                 "; give another location");
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace

int remove_stale_temporaries(const std::string& path) {
  const fs::path folder = folder_of(path);
  const std::string file_name = fs::path(path).filename().string();
  std::error_code error;
  int removed = 0;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const long pid = temporary_owner(it->path().filename().string(), file_name);
    if (pid > 0 && process_is_gone(pid) && fs::remove(it->path(), error)) ++removed;
  }
  return removed;
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  remove_stale_temporaries(path);
  const std::string temporary = temporary_name(path);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    throw std::runtime_error("cannot write " + temporary + ": " + std::strerror(errno));
  }
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      ::unlink(temporary.c_str());
      throw std::runtime_error("cannot write " + temporary + ": " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot finish writing " + temporary);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot rename " + temporary + " to " + path + ": " + reason);
  }
}

void check_output_file(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError(option, "empty; expected a file name");
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::is_directory(status)) {
    throw InputError(option, path + " is a folder; expected a file name");
  }
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    throw InputError(option, path +
                                 " is not a regular file (a device, pipe or socket); expected "
                                 "a file name");
  }
  const fs::path folder = folder_of(path);
  check_folder_writable(folder, option);
  if (fs::is_directory(folder, error)) {
    probe_folder(folder, fs::path(temporary_name(path)).filename().string(), option);
  }
}

void check_output_folder(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError(option, "empty; expected a folder");
  std::error_code error;
  if (fs::exists(path, error) && !fs::is_directory(path, error)) {
    throw InputError(option, path + " is a file; expected a folder");
  }
  check_folder_writable(path, option);
  if (fs::is_directory(path, error)) {
    probe_folder(path, ".etdmpc-probe.tmp." + std::to_string(::getpid()), option);
  }
}

}  // namespace etdmpc
