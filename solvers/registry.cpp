#include "solvers/registry.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <stdexcept>

#include "common/did_you_mean.hpp"
#include "common/json_reader.hpp"
#include "solvers/ipopt/ipopt_solver.hpp"
#include "solvers/nlopt/nlopt_solver.hpp"
#include "solvers/pso/pso_solver.hpp"
#ifdef ETDMPC_WITH_PAGMO
#include "solvers/pagmo/pagmo_solver.hpp"
#endif

namespace etdmpc::solvers {
namespace {

const std::map<std::string, BackendFactory>& registry() {
  static const std::map<std::string, BackendFactory> factories{
      {"pso", &make_pso_solver},
      {"nlopt", &make_nlopt_solver},
      {"ipopt", &make_ipopt_solver},
#ifdef ETDMPC_WITH_PAGMO
      {"pagmo", &make_pagmo_solver},
#endif
  };
  return factories;
}

/// Backends added at run time (register_backend), behind their mutex.
struct Added {
  std::mutex mutex;
  std::map<std::string, BackendFactory> factories;
};
Added& added() {
  static Added a;
  return a;
}

}  // namespace

void register_backend(const std::string& name, BackendFactory factory) {
  if (name.empty()) throw std::invalid_argument("register_backend: empty backend name");
  if (registry().count(name) != 0) {
    throw std::invalid_argument("register_backend: \"" + name + "\" is a built-in backend");
  }
  if (!factory) throw std::invalid_argument("register_backend: no factory for \"" + name + "\"");
  Added& a = added();
  std::lock_guard<std::mutex> lock(a.mutex);
  a.factories[name] = std::move(factory);
}

bool unregister_backend(const std::string& name) {
  Added& a = added();
  std::lock_guard<std::mutex> lock(a.mutex);
  return a.factories.erase(name) != 0;
}

std::vector<std::string> solver_names() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : registry()) names.push_back(name);
  Added& a = added();
  std::lock_guard<std::mutex> lock(a.mutex);
  for (const auto& [name, factory] : a.factories) names.push_back(name);
  std::sort(names.begin(), names.end());
  return names;
}

std::unique_ptr<Solver> make_solver(const nlohmann::json& spec, const std::string& path) {
  if (!spec.is_object()) {
    throw InputError(
        path, "expected a solver object such as {\"backend\":\"pso\"}, got " + describe_type(spec));
  }
  const auto backend = spec.find("backend");
  if (backend == spec.end()) {
    throw InputError(join_path(path, "backend"), "missing required field");
  }
  const std::string name = expect_string(*backend, join_path(path, "backend"));
  const auto& factories = registry();
  if (const auto it = factories.find(name); it != factories.end()) return it->second(spec, path);
  BackendFactory factory;
  {
    Added& a = added();
    std::lock_guard<std::mutex> lock(a.mutex);
    if (const auto it = a.factories.find(name); it != a.factories.end()) factory = it->second;
  }
  if (!factory) {
    throw InputError(join_path(path, "backend"), unknown_name("backend", name, solver_names()));
  }
  return factory(spec, path);  // outside the lock: a factory may take its time (or the GIL)
}

nlohmann::json default_solver_spec() { return {{"backend", "pso"}}; }

}  // namespace etdmpc::solvers
