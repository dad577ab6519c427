#include "problems/imperfections.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::problems {

using nlohmann::json;

namespace {

template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... args) {
  std::ostringstream out;
  out.precision(15);
  (out << ... << args);
  throw InputError(path, out.str());
}

double probability(JsonObjectReader& r, std::string_view key, double fallback) {
  if (!r.has(key)) return fallback;
  const double p = r.number(key);
  if (p < 0.0 || p > 1.0) fail(join_path(r.path(), key), p, " is outside [0, 1] (a probability)");
  return p;
}

double non_negative(JsonObjectReader& r, std::string_view key, double fallback,
                    std::string_view unit) {
  if (!r.has(key)) return fallback;
  const double x = r.number(key);
  if (x < 0.0) fail(join_path(r.path(), key), x, " is negative; expected >= 0 ", unit);
  return x;
}

// A whole number of update periods in [lowest, 10000] (longer than any flight's instants).
int periods(JsonObjectReader& r, std::string_view key, int fallback, int lowest) {
  if (!r.has(key)) return fallback;
  const std::int64_t k = r.integer(key);
  if (k < lowest || k > 10000) {
    fail(join_path(r.path(), key), k, " is outside [", lowest, ", 10000] (whole update periods)");
  }
  return static_cast<int>(k);
}

template <typename Enum>
Enum named(JsonObjectReader& r, std::string_view key, std::string_view what,
           const std::vector<std::pair<std::string, Enum>>& names, Enum fallback) {
  if (!r.has(key)) return fallback;
  const std::string name = r.string(key);
  std::vector<std::string> known;
  for (const auto& [n, e] : names) {
    if (n == name) return e;
    known.push_back(n);
  }
  fail(join_path(r.path(), key), unknown_name(what, name, known));
}

const std::vector<std::pair<std::string, Transmit>> kTransmitNames = {
    {"every-instant", Transmit::kEveryInstant}, {"on-change", Transmit::kOnChange}};
const std::vector<std::pair<std::string, Relay>> kRelayNames = {{"immediate", Relay::kImmediate},
                                                                {"with-own", Relay::kWithOwn}};
const std::vector<std::pair<std::string, NetworkModel::DelayCompensation>> kCompensationNames = {
    {"auto", NetworkModel::DelayCompensation::kAuto},
    {"on", NetworkModel::DelayCompensation::kOn},
    {"off", NetworkModel::DelayCompensation::kOff}};
const std::vector<std::pair<std::string, BandwidthScope>> kScopeNames = {
    {"receiver", BandwidthScope::kReceiver}, {"network", BandwidthScope::kNetwork}};
const std::vector<std::pair<std::string, BandwidthPriority>> kPriorityNames = {
    {"staleness", BandwidthPriority::kStaleness}, {"index", BandwidthPriority::kIndex}};
const std::vector<std::pair<std::string, FaultKind>> kFaultNames = {{"silent", FaultKind::kSilent},
                                                                    {"lost", FaultKind::kLost}};

template <typename Enum>
std::string name_of(const std::vector<std::pair<std::string, Enum>>& names, Enum e) {
  for (const auto& [n, v] : names) {
    if (v == e) return n;
  }
  return names.front().first;
}

// The index of the UAV whose id is at `key`, or an InputError naming the field.
int agent_index(JsonObjectReader& r, std::string_view key, const std::vector<int>& agent_ids) {
  const std::int64_t id = r.integer(key);
  for (std::size_t i = 0; i < agent_ids.size(); ++i) {
    if (agent_ids[i] == id) return static_cast<int>(i);
  }
  fail(join_path(r.path(), key), id, " is not the id of any UAV in agents");
}

std::vector<LinkOutage> read_outages(const json& value, const std::vector<int>& agent_ids,
                                     const std::vector<std::vector<int>>& neighbors) {
  std::vector<LinkOutage> outages;
  const json& array = expect_array(value, "network.outages");
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string path = index_path("network.outages", k);
    auto r = open_object(array[k], path, {"from", "to", "start_s", "end_s"});
    LinkOutage o;
    o.from = agent_index(r, "from", agent_ids);
    o.to = agent_index(r, "to", agent_ids);
    const auto& n = neighbors[o.from];
    if (std::find(n.begin(), n.end(), o.to) == n.end()) {
      fail(path + ".to", "UAV ", agent_ids[o.to], " is not a neighbour of UAV ", agent_ids[o.from],
           "; an outage cuts one link of the topology");
    }
    o.start_s = r.number("start_s");
    o.end_s = r.number("end_s");
    if (o.start_s < 0.0) fail(path + ".start_s", o.start_s, " is negative; expected >= 0 s");
    if (!(o.end_s > o.start_s)) {
      fail(path + ".end_s", o.end_s, " is not after start_s = ", o.start_s);
    }
    outages.push_back(o);
  }
  return outages;
}

}  // namespace

std::string to_string(FaultKind kind) { return name_of(kFaultNames, kind); }

NetworkModel read_network(const json* value, const std::vector<int>& agent_ids,
                          const std::vector<std::vector<int>>& neighbors) {
  NetworkModel n;
  if (value == nullptr) return n;
  auto r = open_object(*value, "network",
                       {"loss", "outages", "burst", "delay_periods", "delay_jitter_periods",
                        "bandwidth", "bandwidth_scope", "priority", "transmit", "heartbeat_periods",
                        "relay", "change_tolerance_m", "delay_compensation",
                        "commit_periods"});
  n.loss = probability(r, "loss", 0.0);
  if (const json* outages = r.optional("outages")) {
    n.outages = read_outages(*outages, agent_ids, neighbors);
  }
  if (const json* burst = r.optional("burst")) {
    auto b = open_object(*burst, "network.burst", {"enter", "leave", "loss_bad"});
    n.burst.enter = probability(b, "enter", 0.0);
    n.burst.leave = probability(b, "leave", 1.0);
    n.burst.loss_bad = probability(b, "loss_bad", 1.0);
    if (n.burst.active() && n.burst.leave == 0.0) {
      fail("network.burst.leave",
           "0 with enter > 0 makes every link lose everything for good; "
           "expected a probability in (0, 1]");
    }
  }
  n.delay_periods = periods(r, "delay_periods", 0, 0);
  n.delay_jitter_periods = periods(r, "delay_jitter_periods", 0, 0);
  n.bandwidth = periods(r, "bandwidth", 0, 0);
  n.bandwidth_scope =
      named(r, "bandwidth_scope", "bandwidth scope", kScopeNames, n.bandwidth_scope);
  n.priority = named(r, "priority", "bandwidth priority", kPriorityNames, n.priority);
  n.transmit = named(r, "transmit", "transmission policy", kTransmitNames, n.transmit);
  n.heartbeat_periods = periods(r, "heartbeat_periods", n.heartbeat_periods, 1);
  n.relay = named(r, "relay", "relay policy", kRelayNames, n.relay);
  n.change_tolerance = non_negative(r, "change_tolerance_m", 0.0, "m");
  n.delay_compensation = named(r, "delay_compensation", "delay compensation",
                               kCompensationNames, n.delay_compensation);
  n.commit_periods = periods(r, "commit_periods", 0, 0);
  return n;
}

Wind read_wind(const json* value) {
  Wind w;
  if (value == nullptr) return w;
  auto r = open_object(*value, "wind", {"speed_mps", "direction_deg", "gust_mps", "gust_time_s"});
  w.speed = non_negative(r, "speed_mps", 0.0, "m/s");
  w.direction_deg = r.number_or("direction_deg", 0.0);
  w.gust = non_negative(r, "gust_mps", 0.0, "m/s");
  if (r.has("gust_time_s")) {
    w.gust_time = r.number("gust_time_s");
    if (!(w.gust_time > 0.0)) fail("wind.gust_time_s", w.gust_time, " must be > 0 s");
  }
  return w;
}

SensorNoise read_sensor_noise(const json* value) {
  SensorNoise s;
  if (value == nullptr) return s;
  auto r = open_object(*value, "sensor_noise", {"position_m", "heading_rad", "speed_mps"});
  s.position = non_negative(r, "position_m", 0.0, "m");
  s.heading = non_negative(r, "heading_rad", 0.0, "rad");
  s.speed = non_negative(r, "speed_mps", 0.0, "m/s");
  return s;
}

std::vector<Fault> read_faults(const json* value, const std::vector<int>& agent_ids) {
  std::vector<Fault> faults;
  if (value == nullptr) return faults;
  const json& array = expect_array(*value, "faults");
  std::set<int> seen;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string path = index_path("faults", k);
    auto r = open_object(array[k], path, {"agent", "at_s", "kind"});
    Fault f;
    f.agent = agent_index(r, "agent", agent_ids);
    if (!seen.insert(f.agent).second) {
      fail(path + ".agent", "UAV ", agent_ids[f.agent],
           " already has a fault; expected at most one per UAV");
    }
    f.at_s = r.number("at_s");
    if (f.at_s < 0.0) fail(path + ".at_s", f.at_s, " is negative; expected a time >= 0 s");
    r.string("kind");  // required: a missing kind is named as missing
    f.kind = named(r, "kind", "fault kind", kFaultNames, FaultKind::kSilent);
    faults.push_back(f);
  }
  return faults;
}

json to_json(const NetworkModel& n, const std::vector<int>& agent_ids) {
  json outages = json::array();
  for (const LinkOutage& o : n.outages) {
    outages.push_back({{"from", agent_ids[o.from]},
                       {"to", agent_ids[o.to]},
                       {"start_s", o.start_s},
                       {"end_s", o.end_s}});
  }
  json out = {{"loss", n.loss},
          {"outages", outages},
          {"burst",
           {{"enter", n.burst.enter}, {"leave", n.burst.leave}, {"loss_bad", n.burst.loss_bad}}},
          {"delay_periods", n.delay_periods},
          {"delay_jitter_periods", n.delay_jitter_periods},
          {"bandwidth", n.bandwidth},
          {"bandwidth_scope", name_of(kScopeNames, n.bandwidth_scope)},
          {"priority", name_of(kPriorityNames, n.priority)},
          {"transmit", name_of(kTransmitNames, n.transmit)},
          {"heartbeat_periods", n.heartbeat_periods},
          {"relay", name_of(kRelayNames, n.relay)},
          {"change_tolerance_m", n.change_tolerance}};
  // Written only when not the default, so that the records of flights without them stay as
  // they were.
  if (n.delay_compensation != NetworkModel::DelayCompensation::kAuto) {
    out["delay_compensation"] = name_of(kCompensationNames, n.delay_compensation);
  }
  if (n.commit_periods != 0) out["commit_periods"] = n.commit_periods;
  return out;
}

json to_json(const Wind& w) {
  return {{"speed_mps", w.speed},
          {"direction_deg", w.direction_deg},
          {"gust_mps", w.gust},
          {"gust_time_s", w.gust_time}};
}

int longest_quiet_periods(const NetworkModel& network) {
  const int between_sends = network.transmit == Transmit::kOnChange ? network.heartbeat_periods : 1;
  return between_sends + network.delay_jitter_periods;
}

int default_detect_after_periods(const NetworkModel& network) {
  int misses = 2;
  if (network.loss > 0.0) {
    const double needed = std::ceil(std::log(1e-6) / std::log(network.loss) - 1e-9);
    misses = std::max(misses, static_cast<int>(std::min(needed, 1000.0)));
  }
  return std::min(10000, longest_quiet_periods(network) * misses);
}

FaultDetection read_fault_detection(const json* value, const NetworkModel& network) {
  FaultDetection d;
  if (value == nullptr) return d;
  auto r = open_object(*value, "fault_detection",
                       {"enabled", "after_periods", "keep_clear_m", "uncertainty_mps"});
  d.enabled = r.boolean_or("enabled", true);
  const int quiet = longest_quiet_periods(network);
  d.after_periods = periods(r, "after_periods", default_detect_after_periods(network), 1);
  if (d.after_periods < quiet) {
    fail("fault_detection.after_periods", d.after_periods,
         " is shorter than the longest a working neighbour may stay quiet (", quiet,
         " periods: the heartbeat under on-change, plus the delay jitter); expected >= ", quiet);
  }
  d.keep_clear_m = non_negative(r, "keep_clear_m", d.keep_clear_m, "m");
  d.uncertainty_mps = non_negative(r, "uncertainty_mps", d.uncertainty_mps, "m/s");
  return d;
}

json to_json(const FaultDetection& d) {
  return {{"enabled", d.enabled},
          {"after_periods", d.after_periods},
          {"keep_clear_m", d.keep_clear_m},
          {"uncertainty_mps", d.uncertainty_mps}};
}

json to_json(const SensorNoise& s) {
  return {{"position_m", s.position}, {"heading_rad", s.heading}, {"speed_mps", s.speed}};
}

json to_json(const std::vector<Fault>& faults, const std::vector<int>& agent_ids) {
  json out = json::array();
  for (const Fault& f : faults) {
    out.push_back({{"agent", agent_ids[f.agent]}, {"at_s", f.at_s}, {"kind", to_string(f.kind)}});
  }
  return out;
}

}  // namespace etdmpc::problems
