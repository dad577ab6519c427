#pragma once
// A formation scenario: the agents and their initial states (Table 1), the communication
// topology, the desired relative positions p_ij^d, the reference trajectory p_O^d(t), the no-fly
// zones, the weights of the costs, the limits, the timing, and the solver and seed.
// Read from JSON (format: docs/scenario-format.md) with every field checked; a bad file throws
// InputError naming the JSON path of the bad field.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "problems/imperfections.hpp"
#include "problems/passage_plan.hpp"
#include "problems/reference_trajectory.hpp"
#include "problems/unicycle.hpp"

namespace etdmpc::problems {

struct AgentSpec {
  int id = 0;                            ///< as written in the file (Table 1's UAV number)
  UnicycleState<double> initial_state;   ///< z_i(t_0)
  std::vector<int> neighbors;            ///< N_i, as indices into Scenario::agents
  std::vector<Eigen::Vector2d> offsets;  ///< p_ij^d (desired p_i - p_j), one per neighbour
};

/// A desired relative position p_ij^d = desired p_i - p_j between two agents (indices into
/// Scenario::agents), as the file gives it but oriented i < j.
struct DesiredOffset {
  int i = 0;
  int j = 0;
  Eigen::Vector2d p_ij{0.0, 0.0};  ///< m
};

/// A circular no-fly zone, Section III.B: the penalty (28)-(29) acts inside d_safe of the centre.
struct NoFlyZone {
  Eigen::Vector2d center{0.0, 0.0};  ///< m
  double radius = 0.0;               ///< R, m
  double d_safe = 0.0;               ///< safe distance from the centre, m (>= R)
};

/// Keeping UAVs apart inside Problem 2 (problems/separation_barrier.hpp), on demand: another
/// UAV j enters agent i's problem only when the plans both hold (i's own, and what i knows of
/// j's) bring them within min + buffer over the horizon (after Luis & Schoellig's on-demand
/// collision avoidance). Then the distance h = ||p_i - p^_j|| - min must satisfy the same
/// discrete-time barrier condition as the zones', h_n >= (1 - gamma_s) h_{n-1}, as an exact
/// penalty (weight per metre of violation at a node).
struct SeparationBarrier {
  bool enabled = false;
  double min = 100.0;     ///< m: the least separation the controller keeps
  double buffer = 300.0;  ///< m beyond min at which a predicted conflict brings j in
  double gamma = 0.2;     ///< the distance may shrink by at most this fraction per update period
  double weight = 1.0e5;  ///< exact-penalty weight per metre of violation at a node
};

/// How the local and central FHOCPs keep UAVs out of the zones.
enum class ZoneModel {
  kPaperPenalty,         ///< the penalty (28)-(29) in the cost (discontinuous where D switches)
  kClearanceConstraint,  ///< ||p - centre|| >= R + margin at every prediction sub-step, c(x) <= 0
};
/// "paper-penalty" / "clearance-constraint".
std::string to_string(ZoneModel model);

/// The zone barrier of Problem 2 (problems/zone_barrier.hpp): a discrete-time control-barrier
/// condition h_{n+1} >= (1 - gamma) h_n on each zone's turn clearance h, so that the FHOCP itself
/// keeps a turn away from every zone open and the escape turn is left as the last resort. An
/// exact penalty (weight per metre of violation) with the paper's penalty model, constraints
/// with the clearance-constraint model.
struct ZoneBarrier {
  bool enabled = false;
  double gamma = 0.2;      ///< the clearance may shrink by at most this fraction per update period
  double weight = 1.0e5;   ///< exact-penalty weight per metre of violation at a node
  double margin = 0.0;     ///< m beyond R that the turn clearance keeps
};

/// Weights of the running cost (21)/(16), the penalty (28) and our terms (docs/design.md).
struct FormationWeights {
  double alpha = 1.0;  ///< relative-position term
  double beta = 1.0;   ///< formation-centre (centroid) term
  double mu = 0.0;     ///< no-fly-zone penalty (28)
  double gamma = 0.0;  ///< control effort: gamma * integral ((a/a_max)^2 + (omega/omega_max)^2)
  /// Consistency: consistency * integral ||p_i - p^_i||^2, the new plan's deviation from the
  /// held plan (what the others assume of agent i); damps agents that all re-plan at once.
  double consistency = 0.0;
  /// Control rate: control_rate * delta * sum_k ((a_k - a_{k-1})/a_max)^2 + ((omega_k -
  /// omega_{k-1})/omega_max)^2, u_{-1} the control applied over the last period.
  double control_rate = 0.0;
};

/// How Problem 2 weighs the formation centre (the second term of (21)).
enum class CentroidTerm {
  /// (21) to the letter: beta ||(p_i + sum_{j != i} p^_j)/N - p_O^d||^2. Each agent's pull on the
  /// centre falls like 1/N^2 in its own variables, and an agent that re-solves corrects the whole
  /// centre error as if the others held still (all re-solving at once overshoot N-fold).
  kPaper,
  /// beta ||p_i - (p_O^d + s_i)||^2: each agent tracks its own slot s_i of the formation about the
  /// reference (the centre follows as the mean of the slots); needs no relayed information.
  kSlot,
  /// beta ||p_i - p^_i + e^||^2 with e^ = (p^_i + sum_{j != i} p^_j)/N - p_O^d: each agent
  /// answers for its own share of the estimated centre error, moving by e^ itself, so that all
  /// agents re-solving at once move the centre by e^, not N e^.
  kOwnShare,
};
/// "paper" / "slot" / "own-share".
std::string to_string(CentroidTerm term);
/// The accepted names, in documentation order.
std::vector<std::string> centroid_term_names();

/// How the local FHOCP treats targets that lie inside a zone's d_safe circle (zone_detour.hpp).
enum class ZoneDetour {
  kNone,     ///< targets as the cost defines them (the paper)
  kLateral,  ///< targets moved across the path out of the d_safe circles (above)
};
/// "none" / "lateral".
std::string to_string(ZoneDetour detour);

/// The frame the desired offsets p_ij^d (and so the slots) are given in.
enum class OffsetsFrame {
  kWorld,  ///< fixed axes: the formation keeps its orientation when the reference turns
  /// the offsets as given hold at t = 0 and turn with the reference's heading: at t they are
  /// rotated by heading(t) - heading(0), so the formation turns with its path
  kPath,
};
/// "world" / "path".
std::string to_string(OffsetsFrame frame);

/// v rotated by the angle whose (cos, sin) is `rotation`.
inline Eigen::Vector2d rotated(const Eigen::Vector2d& rotation, const Eigen::Vector2d& v) {
  return {rotation.x() * v.x() - rotation.y() * v.y(), rotation.y() * v.x() + rotation.x() * v.y()};
}

/// The largest counts a scenario's timing may imply (read_timing refuses more): K intervals of a
/// plan, quadrature nodes of one prediction, and update instants of a flight.
inline constexpr int kMaxIntervals = 10000;
inline constexpr int kMaxNodes = 1000000;
inline constexpr int kMaxInstants = 10000000;

struct Timing {
  double prediction_horizon = 4.0;  ///< Tp, s
  double update_period = 0.5;       ///< delta, s (controls are piecewise constant on it)
  double duration = 108.0;          ///< flight time, s
  int quadrature_substeps = 5;      ///< sub-steps per delta for the cost integral and penalty

  /// K = Tp / delta (validated to be a whole number).
  int intervals() const;
  /// Sub-step length delta / substeps.
  double substep() const { return update_period / quadrature_substeps; }
  /// Update instants t_c = 0, delta, ... strictly before the duration.
  int instants() const;
};

/// Zone safety on the plant (docs/design.md, "Zone safety").
struct Safety {
  /// Before each period, the closed loop checks that the UAV, after flying its planned control,
  /// can still escape every zone (problems/zone_escape.hpp), and flies the escape turn instead
  /// when it could not. Off: the zones are kept out by the FHOCP alone (the paper's scheme).
  bool escape_turn = true;
  double margin = 0.0;  ///< m: the clearance the escape must keep from every zone's edge
  /// With the escape turn off: zones whose d_safe is too small for the FHOCP alone to turn a
  /// UAV away in time (mpc/avoidance.hpp, unsafe_zone_settings) are refused ("unsafe_zones":
  /// "refuse", the default) or only warned about ("warn").
  bool warn_unsafe_zones = false;
};

/// How runs of the scenario are judged (the summary of its run record).
struct Metrics {
  /// The steady window, from here to the end of the flight, s: the summary's steady errors are
  /// the largest inside it (40 s for the paper's examples: Section IV sees the formation settle
  /// by then).
  double steady_after = 40.0;
  /// The formation is settled once its centroid and pairwise errors stay below these, m.
  double centroid_threshold = 30.0;
  double pairwise_threshold = 30.0;
};

struct Scenario {
  std::string name;
  std::string description;
  std::vector<AgentSpec> agents;  ///< in file order
  /// Formation slots s_i with p_ij^d = s_i - s_j for every given offset, centred on zero
  /// (derived; exists because offsets are checked to be consistent around every cycle).
  std::vector<Eigen::Vector2d> slots;
  /// Offsets between agents that are not neighbours (e.g. the paper's p_13): they only take part
  /// in the cycle check and the slots; the neighbours' offsets are in AgentSpec::offsets.
  std::vector<DesiredOffset> non_edge_offsets;
  ReferenceTrajectory reference;
  std::vector<NoFlyZone> zones;
  ZoneModel zone_model = ZoneModel::kPaperPenalty;
  double zone_margin = 0.0;  ///< m, beyond R, for ZoneModel::kClearanceConstraint
  ZoneBarrier zone_barrier;
  SeparationBarrier separation;
  CentroidTerm centroid_term = CentroidTerm::kPaper;
  OffsetsFrame offsets_frame = OffsetsFrame::kWorld;
  ZoneDetour zone_detour = ZoneDetour::kNone;
  /// How the formation plans its way past zones on its route (problems/passage_plan.hpp).
  PassagePlanSettings passage;
  /// The plan itself, worked out by plan_passages() (scenario_from_json calls it); null: none.
  /// Code that changes the zones, reference, slots, limits or timing of a read scenario calls
  /// plan_passages() again.
  std::shared_ptr<const PassagePlan> passage_plan;
  /// The centralized baseline's solver budget: N times the spec's (its Problem 1 has N times
  /// the variables of one local problem; "centralized_budget": "scaled", the default) or the
  /// spec's as given ("same").
  bool scale_centralized_budget = true;
  FormationWeights weights;
  UnicycleLimits limits;
  Timing timing;
  Safety safety;
  Metrics metrics;
  /// The world beyond the paper's model, all off by default (problems/imperfections.hpp).
  NetworkModel network;
  Wind wind;
  SensorNoise sensor_noise;
  std::vector<Fault> faults;
  FaultDetection fault_detection;  ///< off by default: nobody notices a silent or lost UAV
  nlohmann::json solver;  ///< solver spec (validated by solvers::make_solver)
  std::uint64_t seed = 1;
  std::string controller;   ///< the controller's name (validated by mpc/; default "event")
  nlohmann::json trigger;   ///< trigger policy spec (validated by mpc/)
  nlohmann::json variants;  ///< named variants: [{"name", "description", "set": {...}}]

  int num_agents() const { return static_cast<int>(agents.size()); }
  /// The agents' ids, in file order.
  std::vector<int> agent_ids() const;
  /// Index of the agent with this id, or -1.
  int index_of(int id) const;
  /// Undirected edges (i, j), i < j, as indices: the set A of (16).
  std::vector<std::pair<int, int>> edges() const;
  /// Whether the desired offsets turn with the reference (OffsetsFrame::kPath).
  bool offsets_turn() const { return offsets_frame == OffsetsFrame::kPath; }
  /// (cos, sin) of the angle the desired offsets are rotated by at t: heading(t) - heading(0)
  /// in the path frame, 0 (exactly (1, 0)) in the world frame.
  Eigen::Vector2d offset_rotation(double t) const;
  /// p_ij^d at t: the offset as given, rotated by offset_rotation(t) in the path frame.
  Eigen::Vector2d offset_at(const Eigen::Vector2d& offset, double t) const {
    return offsets_turn() ? rotated(offset_rotation(t), offset) : offset;
  }

  /// Works out passage_plan from the current fields (none when passage.enabled is false or
  /// there are no zones).
  void plan_passages();
  /// Whether the passage plan moves any slot during the flight.
  bool plans_passages() const { return passage_plan != nullptr && !passage_plan->empty(); }
  /// The formation's planned centre at t: p_O^d(t) moved by the slots' mean displacement
  /// (exactly p_O^d(t) without a passage plan).
  Eigen::Vector2d formation_center(double t) const;
  /// d_i(t) less the slots' mean displacement: where the plan moves slot i relative to the
  /// planned centre at t (zero without a passage plan).
  Eigen::Vector2d slot_shift(int agent, double t) const;
  /// The desired p_ij^d at t, j = agents[i].neighbors[k]: the offset in its frame at t, plus
  /// d_i(t) - d_j(t) under the passage plan.
  Eigen::Vector2d planned_offset(int agent, std::size_t neighbor, double t) const;
  /// The same for any pair, from the slots: s_i(t) - s_j(t).
  Eigen::Vector2d planned_slot_difference(int i, int j, double t) const;
};

/// Reads and validates a scenario (and each of its variants).
/// Throws InputError with the JSON path of the first problem found.
Scenario scenario_from_json(const nlohmann::json& document);
Scenario read_scenario_file(const std::string& file_name);

/// The fully resolved scenario (every default filled in) as JSON in the same format: reading it
/// back gives the same Scenario.
nlohmann::json to_json(const Scenario& scenario);

/// The scenario with the named variant applied (its "set" overrides and its "controller"). The
/// result is named "<scenario name>/<variant name>" and has no variants of its own. Throws
/// InputError at "variants" for an unknown name, suggesting the nearest.
Scenario scenario_variant(const Scenario& scenario, const std::string& variant_name);

// Overrides of a scenario document before it is read ("weights.gamma=0", a variant's "set"):
// common/json_path.hpp.

}  // namespace etdmpc::problems
