etdmpc_library(common
  SOURCES did_you_mean.cpp printable.cpp json_reader.cpp json_path.cpp atomic_file.cpp number_text.cpp resources.cpp
  DEPS nlohmann_json::nlohmann_json)
# Terminal number formatting (common/number_text.hpp); fmt stays out of the public headers.
target_link_libraries(etdmpc_common PRIVATE fmt::fmt)
etdmpc_precompile(etdmpc_common <nlohmann/json.hpp>)
# The last place the program looks for data/ and tools/ (common/resources.hpp).
target_compile_definitions(etdmpc_common PRIVATE ETDMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
