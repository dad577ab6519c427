etdmpc_library(studies
  SOURCES reproduction.cpp compare.cpp sweep.cpp sweep_loop.cpp suite.cpp sweep_summary.cpp
          cell_store.cpp scale.cpp
          study_spec.cpp statistics.cpp machine_info.cpp
          ioh_export.cpp csv_export.cpp replay_view.cpp
  DEPS etdmpc::mpc etdmpc::problems etdmpc::solvers etdmpc::common)
etdmpc_precompile(etdmpc_studies <nlohmann/json.hpp> <Eigen/Core>)

# Google Benchmark suites, one executable each (docs/benchmarks.md: how to run, filter, write
# JSON and compare two builds).
if(NOT ETDMPC_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
foreach(suite kernels solvers closed_loop)
  add_executable(bench_${suite} ${suite}_benchmark.cpp)
  target_link_libraries(bench_${suite} PRIVATE etdmpc::studies benchmark::benchmark etdmpc_warnings)
  target_compile_definitions(bench_${suite} PRIVATE ETDMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(bench_${suite} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
  etdmpc_precompile(bench_${suite} <benchmark/benchmark.h> <nlohmann/json.hpp> <Eigen/Core>)
endforeach()
