#pragma once
// The real world a scenario may ask for, all off by default: an imperfect network between the
// agents (loss, burst loss, delay, a bandwidth limit, event-triggered transmission), wind on the
// plant, noise on each UAV's measurement of its own state, and agents that fail during the flight.
// These are settings only; mpc/ applies them (mpc/network.hpp, mpc/disturbances.hpp, the closed
// loop's fault schedule). Format and meaning: docs/network.md.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace etdmpc::problems {

/// Gilbert-Elliott burst loss on each directed link: a two-state Markov chain stepped once per
/// update instant; in the good state a message is lost with NetworkModel::loss, in the bad state
/// with `loss_bad`.
struct BurstLoss {
  double enter = 0.0;     ///< P(good -> bad) per instant; 0: no bursts
  double leave = 1.0;     ///< P(bad -> good) per instant
  double loss_bad = 1.0;  ///< loss probability in the bad state
  bool active() const { return enter > 0.0; }
};

enum class Transmit {
  kEveryInstant,  ///< every agent sends what it knows to every neighbour at every instant
  /// An agent sends only when it has news: its own plan changed (a solve or an escape turn), it
  /// holds relayed information newer than it last sent, or `heartbeat_periods` passed since it
  /// last sent its own plan.
  kOnChange,
};
/// On-change transmission: when relayed news goes out.
enum class Relay {
  kImmediate,  ///< at the first instant a UAV holds it (a message of its own if need be)
  kWithOwn,    ///< only with the UAV's own next transmission (a change of its plan or a heartbeat)
};
enum class BandwidthScope { kReceiver, kNetwork };
enum class BandwidthPriority {
  kStaleness,  ///< the message whose sender the receiver knows least recently first
  kIndex,      ///< fixed slots: the lowest sender index first (then the lowest receiver)
};

/// A scripted outage of one directed link: every message sent on it at an update instant in
/// [start_s, end_s) is lost.
struct LinkOutage {
  int from = 0;  ///< sender, index into Scenario::agents
  int to = 0;    ///< receiver, a neighbour of the sender
  double start_s = 0.0;
  double end_s = 0.0;
};

struct NetworkModel {
  double loss = 0.0;  ///< Bernoulli loss probability per message, [0, 1]
  std::vector<LinkOutage> outages;
  BurstLoss burst;               ///< optional Gilbert-Elliott bursts
  int delay_periods = 0;         ///< every message arrives this many periods late
  int delay_jitter_periods = 0;  ///< plus a uniform random 0 .. this many more
  int bandwidth = 0;             ///< at most this many messages delivered per instant; 0: no limit
  BandwidthScope bandwidth_scope = BandwidthScope::kReceiver;
  BandwidthPriority priority = BandwidthPriority::kStaleness;
  Transmit transmit = Transmit::kEveryInstant;
  int heartbeat_periods = 8;  ///< on-change: the longest gap between two sends of one's own plan
  Relay relay = Relay::kImmediate;  ///< on-change: when relayed news is sent
  /// On-change: a new plan is news only when the track the neighbours would predict from what
  /// was last sent departs from the track the UAV will now fly by more than this at some node of
  /// the horizon, m; 0: any new plan is news.
  double change_tolerance = 0.0;
  /// Delay compensation (mpc/delay_compensation.hpp), "auto": on when messages can be late
  /// (delay_periods + delay_jitter_periods > 0). On, the agents fly the slot centroid term and a
  /// consistency term (they keep near the track their neighbours predict of them).
  enum class DelayCompensation { kAuto, kOn, kOff };
  DelayCompensation delay_compensation = DelayCompensation::kAuto;
  /// Commitment (mpc/committed_plan.hpp): a re-solve keeps this many intervals of the held plan
  /// (0: none, the default; measured to hurt here, offered for study).
  int commit_periods = 0;
  /// Whether delay compensation applies to a flight on this network.
  bool compensates_delay() const {
    return delay_compensation == DelayCompensation::kOn ||
           (delay_compensation == DelayCompensation::kAuto &&
            delay_periods + delay_jitter_periods > 0);
  }

  /// Every message arrives, on time, every instant: the paper's exchange (18)-(20).
  bool ideal() const {
    return loss == 0.0 && outages.empty() && !burst.active() && delay_periods == 0 &&
           delay_jitter_periods == 0 && bandwidth == 0 && transmit == Transmit::kEveryInstant;
  }
};

/// Wind acting on the plant only (the controllers do not model it): a constant part plus, on
/// each UAV, an independent Ornstein-Uhlenbeck gust per axis with standard deviation gust_mps and
/// correlation time gust_time_s, sampled at the plant's sub-steps.
struct Wind {
  double speed = 0.0;          ///< m/s, the constant part
  double direction_deg = 0.0;  ///< the direction it blows towards, degrees from +x, anticlockwise
  double gust = 0.0;           ///< m/s, standard deviation of each gust component
  double gust_time = 2.0;      ///< s, correlation time of the gusts
  bool active() const { return speed > 0.0 || gust > 0.0; }
};

/// Gaussian noise on each UAV's measurement of its own state at each update instant (what its
/// controller and its messages use); the plant and the record keep the true state.
struct SensorNoise {
  double position = 0.0;  ///< m, standard deviation of each position component
  double heading = 0.0;   ///< rad
  double speed = 0.0;     ///< m/s
  bool active() const { return position > 0.0 || heading > 0.0 || speed > 0.0; }
};

enum class FaultKind {
  kSilent,  ///< keeps flying its last plan (shifted and held, under the escape turn), sends nothing
  kLost,    ///< leaves the formation: no longer flies, sends or counts in the formation errors
};
std::string to_string(FaultKind kind);

struct Fault {
  int agent = 0;      ///< index into Scenario::agents
  double at_s = 0.0;  ///< from the first update instant at or after this time
  FaultKind kind = FaultKind::kSilent;
};

/// Failure detection and re-forming (docs/network.md, "Failure detection"): each UAV declares a
/// neighbour lost when it has heard nothing from it directly for `after_periods` update periods;
/// declarations spread with the relayed information and are taken back by anything newer heard
/// of the UAV. A UAV that holds a declaration drops the declared UAV from its formation (the
/// topology repaired round it, the centre over the UAVs left) and keeps clear of its last known
/// plan, shifted and held, by `keep_clear_m` plus `uncertainty_mps` times the plan's age.
struct FaultDetection {
  bool enabled = false;
  int after_periods = 0;         ///< K; 0 in a file: derived (default_detect_after_periods)
  double keep_clear_m = 100.0;   ///< m: the least distance kept to a declared UAV's known track
  double uncertainty_mps = 2.0;  ///< m/s: how fast the kept distance grows with the plan's age
};

/// The longest a working neighbour may go unheard on a lossless link, in periods: one period
/// between two sends (every instant) or the heartbeat (on-change), plus the delay jitter.
int longest_quiet_periods(const NetworkModel& network);
/// The default window: longest_quiet_periods times the least m >= 2 with loss^m <= 1e-6 (m sends
/// in a row lost on a link, per link and instant), so that a Bernoulli loss alone declares a
/// working neighbour lost with probability at most 1e-6 per link and instant. Bursts and outages
/// are not covered (they lose messages in runs): set the window by hand for them.
int default_detect_after_periods(const NetworkModel& network);

/// Readers: `value` may be null (absent: the default). `agent_ids` maps a UAV id as written in the
/// file (a fault's "agent", an outage's "from" and "to") to an index; `neighbors` are the
/// topology's N_i as indices. Throw InputError naming the field.
NetworkModel read_network(const nlohmann::json* value, const std::vector<int>& agent_ids,
                          const std::vector<std::vector<int>>& neighbors);
Wind read_wind(const nlohmann::json* value);
SensorNoise read_sensor_noise(const nlohmann::json* value);
std::vector<Fault> read_faults(const nlohmann::json* value, const std::vector<int>& agent_ids);
/// Reads "fault_detection" against the network it listens on (the window must outlast the longest
/// quiet a working neighbour keeps); absent: off.
FaultDetection read_fault_detection(const nlohmann::json* value, const NetworkModel& network);

nlohmann::json to_json(const NetworkModel& network, const std::vector<int>& agent_ids);
nlohmann::json to_json(const Wind& wind);
nlohmann::json to_json(const SensorNoise& noise);
nlohmann::json to_json(const std::vector<Fault>& faults, const std::vector<int>& agent_ids);
nlohmann::json to_json(const FaultDetection& detection);

}  // namespace etdmpc::problems
