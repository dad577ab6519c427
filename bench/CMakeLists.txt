etdmpc_library(studies
  SOURCES reproduction.cpp
  DEPS etdmpc::mpc etdmpc::problems etdmpc::common)
