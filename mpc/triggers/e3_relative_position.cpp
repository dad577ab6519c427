// E3 (35)-(36): re-solve when some neighbour j is off its desired relative position,
//   ||p_i^p(t_c) - p^_j(t_c) - p_ij^d|| >= eps_p.
// The paper squares the norm and compares it with a threshold given in metres; we compare the
// distance itself (docs/design.md), so eps_p is in metres. p^_j is i's estimate of j (19); p_ij^d
// is the desired p_i - p_j. One neighbour past the threshold suffices. Parameter "eps_p" > 0,
// required.
#include <cmath>
#include <stdexcept>

#include "mpc/triggers/conditions.hpp"

namespace etdmpc::mpc::triggers {
namespace {

class RelativePositionCondition final : public TriggerCondition {
 public:
  explicit RelativePositionCondition(double eps_p) : eps_p_(eps_p) {}
  bool fires(const TriggerContext& ctx) const override {
    if (ctx.neighbor_positions.size() != ctx.neighbor_offsets.size()) {
      throw std::logic_error("E3: neighbor_positions and neighbor_offsets differ in size");
    }
    const Eigen::Vector2d p(ctx.state.px, ctx.state.py);
    for (std::size_t k = 0; k < ctx.neighbor_positions.size(); ++k) {
      const Eigen::Vector2d e = p - ctx.neighbor_positions[k] - ctx.neighbor_offsets[k];
      if (std::hypot(e.x(), e.y()) >= eps_p_) return true;
    }
    return false;
  }
  std::string name() const override { return "E3"; }
  nlohmann::json parameters() const override { return {{"eps_p", eps_p_}}; }

 private:
  double eps_p_;
};

}  // namespace

std::shared_ptr<const TriggerCondition> make_e3_relative_position(JsonObjectReader& policy_fields) {
  return std::make_shared<RelativePositionCondition>(
      read_positive_threshold(policy_fields, "eps_p"));
}

}  // namespace etdmpc::mpc::triggers
