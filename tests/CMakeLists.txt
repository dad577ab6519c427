include(GoogleTest)

# etdmpc_test(NAME SOURCES... LIBS...): one test executable per component, mirroring the folders.
function(etdmpc_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main etdmpc_warnings)
  target_compile_definitions(${name} PRIVATE ETDMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

etdmpc_test(common_test
  SOURCES common/did_you_mean_test.cpp common/json_reader_test.cpp common/json_path_test.cpp
          common/printable_test.cpp common/atomic_file_test.cpp common/mpi_world_test.cpp
  LIBS etdmpc::common)
etdmpc_test(solvers_test
  SOURCES solvers/pso_solver_test.cpp solvers/registry_test.cpp solvers/test_problems.cpp
          solvers/budget_test.cpp solvers/evaluation_guard_test.cpp solvers/backend_contract_test.cpp
          solvers/nlopt_solver_test.cpp solvers/ipopt_solver_test.cpp
          solvers/start_projection_test.cpp
          $<$<BOOL:${ETDMPC_WITH_PAGMO}>:solvers/pagmo_solver_test.cpp>
  LIBS etdmpc::solvers)
etdmpc_test(problems_test
  SOURCES problems/unicycle_test.cpp problems/reference_trajectory_test.cpp
          problems/scenario_test.cpp problems/no_fly_zone_test.cpp
          problems/local_fhocp_test.cpp problems/central_fhocp_test.cpp
          problems/fhocp_gradient_test.cpp problems/scenario_generator_test.cpp
          problems/local_fhocp_batch_test.cpp problems/cost_options_test.cpp problems/path_frame_test.cpp
          problems/zone_detour_test.cpp problems/passage_plan_test.cpp
          problems/zone_escape_test.cpp problems/zone_cluster_test.cpp
          problems/fhocp_slsqp_start_test.cpp
          problems/fhocp_gap_test.cpp problems/zone_barrier_test.cpp
          problems/separation_barrier_test.cpp problems/nearest_in_half_planes_test.cpp
          problems/batch_rollout_heading_test.cpp
  LIBS etdmpc::problems)
etdmpc_test(mpc_test
  SOURCES mpc/plan_test.cpp mpc/information_test.cpp mpc/thread_pool_test.cpp mpc/trigger_test.cpp
          mpc/trigger_memory_test.cpp mpc/solve_cap_test.cpp mpc/network_test.cpp
          mpc/disturbances_test.cpp mpc/closed_loop_network_test.cpp mpc/topology_repair_test.cpp
          mpc/delay_compensation_test.cpp
          mpc/closed_loop_test.cpp mpc/run_summary_test.cpp mpc/avoidance_test.cpp mpc/separation_test.cpp mpc/passage_metrics_test.cpp
          mpc/fhocp_capture_test.cpp mpc/flight_size_test.cpp
  LIBS etdmpc::mpc)
etdmpc_test(bench_test
  SOURCES bench/compare_test.cpp bench/sweep_test.cpp bench/scale_test.cpp bench/statistics_test.cpp
          bench/cell_store_test.cpp bench/study_spec_test.cpp bench/suite_test.cpp bench/reproduction_test.cpp
          bench/ioh_export_test.cpp bench/csv_export_test.cpp bench/replay_view_test.cpp
          bench/mcap_writer_test.cpp bench/mcap_export_test.cpp bench/study_report_test.cpp
          bench/mpi_cells_test.cpp
  LIBS etdmpc::studies)

# The program end to end (exit codes, one-line errors, outputs).
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/cli_test.sh $<TARGET_FILE:etdmpc>
                          ${PROJECT_SOURCE_DIR})
# Studies over MPI ranks (docs/cluster.md): mpirun -n 2 and -n 3 against one process, a rank
# killed mid-study, bad use. Only where the build has MPI and a launcher is installed.
if(ETDMPC_WITH_MPI AND ETDMPC_MPIEXEC)
  add_test(NAME mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/mpi_test.sh $<TARGET_FILE:etdmpc>
                            ${PROJECT_SOURCE_DIR} ${ETDMPC_MPIEXEC})
  set_tests_properties(mpi PROPERTIES TIMEOUT 300)
endif()
# The one validation path: what `validate` refuses, every command refuses in the same words.
if(TARGET etdmpc_python)
  set(ETDMPC_PYTHON_MODULE_DIR ${PROJECT_BINARY_DIR}/python)
endif()
add_test(NAME one_path COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/one_path_test.sh
                               $<TARGET_FILE:etdmpc> ${PROJECT_SOURCE_DIR} ${ETDMPC_PYTHON_MODULE_DIR})
# The figure scripts on a small record, sweep summary and compare result.
add_test(NAME plots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_test.sh $<TARGET_FILE:etdmpc>
                            ${PROJECT_SOURCE_DIR})
# tools/animate_run.py: an mp4 and a gif of a short flight, their frame counts and sizes (ffprobe).
add_test(NAME animate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/animate_test.sh
                              $<TARGET_FILE:etdmpc> ${PROJECT_SOURCE_DIR})
# The profile arithmetic of tools/plot_profiles.py on hand-worked examples (no matplotlib needed).
add_test(NAME profiles_arithmetic COMMAND /usr/bin/python3
                                          ${CMAKE_CURRENT_SOURCE_DIR}/tools/profiles_test.py
                                          ${PROJECT_SOURCE_DIR})
# etdmpc export and compare's IOHprofiler data and problem patterns, end to end.
add_test(NAME formats COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/formats_test.sh
                              $<TARGET_FILE:etdmpc> ${PROJECT_SOURCE_DIR})
# The standalone NumPy evaluator of FHOCP files against etdmpc fhocp eval on the whole library.
add_test(NAME fhocp_reference
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/fhocp_reference_test.py
                 $<TARGET_FILE:etdmpc> ${PROJECT_SOURCE_DIR})

# cmake --install to a temporary prefix, then a project of its own built against it, and the
# installed program and Python package run from elsewhere. Not in a sanitizer build: its installed
# libraries are instrumented, and a consumer built without the sanitizer runtime cannot link them.
if(NOT ETDMPC_SANITIZE AND NOT ETDMPC_BUILD_FUZZERS)
  add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR}
                                ${PROJECT_SOURCE_DIR})
  set_tests_properties(install PROPERTIES TIMEOUT 600)
endif()

# The Python module, with pytest (Debian's python3-pytest), one test per file.
if(TARGET etdmpc_python)
  foreach(part fhocp solve closed_loop)
    add_test(NAME python_${part}
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${part}.py)
    set_tests_properties(python_${part} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ETDMPC_BINARY=$<TARGET_FILE:etdmpc>;ETDMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      TIMEOUT 300)
  endforeach()
endif()
# etdmpc view: its replay page in headless Chromium (tests/apps/view_browser.py over the DevTools
# protocol; the screenshot lands in this folder as view_replay.png), and its refusals of bad input.
add_test(NAME view_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/view_test.sh $<TARGET_FILE:etdmpc>
                                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(view_browser PROPERTIES TIMEOUT 300)
# The study reports of suite, compare and sweep in headless Chromium (tests/apps/report_browser.py;
# the screenshot of the suite's lands in this folder as report_suite.png).
add_test(NAME report_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/report_test.sh
                                     $<TARGET_FILE:etdmpc> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(report_browser PROPERTIES TIMEOUT 300)
add_test(NAME view_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/view_input_test.sh $<TARGET_FILE:etdmpc>
                                 ${PROJECT_SOURCE_DIR})
# etdmpc export --mcap read by the reference reader @mcap/core (npm ci in tools/mcap-check from its
# lockfile: needs node, npm and the npm registry), and its refusals of bad input.
add_test(NAME mcap_export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/mcap_test.sh $<TARGET_FILE:etdmpc>
                                  ${PROJECT_SOURCE_DIR})
set_tests_properties(mcap_export PROPERTIES TIMEOUT 300)
