etdmpc_library(studies
  SOURCES reproduction.cpp compare.cpp sweep.cpp sweep_loop.cpp suite.cpp sweep_summary.cpp
          cell_store.cpp scale.cpp
          study_spec.cpp statistics.cpp machine_info.cpp
          ioh_export.cpp csv_export.cpp replay_view.cpp mcap_writer.cpp mcap_export.cpp
          study_report.cpp mpi_cells.cpp
  DEPS etdmpc::mpc etdmpc::problems etdmpc::solvers etdmpc::common)
etdmpc_precompile(etdmpc_studies <nlohmann/json.hpp> <Eigen/Core>)
# The JSON schemas `export --mcap` writes into its files (mcap_schemas/: Foxglove's, MIT, and
# ours), compiled in as apps/view/ is: the program needs no data file to write a recording.
set(ETDMPC_MCAP_SCHEMAS ${CMAKE_CURRENT_SOURCE_DIR}/mcap_schemas/etdmpc.Metrics.json
    ${CMAKE_CURRENT_SOURCE_DIR}/mcap_schemas/foxglove.PosesInFrame.json
    ${CMAKE_CURRENT_SOURCE_DIR}/mcap_schemas/foxglove.SceneUpdate.json)
set(ETDMPC_MCAP_SCHEMAS_HEADER ${PROJECT_BINARY_DIR}/generated/bench/mcap_schemas.hpp)
add_custom_command(
  OUTPUT ${ETDMPC_MCAP_SCHEMAS_HEADER}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${ETDMPC_MCAP_SCHEMAS}" -DOUT=${ETDMPC_MCAP_SCHEMAS_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/mcap_schemas/embed.cmake
  DEPENDS ${ETDMPC_MCAP_SCHEMAS} ${CMAKE_CURRENT_SOURCE_DIR}/mcap_schemas/embed.cmake
  COMMENT "Embedding the JSON schemas of etdmpc export --mcap"
  VERBATIM)
target_sources(etdmpc_studies PRIVATE ${ETDMPC_MCAP_SCHEMAS_HEADER})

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
