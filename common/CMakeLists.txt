etdmpc_library(common
  SOURCES did_you_mean.cpp json_reader.cpp json_path.cpp atomic_file.cpp
  DEPS nlohmann_json::nlohmann_json)
