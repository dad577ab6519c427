#pragma once
// The passage plan: how the formation as a whole gets past the no-fly zones that lie on its
// route, worked out once from what every UAV already has (the reference, the zones, the
// formation's slots and the limits), so that every UAV computes the same plan, bit for bit, with
// no consensus round. It sits between the reference and Problem 2: the plan turns the fixed
// formation into a time-varying one, slot s_i(t) = s_i + d_i(t), and hence p_ij^d(t) = s_i(t) -
// s_j(t); Problem 2's slot, centroid and pairwise terms, E3/E4 and the run summary's errors are
// all measured against it. With no zone ahead every d_i is zero: the plain formation.
//
// Zones are taken in the order the reference passes them (its closest approach to each centre).
// For each zone whose d_safe circle, widened by the plan's margin to b = d_safe + margin, the
// formation's swept corridor meets, in the zone's frame (the reference's direction `along` at its
// closest approach, and the left normal `across`), with l_i the slots' along-track offsets and
// a_i - a_c their across-track places relative to the centre as the earlier passages leave them
// (their side decided at the closest approach, their push by their worst place over the hold):
// - split: slot i goes left if a_i - a_c >= 0 (ties, within 1 m, go left), right otherwise, and
//   the innermost slot of each side is pushed across by the least that clears it:
//   H_left = b - min_{left} (a_i - a_c), H_right = b - min_{right} (a_c - a_i) (0 for a side
//   already clear), so its lane is tangent to b;
// - shift: the whole formation goes to one side, the innermost slot pushed by
//   H = b - min_i (a_i - a_c) (left) or b - min_i (a_c - a_i) (right), the smaller; chosen when it
//   moves no slot further than the split would (H <= max(H_left, H_right)), so that a zone
//   clipping the edge of the formation moves the formation aside instead of splitting it;
// - every other slot of a side, taken from the inside out, is pushed by what it needs to clear b
//   itself, and at least by the push of the slot inside it less half their across-track gap: gaps
//   across the track shrink to no less than half their width (the formation shrinks, within that
//   bound, instead of moving rigidly: a rigid side of a wide formation would sweep its outer slots
//   into the next zone), and slots one behind the other (no gap) move together;
// - the push is held while any slot is alongside the circle (reference progress S, the
//   reference's along-track position relative to the centre, in [-b - max l_i, b - min l_i])
//   and reached and left on half-cosine ramps of length L before and after: the rejoin is the
//   exit ramp, and since each slot keeps its along-track place no slot falls behind (the speed
//   schedule of the reference is 1: the lanes are flown at the reference's speed, see below);
// - L is the shortest ramp that a slot can follow within (1 - m) of the limits (m the plan's
//   limit margin) at the reference's speed v: a ramp of height H over L has largest slope
//   s = pi H / (2 L) and largest second derivative k = pi^2 H / (2 L^2), so
//     turn rate  v k <= (1 - m) omega_max          L >= pi sqrt(H v / (2 (1 - m) omega_max)),
//     airspeed   v sqrt(1 + s^2) <= (1 - m) v_max   L >= pi H / (2 sqrt(r^2 - 1)), r = (1 - m) v_max / v,
//     speed change v^2 s k <= (1 - m) a_max         L >= (pi^3 H^2 v^2 / (4 (1 - m) a_max))^(1/3);
//   L is also the look-ahead: the formation starts to move aside L before the first slot
//   reaches the circle, derived from v, omega_max, a_max and the zone's size (through H).
// Passages compose by adding their pushes. Afterwards every slot's planned track is sampled
// against every zone; a track that still enters a d_safe circle (zones that leave no lane between
// them) is reported as a warning, and where the reference leaves no airspeed to move sideways
// (r <= 1) the zone gets no passage and a warning: slowing the reference there (a speed schedule)
// is not built.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace etdmpc::problems {

struct Scenario;

/// The plan's two settings (scenario field "passage_plan").
struct PassagePlanSettings {
  bool enabled = true;
  double margin = 50.0;        ///< m beyond d_safe: lanes keep off the penalty's switch
  double limit_margin = 0.10;  ///< fraction of v_max, omega_max and a_max left to the FHOCP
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
  double ramp = 0.0;                 ///< L of the largest push, m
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

  Eigen::Vector2d mean_of_slots(double t) const;
};

}  // namespace etdmpc::problems
