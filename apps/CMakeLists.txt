add_executable(etdmpc main.cpp)
target_link_libraries(etdmpc PRIVATE etdmpc::problems etdmpc::solvers etdmpc::common CLI11::CLI11 etdmpc_warnings)
# The binary sits at the top of the build folder: build/release/etdmpc.
set_target_properties(etdmpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
