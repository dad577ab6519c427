#pragma once
// Bad input (a malformed file, a wrong type, an impossible value) is reported by throwing
// InputError at the point of reading. It carries the JSON path of the offending field so that
// apps/ can print one line that names the field and the fix, and exit with code 2.
#include <stdexcept>
#include <string>

namespace etdmpc {

class InputError : public std::runtime_error {
 public:
  /// path: where the bad value sits, e.g. "agents[1].state.v"; what: what is wrong and what is
  /// expected, e.g. "300 is outside [v_min, v_max] = [60, 250]".
  InputError(std::string path, std::string what)
      : std::runtime_error(path.empty() ? what : path + ": " + what),
        path_(std::move(path)),
        what_(std::move(what)) {}

  const std::string& path() const { return path_; }
  const std::string& reason() const { return what_; }

 private:
  std::string path_;
  std::string what_;
};

}  // namespace etdmpc
