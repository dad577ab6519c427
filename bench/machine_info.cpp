#include "bench/machine_info.hpp"

#include <fstream>
#include <string>
#include <thread>

#include <unistd.h>

#include "common/build_info.hpp"

namespace etdmpc::bench {
namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

std::string host_name() {
  char name[256] = {};
  return gethostname(name, sizeof name - 1) == 0 ? std::string(name) : "unknown";
}

}  // namespace

nlohmann::json machine_info() {
  return {{"cpu", cpu_model()},
          {"hardware_threads", std::thread::hardware_concurrency()},
          {"host", host_name()},
          {"build",
           {{"version", build_info::kVersion},
            {"git_commit", build_info::kGitCommit},
            {"compiler", build_info::kCompiler},
            {"build_type", build_info::kBuildType}}}};
}

}  // namespace etdmpc::bench
