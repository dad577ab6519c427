etdmpc_library(mpc
  SOURCES plan.cpp network.cpp disturbances.cpp passage_metrics.cpp information.cpp topology_repair.cpp thread_pool.cpp trigger.cpp trigger_registry.cpp
          triggers/e1_no_fly_zone.cpp triggers/e2_saturation.cpp triggers/e3_relative_position.cpp
          triggers/e4_centroid.cpp triggers/e5_cost_increase.cpp triggers/e6_horizon_used.cpp
          triggers/e4_age_aware_centroid.cpp
          triggers/e3_predictive_relative_position.cpp triggers/e4_predictive_centroid.cpp
          triggers/dynamic_threshold.cpp triggers/e3_dynamic_relative_position.cpp
          triggers/e4_dynamic_centroid.cpp triggers/self_triggered.cpp
          solve_cap.cpp step_record.cpp flight_size.cpp flight_state.cpp controller.cpp agent_controller.cpp
          committed_plan.cpp delay_compensation.cpp
          centralized_controller.cpp avoidance.cpp closed_loop.cpp run_summary.cpp run_result.cpp fhocp_capture.cpp
  DEPS etdmpc::problems etdmpc::solvers etdmpc::common Threads::Threads)
etdmpc_precompile(etdmpc_mpc <nlohmann/json.hpp> <Eigen/Core>)
