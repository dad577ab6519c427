# etdmpc inside another project with add_subdirectory (ETDMPC_SOURCE: the checkout), its headers
# included as from an installed tree.
cmake_minimum_required(VERSION 3.25)
project(etdmpc_subproject LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(ETDMPC_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(ETDMPC_BUILD_PYTHON OFF CACHE BOOL "" FORCE)
add_subdirectory(${ETDMPC_SOURCE} etdmpc)
add_executable(subproject_check ../consumer/rosenbrock.cpp)
target_link_libraries(subproject_check PRIVATE etdmpc::solvers)
