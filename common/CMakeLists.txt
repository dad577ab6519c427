etdmpc_library(common
  SOURCES did_you_mean.cpp json_reader.cpp json_path.cpp atomic_file.cpp resources.cpp
  DEPS nlohmann_json::nlohmann_json)
# The last place the program looks for data/ and tools/ (common/resources.hpp).
target_compile_definitions(etdmpc_common PRIVATE ETDMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
