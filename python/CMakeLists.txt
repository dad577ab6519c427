# The Python module `etdmpc` (pybind11 + NumPy, Debian's python3-pybind11 and python3-numpy): the
# FHOCP library, every solver backend (and Python callables as backends), scenarios and the closed
# loop, from Python. Built into <build>/python/etdmpc/; use it with
#   PYTHONPATH=build/release/python /usr/bin/python3 -c "import etdmpc"
# `cmake --install` puts the package under <prefix>/lib/python3/dist-packages/etdmpc/.
# Debian's interpreter: the one python3-pybind11 and python3-numpy are installed for (a pyenv or
# virtualenv python3 earlier on PATH has neither). -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})  # pybind11's own lookup agrees
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "etdmpc: the Python module is not built: pybind11 or the Python headers are "
                  "missing (apt-get install python3-pybind11 python3-dev, or scripts/bootstrap)")
  return()
endif()

pybind11_add_module(etdmpc_python MODULE NO_EXTRAS
  module.cpp json_convert.cpp problem_bindings.cpp python_solver.cpp solver_bindings.cpp
  closed_loop_bindings.cpp)
target_link_libraries(etdmpc_python PRIVATE etdmpc::studies etdmpc::mpc etdmpc::problems
                      etdmpc::solvers etdmpc::common etdmpc_warnings)
etdmpc_precompile(etdmpc_python <pybind11/pybind11.h> <pybind11/eigen.h> <pybind11/numpy.h>
                  <pybind11/stl.h> <nlohmann/json.hpp>)
set(package_dir ${PROJECT_BINARY_DIR}/python/etdmpc)
set_target_properties(etdmpc_python PROPERTIES OUTPUT_NAME _etdmpc
                      LIBRARY_OUTPUT_DIRECTORY ${package_dir})
# The package's Python part, copied beside the extension at every build.
add_custom_command(TARGET etdmpc_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/etdmpc/__init__.py
          ${package_dir}/__init__.py)

set(ETDMPC_INSTALL_PYTHONDIR lib/python3/dist-packages CACHE STRING
    "Where cmake --install puts the Python package (relative to the prefix)")
install(TARGETS etdmpc_python LIBRARY DESTINATION ${ETDMPC_INSTALL_PYTHONDIR}/etdmpc)
install(FILES etdmpc/__init__.py DESTINATION ${ETDMPC_INSTALL_PYTHONDIR}/etdmpc)
