// E3-ahead: E3 (35)-(36) checked over the coming m periods of the held plans instead of at t_c
// alone: re-solve when, for some neighbour j and some FHOCP node t_c + n delta / s with
// n <= m s,
//   ||p_i^p(t_n) - p^_j(t_n) - p_ij^d(t_n)|| >= eps_p,
// p_i^p the agent's held plan flown from its measured state, p^_j its estimate of j's plan, and
// p_ij^d the desired offset at t_n (it turns with the path in the path frame). A static E3 fires
// only once the error has grown past eps_p; this one fires as soon as the plans the agents hold
// are predicted to let it grow, e.g. before a turn the held plans did not see coming. m = 0 is E3.
// Parameters "eps_p" > 0 (m, shared with E3), required, and "lookahead_periods" m, a whole
// number >= 0 (K or more: the whole horizon), required.
#include <stdexcept>

#include "mpc/triggers/conditions.hpp"

namespace etdmpc::mpc::triggers {
namespace {

class PredictiveRelativePositionCondition final : public TriggerCondition {
 public:
  PredictiveRelativePositionCondition(double eps_p, std::int64_t periods)
      : eps_p_(eps_p), periods_(periods) {}
  bool fires(const TriggerContext& ctx, TriggerMemory& /*memory*/) const override {
    if (ctx.own_track.empty()) throw std::logic_error("E3-ahead: the context has no horizon");
    const std::size_t last = lookahead_last_node(periods_, ctx.substeps, ctx.own_track.size());
    for (std::size_t n = 0; n <= last; ++n) {
      if (predicted_relative_position_error(ctx, n) >= eps_p_) return true;
    }
    return false;
  }
  std::string name() const override { return "E3-ahead"; }
  bool reads_horizon() const override { return true; }
  nlohmann::json parameters() const override {
    return {{"eps_p", eps_p_}, {"lookahead_periods", periods_}};
  }

 private:
  double eps_p_;
  std::int64_t periods_;
};

}  // namespace

std::shared_ptr<const TriggerCondition> make_e3_predictive_relative_position(
    JsonObjectReader& policy_fields) {
  const double eps_p = read_positive_threshold(policy_fields, "eps_p");
  return std::make_shared<PredictiveRelativePositionCondition>(
      eps_p, read_lookahead_periods(policy_fields));
}

}  // namespace etdmpc::mpc::triggers
