etdmpc_library(studies
  SOURCES reproduction.cpp compare.cpp machine_info.cpp
  DEPS etdmpc::mpc etdmpc::problems etdmpc::solvers etdmpc::common)
