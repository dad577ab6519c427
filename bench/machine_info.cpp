#include "bench/machine_info.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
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

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", text, static_cast<int>(millis));
  return out;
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

nlohmann::json cell_provenance(int rank, int ranks, int threads) {
  nlohmann::json provenance = machine_info();
  provenance["rank"] = rank;
  provenance["ranks"] = ranks;
  provenance["threads"] = threads;
  provenance["finished_at"] = utc_now();
  return provenance;
}

}  // namespace etdmpc::bench
