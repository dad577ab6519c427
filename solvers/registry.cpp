#include "solvers/registry.hpp"

#include <functional>
#include <map>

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

using Factory = std::function<std::unique_ptr<Solver>(const nlohmann::json&, const std::string&)>;

const std::map<std::string, Factory>& registry() {
  static const std::map<std::string, Factory> factories{
      {"pso", &make_pso_solver},
      {"nlopt", &make_nlopt_solver},
      {"ipopt", &make_ipopt_solver},
#ifdef ETDMPC_WITH_PAGMO
      {"pagmo", &make_pagmo_solver},
#endif
  };
  return factories;
}

}  // namespace

std::vector<std::string> solver_names() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : registry()) names.push_back(name);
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
  const auto it = factories.find(name);
  if (it == factories.end()) {
    throw InputError(join_path(path, "backend"), unknown_name("backend", name, solver_names()));
  }
  return it->second(spec, path);
}

nlohmann::json default_solver_spec() { return {{"backend", "pso"}}; }

}  // namespace etdmpc::solvers
