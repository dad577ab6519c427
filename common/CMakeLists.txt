etdmpc_library(common
  SOURCES json_reader.cpp atomic_file.cpp
  DEPS nlohmann_json::nlohmann_json)
