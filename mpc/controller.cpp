#include "mpc/controller.hpp"

#include <utility>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"

namespace etdmpc::mpc {
namespace {

constexpr std::pair<ControllerKind, const char*> kControllerNames[] = {
    {ControllerKind::kCentralized, "centralized"},
    {ControllerKind::kDistributed, "distributed"},
    {ControllerKind::kEvent, "event"},
};

}  // namespace

std::string to_string(ControllerKind kind) {
  for (const auto& [k, name] : kControllerNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

std::vector<std::string> controller_names() {
  std::vector<std::string> names;
  for (const auto& [k, name] : kControllerNames) names.emplace_back(name);
  return names;
}

ControllerKind controller_from_string(const std::string& name, const std::string& path) {
  for (const auto& [k, n] : kControllerNames) {
    if (name == n) return k;
  }
  throw InputError(path, unknown_name("controller", name, controller_names()));
}

}  // namespace etdmpc::mpc
