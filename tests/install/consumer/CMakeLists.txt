# A project of your own on an installed etdmpc: bring your own problem, solve it with the suite's
# backends. Configure with -DCMAKE_PREFIX_PATH=<the prefix etdmpc was installed to>.
cmake_minimum_required(VERSION 3.25)
project(etdmpc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(etdmpc 0.1 REQUIRED)
add_executable(rosenbrock rosenbrock.cpp)
target_link_libraries(rosenbrock PRIVATE etdmpc::solvers)
