etdmpc_library(problems
  SOURCES prediction.cpp reference_trajectory.cpp scenario.cpp imperfections.cpp zone_clearance.cpp local_fhocp.cpp central_fhocp.cpp
          fhocp_builder.cpp fhocp_file.cpp fhocp_point.cpp scenario_generator.cpp zone_escape.cpp zone_detour.cpp passage_plan.cpp zone_cluster.cpp separation.cpp
          zone_barrier.cpp separation_barrier.cpp nearest_in_half_planes.cpp
  DEPS etdmpc::common etdmpc::solvers Eigen3::Eigen nlohmann_json::nlohmann_json)
etdmpc_precompile(etdmpc_problems <nlohmann/json.hpp> <Eigen/Core>)
