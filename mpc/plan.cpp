#include "mpc/plan.hpp"

#include <algorithm>
#include <cmath>

namespace etdmpc::mpc {

int Plan::age_in_intervals(double t, double delta) const {
  return static_cast<int>(std::lround((t - start_time) / delta));
}

problems::UnicycleControl<double> Plan::control_at(double t, double delta) const {
  const int k = std::clamp(age_in_intervals(t, delta), 0, intervals() - 1);
  return {controls[2 * k], controls[2 * k + 1]};
}

void shift_and_hold(const Plan& plan, double t, double delta, Eigen::Ref<Eigen::VectorXd> out) {
  const int intervals = plan.intervals();
  const int age = std::max(0, plan.age_in_intervals(t, delta));
  for (int k = 0; k < intervals; ++k) {
    const int source = std::min(age + k, intervals - 1);  // (19): hold the last control
    out[2 * k] = plan.controls[2 * source];
    out[2 * k + 1] = plan.controls[2 * source + 1];
  }
}

Eigen::VectorXd shift_and_hold(const Plan& plan, double t, double delta) {
  Eigen::VectorXd out(plan.controls.size());
  shift_and_hold(plan, t, delta, out);
  return out;
}

}  // namespace etdmpc::mpc
