#pragma once
// The passage plan: how the formation as a whole gets past the no-fly zones that lie on its
// route, worked out once from what every UAV already has (the reference, the zones, the
// formation's slots and the limits), so that every UAV computes the same plan, bit for bit, with
// no consensus round. It sits between the reference and Problem 2: the plan turns the fixed
// formation into a time-varying one, slot s_i(t) = s_i + d_i(t), and hence p_ij^d(t) = s_i(t) -
// s_j(t); Problem 2's slot, centroid and pairwise terms, E3/E4 and the run summary's errors are
// all measured against it. With no zone ahead every d_i is zero: the plain formation.
//
// Zones are taken in the order the reference passes them (its closest approach to each centre);
// the sides of zones passed together (too close along the route to change lanes between) are
// first decided for all of them at once (zone_cluster.hpp), and each such zone takes those.
// A zone whose d_safe circle, widened by the plan's margin to b = d_safe + margin, the formation's
// swept corridor meets gets a passage, worked out in the zone's frame (the reference's direction
// `along` at its closest approach and the left normal `across`; l_i the slots' along-track
// offsets, a_i - a_c their across-track places relative to the centre):
// - Three ways past: shift everyone left, shift everyone right, or split (slot i left if
//   a_i - a_c >= 1 m, right if it is <= -1 m; the slots in between are on a tie and go left,
//   or, in the second try below, all to the side that leaves fewer slots bound to opposite
//   sides of two zones, then the one whose pushes sum to less, then left). The innermost slot
//   of a side is pushed across by the least that clears b (its lane is tangent to b); every
//   other slot of the side, from the inside out, by what it needs itself and at least the push
//   of the slot inside it less half their across-track gap, so gaps shrink to no less than half
//   their width (the formation shrinks within that bound instead of moving rigidly: a rigid side
//   of a wide formation sweeps its outer slots into the next zone), and slots one behind the
//   other move together. The nearer
//   shift is taken when its largest push is no larger than the split's, else the split; but
//   first the way that leaves fewest slots bound to opposite sides of two zones wins, and slots
//   still so bound go round this zone on the far side if that leaves fewer. Bound to opposite
//   sides means: at the same time with no lane between the two zones, or one narrower, edge to
//   edge, than a UAV's escape turn needs from a lane (escape_lateral_extent + b - R); or one
//   after the other, too soon to cross from one side to the other within the limits.
// - Each slot is held while it is alongside the circle (S + l_i within +-b, S the reference's
//   progress past the centre), under a hard bound (its displacement along `across` at least, or
//   at most, what clears b itself) and the gap rule's soft one. Bounds of zones whose holds
//   overlap in time are met together (holds_of in the .cpp): the displacement nearest zero
//   within all of them, or the hard ones and one side's soft ones, or, where not even the hard
//   ones can be met (no lane between two zones), half way. Two holds of a slot that both move
//   it, too close in time to change lanes between within the limits, become one hold where one
//   push meets every bound of both: along the first zone's direction, or, where both holds
//   push the slot to the same side and no push along one direction does, the push nearest zero
//   in the plane that meets their hard bounds and the soft ones of that side, each across its
//   own zone's direction (on a turn the zones' frames differ; nearest_in_half_planes.hpp), if
//   it lies within sqrt(2) times the largest single push. The passage whose push that starts
//   early (or ends late) then starts (ends) as early (late) for every slot, so that no slot
//   crosses a neighbour.
// - A slot reaches and leaves its push on a half-cosine ramp of length L, the same for every
//   slot of the passage (so gaps hold through it), the shortest a slot can follow within (1 - m)
//   of the limits (m the plan's limit margin) at the reference's speed v: a ramp of height H over
//   L has largest slope s = pi H / (2 L) and largest second derivative k = pi^2 H / (2 L^2), so
//     turn rate  v k <= (1 - m) omega_max          L >= pi sqrt(H v / (2 (1 - m) omega_max)),
//     airspeed   v sqrt(1 + s^2) <= (1 - m) v_max   L >= pi H / (2 sqrt(r^2 - 1)), r = (1 - m) v_max / v,
//     speed change v^2 s k <= (1 - m) a_max         L >= (pi^3 H^2 v^2 / (4 (1 - m) a_max))^(1/3),
//   H the passage's largest push. L is the look-ahead: the formation starts to move aside L
//   before the first slot reaches the circle, derived from v, omega_max, a_max and the zone's
//   size (through H). Where the path turns while slots ramp (an arcs or polyline reference),
//   the push, fixed in the zone's frame, has a part along the path, and the path's own turn
//   adds to the ramp's: the entry and the exit ramp are each sized separately for how far the
//   path has turned from the zone's frame (the sine sigma of that angle) and how fast it turns
//   (omega) over their own windows, with the exact airspeed, turn rate and speed change of a
//   slot whose velocity is v tau + x' e (ramp_length in the .cpp), and, where the offsets turn
//   with the path, for each slot's own speed (faster on the outside of a turn). A hold that
//   moves its slot further than its passage's ramps were sized for, or along another zone's
//   direction (holds joined across passages), lengthens them for every slot of the passage.
//   Between two holds a slot goes back to its plain place when both ramps fit in between, else
//   straight from one lane to the next as fast as the limits allow. The rejoin is the exit
//   ramp: each slot keeps its along-track place, so no slot falls behind (the reference keeps
//   its speed: no speed schedule is built; where it flies too close to v_max to move sideways
//   at all, r <= 1, or turns too fast to leave the ramp any turn rate, the zone gets no
//   passage and a warning).
// Afterwards the plan is sampled every sub-step while it moves slots: a slot left inside a
// d_safe circle, a slot sent between two zones nearer both edges than its escape turn reaches,
// two slots brought within half the least distance between plain slots, and lane changes too
// quick for the limits are reported as warnings (validate and run print them). Where the plan
// has any, it is worked out again zone by zone, and where that has any too, zone by zone with
// the shift weighed against the split by the sum of their pushes instead of the largest (and
// ties sent to either side, as above); a later try is kept only with fewer problems (first no
// slot inside d_safe, then none where the escape turn clears neither of two zones, then no two
// slots too close, then fewer warnings): the largest-push rule sends a formation round a zone
// on one side when a split would move it less in all, which, with a second zone close by, can
// leave no lane. Where a lane change is still too quick after those, the sides are decided
// together once more with each cluster's zones as one block (every slot passes all of them on
// one side), kept only where that removes the shortfall: on a turn the zones' frames differ,
// and a lane between two zones in one frame is not the same lane in the other's.
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>

namespace etdmpc::problems {

struct Scenario;

/// The plan's settings (scenario field "passage_plan").
struct PassagePlanSettings {
  bool enabled = true;
  double margin = 50.0;        ///< m beyond d_safe: lanes keep off the penalty's switch
  double limit_margin = 0.10;  ///< fraction of v_max, omega_max and a_max left to the FHOCP
  /// Whether the sides of zones passed together are decided for all of them at once
  /// ("sides": "together", zone_cluster.hpp) or zone by zone ("zone-by-zone").
  bool sides_together = true;
};

/// One zone's passage: which side each slot takes and how far it is pushed.
struct ZonePassage {
  int zone = 0;                      ///< index into Scenario::zones
  double closest_time = 0.0;         ///< s: when the reference is nearest the centre
  Eigen::Vector2d along{1.0, 0.0};   ///< the reference's direction then
  Eigen::Vector2d across{0.0, 1.0};  ///< its left normal
  Eigen::Vector2d center{0.0, 0.0};  ///< the zone's centre
  double lane_radius = 0.0;          ///< b = d_safe + margin, m
  bool split = false;                ///< false: the whole formation is shifted to one side
  std::vector<int> sides;            ///< per agent: +1 left (+across), -1 right
  double push_left = 0.0;            ///< H of the left side's innermost slot, m (>= 0)
  double push_right = 0.0;           ///< H of the right side's innermost slot, m (>= 0)
  std::vector<double> pushes;        ///< per agent: its full push, m, signed along `across`
  double ramp = 0.0;                 ///< L of the largest push, m: the longer of these two
  double ramp_in = 0.0;              ///< L into the passage, m
  double ramp_out = 0.0;             ///< L out of it, m
  double path_sine = 0.0;            ///< sine of the most the path turns from `along` meanwhile
  double path_turn_rate = 0.0;       ///< the path's fastest turn meanwhile, rad/s
  double speed = 0.0;                ///< v, the reference's speed at closest_time, m/s
  double entry_time = 0.0;           ///< s: when the first slot starts to move for this zone
  double exit_time = 0.0;            ///< s: when the last slot is back (or on its next lane)

  /// The reference's progress S at t, m: its along-track position relative to the centre.
  double progress(const Eigen::Vector2d& reference_position) const {
    return (reference_position - center).dot(along);
  }
};

/// A piece of one slot's displacement: from t0 to t1 it goes from `start` to `end` on a
/// half-cosine (constant when they are equal).
struct DisplacementPiece {
  double t0 = 0.0;
  double t1 = 0.0;
  Eigen::Vector2d start{0.0, 0.0};
  Eigen::Vector2d end{0.0, 0.0};
};

class PassagePlan {
 public:
  /// Works out the plan of `scenario` (its zones, reference, slots, limits and timing).
  PassagePlan(const Scenario& scenario, const PassagePlanSettings& settings);

  const PassagePlanSettings& settings() const { return settings_; }
  /// The passages, in the order the reference passes the zones.
  const std::vector<ZonePassage>& passages() const { return passages_; }
  /// Each slot's displacement as pieces in time order (zero between and outside them).
  const std::vector<DisplacementPiece>& pieces(int agent) const { return pieces_[agent]; }
  /// What the scenario's zones leave the plan unable to do, one sentence each.
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// The least distance of any slot's planned track to any zone's d_safe circle while the plan
  /// moves slots, m (negative inside; +infinity when it moves none), sampled every sub-step.
  double least_planned_clearance() const { return least_planned_clearance_; }
  /// The least distance between two slots as planned, m, sampled every sub-step while the plan
  /// moves any (+infinity when it moves none). Below half the least distance between two plain
  /// slots, a warning says which two and when.
  double least_planned_separation() const { return least_planned_separation_; }

  /// Whether any zone gets a passage (else every displacement is zero).
  bool empty() const { return passages_.empty(); }
  /// d_i(t): where slot i is moved at t (world frame, m).
  Eigen::Vector2d displacement(int agent, double t) const;
  /// Whether any slot is moved at t.
  bool active(double t) const;
  /// The mean of every slot's d_i(t): how far the formation's planned centre is moved (kept for
  /// every sub-step where the plan moves slots, so that asking costs O(1) there).
  Eigen::Vector2d mean_displacement(double t) const;

 private:
  PassagePlanSettings settings_;
  int agents_ = 0;
  std::vector<ZonePassage> passages_;
  std::vector<std::vector<DisplacementPiece>> pieces_;  ///< [agent]
  std::vector<std::pair<double, double>> active_;       ///< where any slot moves, merged
  std::vector<std::string> warnings_;
  double least_planned_clearance_ = 0.0;
  double least_planned_separation_ = 0.0;
  /// The most mean displacements kept (64 MB), and the most distances the plan's checks take.
  static constexpr std::size_t kMeanGridLimit = 4'000'000;
  static constexpr double kCheckWork = 5e7;
  double grid_step_ = 0.0;                  ///< s: one sub-step
  double grid_from_ = 0.0;                  ///< the first kept sub-step's index
  std::vector<Eigen::Vector2d> mean_grid_;  ///< mean displacement at (grid_from_ + k) grid_step_

  bool slots_too_close_ = false;  ///< the plan brings two slots within half the plain distance
  /// The plan sends a slot between two zones where its escape turn clears neither.
  bool slots_unescapable_ = false;
  /// Two zones are too close along the route for some slot to change lanes between them.
  bool lane_changes_short_ = false;

  /// How a zone's shift is weighed against its split (see the header comment).
  enum class ShiftRule { kLargestPush, kTotalPush };
  /// How the sides of zones passed together are decided: zone by zone, for all of them at once
  /// (zone_cluster.hpp), or at once with the cluster's zones as one block (every slot passes
  /// all of them on one side: no slot goes between two of them).
  enum class Sides { kZoneByZone, kTogether, kRoundTheCluster };
  PassagePlan(const Scenario& scenario, const PassagePlanSettings& settings, ShiftRule rule,
              Sides side_choice);
  /// What is wrong with the plan, worst first, for comparing two: a slot left inside a d_safe
  /// circle, a slot sent between two zones where its escape turn clears neither, two slots
  /// brought within half the least plain distance, the number of warnings.
  std::tuple<int, int, int, std::size_t> problems() const;
  Eigen::Vector2d mean_of_slots(double t) const;
};

}  // namespace etdmpc::problems
