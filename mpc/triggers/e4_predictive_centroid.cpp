// E4-ahead: E4 (37)-(38) checked over the coming m periods of the held plans instead of at t_c
// alone: re-solve when, at some FHOCP node t_n = t_c + n delta / s with n <= m s,
//   ||p^_O(t_n) - p_O^d(t_n)|| >= eps_o,
// p^_O(t_n) = (p_i^p(t_n) + sum_{g != i} p^_g(t_n)) / N the centre the plans the agent knows
// (its own held plan from its measured state, the others' as shifted and held (19)-(20) or
// relayed) are predicted to fly, and p_O^d(t_n) the reference there. A static E4 fires only once
// the centre error has grown past eps_o; this one fires as soon as the held plans are predicted
// to let it grow (before a turn they did not see coming, or as held plans run out into their
// hold). m = 0 is E4. Parameters "eps_o" > 0 (m, shared with E4), required, and
// "lookahead_periods" m, a whole number >= 0 (K or more: the whole horizon), required (shared
// with E3-ahead).
#include <stdexcept>

#include "mpc/triggers/conditions.hpp"

namespace etdmpc::mpc::triggers {
namespace {

class PredictiveCentroidCondition final : public TriggerCondition {
 public:
  PredictiveCentroidCondition(double eps_o, std::int64_t periods)
      : eps_o_(eps_o), periods_(periods) {}
  bool fires(const TriggerContext& ctx, TriggerMemory& /*memory*/) const override {
    if (ctx.centroid_ahead.empty()) throw std::logic_error("E4-ahead: the context has no horizon");
    const std::size_t last = lookahead_last_node(periods_, ctx.substeps, ctx.centroid_ahead.size());
    for (std::size_t n = 0; n <= last; ++n) {
      if (predicted_centroid_error(ctx, n) >= eps_o_) return true;
    }
    return false;
  }
  std::string name() const override { return "E4-ahead"; }
  bool reads_horizon() const override { return true; }
  bool reads_centroid_horizon() const override { return true; }
  nlohmann::json parameters() const override {
    return {{"eps_o", eps_o_}, {"lookahead_periods", periods_}};
  }

 private:
  double eps_o_;
  std::int64_t periods_;
};

}  // namespace

std::shared_ptr<const TriggerCondition> make_e4_predictive_centroid(
    JsonObjectReader& policy_fields) {
  const double eps_o = read_positive_threshold(policy_fields, "eps_o");
  return std::make_shared<PredictiveCentroidCondition>(eps_o,
                                                       read_lookahead_periods(policy_fields));
}

}  // namespace etdmpc::mpc::triggers
