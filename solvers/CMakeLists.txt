etdmpc_library(solvers
  SOURCES problem.cpp solver.cpp registry.cpp pso/pso_solver.cpp
  DEPS etdmpc::common Eigen3::Eigen nlohmann_json::nlohmann_json)
