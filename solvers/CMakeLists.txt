# Debian ships two NLopt configs exporting NLopt::nlopt: prefer libnlopt_cxx, which adds the
# algorithms written in C++ (GN_AGS, GD_STOGO, GD_STOGO_RAND) to the plain C library.
find_package(NLopt 2.7 REQUIRED CONFIG HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(pagmo CONFIG QUIET)
option(ETDMPC_WITH_PAGMO "Build the pagmo2 backends (on when pagmo2 is found)" ${pagmo_FOUND})
if(ETDMPC_WITH_PAGMO AND NOT pagmo_FOUND)
  message(FATAL_ERROR "ETDMPC_WITH_PAGMO is ON but pagmo2 was not found (apt install libpagmo-dev)")
endif()

set(backend_sources pso/pso_solver.cpp nlopt/nlopt_solver.cpp ipopt/ipopt_solver.cpp)
set(backend_deps ${NLOPT_LIBRARIES} PkgConfig::IPOPT)  # NLopt::nlopt_cxx or NLopt::nlopt
if(ETDMPC_WITH_PAGMO)
  list(APPEND backend_sources pagmo/pagmo_solver.cpp)
  list(APPEND backend_deps Pagmo::pagmo)
endif()

etdmpc_library(solvers
  SOURCES problem.cpp budget.cpp setting_error.cpp solver.cpp solver_spec.cpp derivatives.cpp start_projection.cpp evaluation_guard.cpp solve_result.cpp registry.cpp ${backend_sources}
  DEPS etdmpc::common Eigen3::Eigen nlohmann_json::nlohmann_json ${backend_deps})
if(ETDMPC_WITH_PAGMO)
  target_compile_definitions(etdmpc_solvers PUBLIC ETDMPC_WITH_PAGMO=1)
endif()
etdmpc_precompile(etdmpc_solvers <nlohmann/json.hpp> <Eigen/Core>)
