#pragma once
// Event-triggered re-solving, Section III.C: at each update instant t_c an agent that holds a
// plan looks at its prediction under that plan and asks its TriggerPolicy whether to solve
// Problem 2 again. A TriggerCondition is one of E1..E6 (or a new one: one class plus one line in
// trigger_registry.cpp). A policy is an ordered list of conditions; it reports the first that
// fired and every one that would have. A condition may keep memory between instants (the dynamic
// conditions' internal variable, the self-triggered condition's next solve instant): one
// TriggerMemory per agent and condition, owned by whoever runs the agents (AgentController).
// A policy may also cap how many agents re-solve per instant (TriggerCap).
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/json_reader.hpp"
#include "problems/scenario.hpp"
#include "problems/unicycle.hpp"

namespace etdmpc::mpc {

/// What an agent sees at t_c when deciding, under the plan it holds.
struct TriggerContext {
  int instant = 0;                                    ///< c, with t_c = c * delta
  double t = 0.0;                                     ///< t_c, s
  double delta = 0.5;                                 ///< update period, s
  double horizon = 4.0;                               ///< Tp, s
  double last_solve_time = 0.0;                       ///< t_k, when the held plan was computed
  problems::UnicycleState<double> state;              ///< own (predicted = measured) state at t_c
  problems::UnicycleControl<double> planned_control;  ///< u_i^p(t_c) from the held plan
  problems::UnicycleLimits limits;
  std::vector<Eigen::Vector2d> neighbor_positions;  ///< p^_j(t_c), j in N_i
  std::vector<Eigen::Vector2d> neighbor_offsets;    ///< p_ij^d, j in N_i
  /// The coming horizon at the FHOCP's nodes t_c + n delta / substeps, n = 0..K substeps
  /// (filled only for a policy with a condition that reads_horizon(); empty otherwise):
  int substeps = 5;
  std::vector<Eigen::Vector2d> own_track;  ///< p_i^p under the held plan, from the measured state
  std::vector<std::vector<Eigen::Vector2d>> neighbor_tracks;  ///< [j][node]: p^_j
  std::vector<std::vector<Eigen::Vector2d>> offsets_ahead;    ///< [j][node]: p_ij^d at the node
  /// [node]: the centre the known plans fly, (p_i^p + sum_{g != i} p^_g) / N, and the reference
  /// (filled only for a policy with a condition that reads_centroid_horizon(): it sums N tracks).
  std::vector<Eigen::Vector2d> centroid_ahead;
  std::vector<Eigen::Vector2d> reference_ahead;
  Eigen::Vector2d estimated_centroid{0.0, 0.0};  ///< (p_i + sum_{j != i} p^_j(t_c)) / N
  Eigen::Vector2d reference{0.0, 0.0};           ///< p_O^d(t_c)
  std::vector<problems::NoFlyZone> zones;
  /// Age of the oldest information agent i's estimates of the others rest on, s: the largest
  /// over g != i of min(hops(i, g), c) * delta (what was relayed over the most hops, or the t_0
  /// knowledge while nothing has arrived yet). 0 for a single agent.
  double oldest_information_age = 0.0;
  double predicted_cost = 0.0;       ///< J_i^p(t_c): the held plan's cost in today's FHOCP
  std::vector<double> cost_history;  ///< J_i at instants 0..c-1 (solved or predicted)
};

/// What one condition remembers of one agent from one instant to the next: a few numbers whose
/// meaning each stateful condition states (e.g. the dynamic conditions' eta_i in values[0]).
/// Stateless conditions (E1..E6 and most of ours) neither read nor write it.
struct TriggerMemory {
  std::array<double, 4> values{};
};

class TriggerCondition {
 public:
  virtual ~TriggerCondition() = default;
  /// True when this condition asks for a new solve at ctx.t. Called once per agent and instant
  /// (also when another condition fires first), with that agent's memory of this condition.
  virtual bool fires(const TriggerContext& ctx, TriggerMemory& memory) const = 0;
  /// The memory of an agent before its first decision (c = 1; everyone solves at t_0).
  virtual TriggerMemory initial_memory() const { return {}; }
  /// "E1".."E6" or the condition's own name.
  virtual std::string name() const = 0;
  /// The thresholds it runs with, defaults filled in (e.g. {"eta": 1.0}); merged into the
  /// policy's resolved spec so that records show what ran.
  virtual nlohmann::json parameters() const { return nlohmann::json::object(); }
  /// Whether fires() reads the context's horizon fields (own_track, neighbor_tracks,
  /// offsets_ahead), which cost a rollout and copies per agent and instant to fill.
  virtual bool reads_horizon() const { return false; }
  /// Whether fires() also reads centroid_ahead and reference_ahead (implies reads_horizon()).
  virtual bool reads_centroid_horizon() const { return false; }
};

/// A cap on how many agents re-solve per instant (priority triggering): of the agents whose
/// conditions fired, at most `max_solves` re-solve, chosen by `priority`; the others defer (fly
/// their held plan and ask again at the next instant). "formation": at most k in the whole
/// formation; "neighbourhood": at most k of any agent's closed neighbourhood {j} + N_j.
struct TriggerCap {
  enum class Scope { kFormation, kNeighbourhood };
  enum class Priority {
    kAge,    ///< the oldest plan first (t_c - t_k): round robin among those that fired
    kError,  ///< the largest relative-position error ||p_i - p^_j - p_ij^d|| over j in N_i first
             ///< (can starve: an agent whose error stays small may never solve)
  };
  int max_solves = 0;  ///< 0: no cap
  Scope scope = Scope::kFormation;
  Priority priority = Priority::kAge;
  bool active() const { return max_solves > 0; }
};

struct TriggerDecision {
  bool solve = false;
  std::string first;               ///< the condition that decided (empty when none fired)
  std::vector<std::string> fired;  ///< every condition that fired, in policy order
};

class TriggerPolicy {
 public:
  /// Builds from JSON: {"policy":"always"} (time-triggered: solve at every instant) or
  /// {"policy":"event","conditions":["E3","E4","E6"],"eps_p":30,"eps_o":20,...}. Throws
  /// InputError naming the field (unknown condition with suggestion, missing threshold, ...).
  static TriggerPolicy from_json(const nlohmann::json& spec, const std::string& path = "trigger");

  /// The decision at ctx.t of an agent whose memory of each condition is `memory` (one entry per
  /// condition, in policy order, from initial_memory()); updates the memory.
  TriggerDecision decide(const TriggerContext& ctx, std::span<TriggerMemory> memory) const;
  /// The decision of an agent at its first decision (fresh memory): for stateless policies the
  /// decision at any instant.
  TriggerDecision decide(const TriggerContext& ctx) const;
  /// One agent's memory before its first decision: one entry per condition.
  std::vector<TriggerMemory> initial_memory() const;
  bool always() const { return always_; }
  /// The cap on re-solves per instant (inactive unless the spec sets "max_solves").
  const TriggerCap& cap() const { return cap_; }
  /// Whether any of its conditions reads the context's horizon fields.
  bool reads_horizon() const;
  /// Whether any of its conditions reads the centre's horizon fields.
  bool reads_centroid_horizon() const;
  /// Condition names in order: the names decide() can report ({"always"} for that policy).
  std::vector<std::string> condition_names() const;
  /// The resolved spec, for records.
  const nlohmann::json& spec() const { return spec_; }

 private:
  bool always_ = true;
  std::vector<std::shared_ptr<const TriggerCondition>> conditions_;
  TriggerCap cap_;
  nlohmann::json spec_;
};

/// Registry: a factory reads its thresholds from the policy object (e.g. E3 reads "eps_p").
using TriggerFactory = std::shared_ptr<const TriggerCondition> (*)(JsonObjectReader& policy_fields);
/// The known condition names, in registry order.
std::vector<std::string> trigger_condition_names();
/// Builds condition `name`, or throws InputError at `path` (with a suggestion) if unknown.
std::shared_ptr<const TriggerCondition> make_trigger_condition(const std::string& name,
                                                               JsonObjectReader& policy_fields,
                                                               const std::string& path);

/// E3's error at t_c: max over j in N_i of ||p_i - p^_j(t_c) - p_ij^d|| (35), m; 0 without
/// neighbours. Throws std::logic_error when the context's neighbour fields differ in size.
double relative_position_error(const TriggerContext& ctx);
/// E4's error at t_c: ||p^_O(t_c) - p_O^d(t_c)|| (37), m.
double centroid_error(const TriggerContext& ctx);
/// The same errors predicted at horizon node n (t_c + n delta / substeps) under the plans the
/// agent knows: max_j ||p_i^p(t_n) - p^_j(t_n) - p_ij^d(t_n)|| from own_track, neighbor_tracks and
/// offsets_ahead, and ||centroid_ahead[n] - reference_ahead[n]||. Throw std::logic_error when
/// those fields are missing, differ in size or end before node n.
double predicted_relative_position_error(const TriggerContext& ctx, std::size_t node);
double predicted_centroid_error(const TriggerContext& ctx, std::size_t node);

/// For factories: a required threshold that must be finite and > 0 (E3's eps_p, E4's eps_o);
/// the InputError names the field, e.g. "trigger.eps_p: -1 is not positive ...".
double read_positive_threshold(JsonObjectReader& policy_fields, std::string_view key);
/// For the predictive conditions (E3-ahead, E4-ahead): "lookahead_periods", any whole number of
/// periods >= 0 (0: the condition at t_c alone; K or more: the whole horizon). One rule for every
/// scenario: the horizon's K is not known where the trigger is read, and a look-ahead past it is
/// well defined.
std::int64_t read_lookahead_periods(JsonObjectReader& policy_fields);
/// The last node index a look-ahead of `periods` reaches on a horizon of `nodes` nodes (no
/// overflow for any periods >= 0: past the horizon it is the last node).
inline std::size_t lookahead_last_node(std::int64_t periods, int substeps, std::size_t nodes) {
  const auto whole = static_cast<std::uint64_t>(nodes - 1);
  const auto s = static_cast<std::uint64_t>(substeps);
  const auto m = static_cast<std::uint64_t>(periods);
  return m >= whole ? nodes - 1 : static_cast<std::size_t>(std::min(m * s, whole));
}

}  // namespace etdmpc::mpc
