etdmpc_library(common
  SOURCES did_you_mean.cpp printable.cpp json_reader.cpp json_path.cpp atomic_file.cpp number_text.cpp resources.cpp
          mpi_world.cpp
  DEPS nlohmann_json::nlohmann_json)
# Terminal number formatting (common/number_text.hpp); fmt stays out of the public headers.
target_link_libraries(etdmpc_common PRIVATE fmt::fmt)
etdmpc_precompile(etdmpc_common <nlohmann/json.hpp>)
# The last place the program looks for data/ and tools/ (common/resources.hpp).
target_compile_definitions(etdmpc_common PRIVATE ETDMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# MPI for `--mpi` (common/mpi_world.hpp, docs/cluster.md): optional; without it the program is
# the same but for --mpi, which then names the packages to install.
find_package(MPI COMPONENTS CXX QUIET)
option(ETDMPC_WITH_MPI "Build the --mpi paths of the studies (on when MPI is found)" ${MPI_CXX_FOUND})
if(ETDMPC_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "ETDMPC_WITH_MPI is ON but MPI was not found (apt install libopenmpi-dev openmpi-bin)")
endif()
if(ETDMPC_WITH_MPI)
  target_compile_definitions(etdmpc_common PRIVATE ETDMPC_WITH_MPI=1)
  target_link_libraries(etdmpc_common PRIVATE MPI::MPI_CXX)
endif()
# Its tests (tests/CMakeLists.txt) need the launcher too.
find_program(ETDMPC_MPIEXEC NAMES mpirun mpiexec)
