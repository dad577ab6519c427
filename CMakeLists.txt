cmake_minimum_required(VERSION 3.25)
project(etdmpc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ETDMPC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ETDMPC_BUILD_BENCHMARKS "Build the Google Benchmark suites in bench/" ON)
option(ETDMPC_WERROR "Treat warnings as errors (on by default when the CI environment variable is set)" "$ENV{CI}")
option(ETDMPC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ETDMPC_BUILD_PYTHON "Build the Python module etdmpc (on when pybind11 is found)" ON)
option(ETDMPC_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; instruments every library)" OFF)
option(ETDMPC_UNITY_APPS "Compile the command files of apps/ a few per unit (faster: CLI11 is header-only)" ON)
option(ETDMPC_FAST_KERNELS "Opt-in speed at the price of bit-stable records: AVX2 (-march=x86-64-v3) and the heading carried across the prediction's intervals by recurrence; results differ from the default build's in the last digits (docs/benchmarks.md, \"The fast-kernels build\")" OFF)
option(ETDMPC_PRECOMPILED_HEADERS "Precompile the heavy third-party headers once per target (docs/benchmarks.md, \"Build time\")" ON)
if(ETDMPC_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ETDMPC_BUILD_FUZZERS needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with -DCMAKE_CXX_COMPILER=clang++-14, or use the preset: cmake --preset fuzz")
endif()

# The default build is the portable x86-64 baseline (SSE2) without floating-point contraction, so
# that every record is bit-identical on every x86-64 machine. The fast-kernels build gives that up.
set(ETDMPC_BUILD_TYPE_TEXT "${CMAKE_BUILD_TYPE}")
if(ETDMPC_FAST_KERNELS)
  add_compile_options(-march=x86-64-v3 -ffp-contract=off)
  add_compile_definitions(ETDMPC_HEADING_RECURRENCE=1)
  set(ETDMPC_BUILD_TYPE_TEXT "${CMAKE_BUILD_TYPE}, fast kernels (x86-64-v3, heading recurrence)")
endif()

# The libraries also go into the Python module (a shared object): compile them position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

# Warnings for our own targets only (never for third-party headers).
add_library(etdmpc_warnings INTERFACE)
target_compile_options(etdmpc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(ETDMPC_WERROR)
  target_compile_options(etdmpc_warnings INTERFACE -Werror)
endif()
if(ETDMPC_BUILD_FUZZERS)
  # Coverage instrumentation for libFuzzer in every library; fuzz/ links the fuzzer's main, every
  # other program (the tests, etdmpc) the runtime without a main.
  target_compile_options(etdmpc_warnings INTERFACE -fsanitize=fuzzer-no-link)
  target_link_options(etdmpc_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(ETDMPC_SANITIZE OR ETDMPC_BUILD_FUZZERS)
  target_compile_options(etdmpc_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(etdmpc_warnings INTERFACE -fsanitize=address,undefined)
  # Under ASan Eigen stops trusting malloc's alignment and frees through its own aligned
  # allocator; libpagmo (built without ASan) allocates the Eigen members of cmaes/xnes with plain
  # malloc, so the two would disagree. Tell Eigen that malloc is aligned, as it is on glibc.
  target_compile_definitions(etdmpc_warnings INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# Records name the commit they were built from.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE ETDMPC_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ETDMPC_GIT_COMMIT)
  set(ETDMPC_GIT_COMMIT "unknown")
endif()
configure_file(common/build_info.hpp.in ${PROJECT_BINARY_DIR}/generated/common/build_info.hpp @ONLY)

# <etdmpc/solvers/problem.hpp> from a project that adds this one with add_subdirectory, as from
# an installed tree: include/etdmpc/<folder> in the build folder links to each source folder.
foreach(folder common solvers problems mpc bench)
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/etdmpc)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${PROJECT_BINARY_DIR}/include/etdmpc/${folder} SYMBOLIC)
endforeach()

# etdmpc_precompile(TARGET HEADER...): the third-party headers most of TARGET's files include
# (nlohmann/json, Eigen, CLI11, pybind11), parsed once for the target instead of once per file.
# Not for the tests: it gained nothing measurable there, and with it GCC 12 reports false
# -Warray-bounds in std::string's operator+ inlined into them.
# CLI11 2.1 is header-only and costs about 6 s per file that includes it; json about 2 s, Eigen 1 s.
# Only third-party headers go in, so a file of ours that forgets an include of ours still fails.
function(etdmpc_precompile target)
  if(ETDMPC_PRECOMPILED_HEADERS)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# etdmpc_library(NAME SOURCES... DEPS...): one library target per folder, etdmpc::NAME, installed
# and exported under the same name. Inside the tree headers are included from the repository root
# ("solvers/solver.hpp"); installed, they sit under include/etdmpc/, and both include/ and
# include/etdmpc/ are on the path, so <etdmpc/solvers/solver.hpp> and the headers' own includes
# resolve.
function(etdmpc_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(etdmpc_${name} ${ARG_SOURCES})
  add_library(etdmpc::${name} ALIAS etdmpc_${name})
  set_target_properties(etdmpc_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(etdmpc_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/etdmpc>)
  target_link_libraries(etdmpc_${name} PUBLIC ${ARG_DEPS} PRIVATE $<BUILD_INTERFACE:etdmpc_warnings>)
  install(TARGETS etdmpc_${name} EXPORT etdmpcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/etdmpc/${folder}
          FILES_MATCHING PATTERN "*.hpp")
endfunction()

add_subdirectory(common)
add_subdirectory(solvers)
add_subdirectory(problems)
add_subdirectory(mpc)
add_subdirectory(bench)
add_subdirectory(apps)
if(ETDMPC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(ETDMPC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(ETDMPC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
