add_library(etdmpc_cli STATIC cli_main.cpp cli_support.cpp parse_error.cpp validate_command.cpp solve_command.cpp fhocp_command.cpp run_command.cpp
            reproduce_command.cpp compare_command.cpp sweep_command.cpp generate_command.cpp
            scale_command.cpp suite_command.cpp export_command.cpp view_command.cpp
            report_support.cpp)
target_link_libraries(etdmpc_cli PUBLIC etdmpc::studies etdmpc::mpc etdmpc::problems etdmpc::solvers etdmpc::common CLI11::CLI11
                      PRIVATE etdmpc_warnings)
etdmpc_precompile(etdmpc_cli <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Core>)
# The command files are compiled together, a few per unit: each unit that calls CLI11 (header-only
# 2.1) generates its code again, about 8 s a file even with the precompiled header
# (docs/benchmarks.md, "Build time"). So a name local to one command file must not be reused in
# another: what two of them need goes into cli_support.
if(ETDMPC_UNITY_APPS)
  set_target_properties(etdmpc_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
# The program and its tests find data/ and tools/ through common/resources.hpp.
add_executable(etdmpc main.cpp)
target_link_libraries(etdmpc PRIVATE etdmpc_cli etdmpc_warnings)
# The binary sits at the top of the build folder: build/release/etdmpc.
set_target_properties(etdmpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The replay page of `etdmpc view` (apps/view/) is compiled into the program, not installed
# beside it: the one binary then works from a build tree, after `cmake --install` and copied
# anywhere, and a page can never be written from a template of another version.
set(ETDMPC_VIEWER_PAGE ${PROJECT_BINARY_DIR}/generated/apps/view/viewer_page.hpp)
set(ETDMPC_VIEWER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.html
    ${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.css ${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.js)
add_custom_command(
  OUTPUT ${ETDMPC_VIEWER_PAGE}
  COMMAND ${CMAKE_COMMAND} -DHTML=${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.html
          -DSTYLE=${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.css
          -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/view/viewer.js -DOUT=${ETDMPC_VIEWER_PAGE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/view/embed.cmake
  DEPENDS ${ETDMPC_VIEWER_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/view/embed.cmake
  COMMENT "Embedding the replay page of etdmpc view"
  VERBATIM)
target_sources(etdmpc_cli PRIVATE ${ETDMPC_VIEWER_PAGE})
# The study report page (apps/report/) of suite, sweep, merge and compare, embedded the same way.
set(ETDMPC_REPORT_PAGE ${PROJECT_BINARY_DIR}/generated/apps/report/report_page.hpp)
set(ETDMPC_REPORT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/report/report.html
    ${CMAKE_CURRENT_SOURCE_DIR}/report/report.css ${CMAKE_CURRENT_SOURCE_DIR}/report/report.js)
add_custom_command(
  OUTPUT ${ETDMPC_REPORT_PAGE}
  COMMAND ${CMAKE_COMMAND} -DHTML=${CMAKE_CURRENT_SOURCE_DIR}/report/report.html
          -DSTYLE=${CMAKE_CURRENT_SOURCE_DIR}/report/report.css
          -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/report/report.js -DOUT=${ETDMPC_REPORT_PAGE}
          -DNAME=kReportPage -P ${CMAKE_CURRENT_SOURCE_DIR}/view/embed.cmake
  DEPENDS ${ETDMPC_REPORT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/view/embed.cmake
  COMMENT "Embedding the study report page"
  VERBATIM)
target_sources(etdmpc_cli PRIVATE ${ETDMPC_REPORT_PAGE})
