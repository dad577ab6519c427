#include "mpc/step_record.hpp"

namespace etdmpc::mpc {

void record_solve(StepRecord& step, const solvers::Result& result) {
  step.solver_status = result.status;
  step.message = result.message;
  step.evaluations = result.evaluations;
  step.solver_seconds = result.seconds;
}

}  // namespace etdmpc::mpc
