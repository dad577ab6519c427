// TriggerPolicy: reads a policy spec, builds its conditions through the registry and evaluates
// them at each update instant (Section III.C, (30)-(42)).
#include "mpc/trigger.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

const std::vector<std::string> kPolicies{"always", "event"};
const std::vector<std::string> kCapScopes{"formation", "neighbourhood"};
const std::vector<std::string> kPriorities{"age", "error"};

/// "max_solves" (a whole number >= 1), with "cap_scope" and "priority" (only with it).
TriggerCap read_cap(JsonObjectReader& reader) {
  TriggerCap cap;
  if (!reader.has("max_solves")) {
    for (const char* key : {"cap_scope", "priority"}) {
      if (reader.has(key)) {
        throw InputError(join_path(reader.path(), key),
                         "applies only with \"max_solves\"; set max_solves (the agents that may "
                         "re-solve per instant) or remove it");
      }
    }
    return cap;
  }
  const std::int64_t k = reader.integer("max_solves");
  if (k < 1 || k > 1000000) {
    throw InputError(join_path(reader.path(), "max_solves"),
                     std::to_string(k) +
                         " is out of range; expected the number of agents that may re-solve per "
                         "instant, a whole number >= 1");
  }
  cap.max_solves = static_cast<int>(k);
  const std::string scope = reader.string_or("cap_scope", "formation");
  if (scope == "neighbourhood") {
    cap.scope = TriggerCap::Scope::kNeighbourhood;
  } else if (scope != "formation") {
    throw InputError(join_path(reader.path(), "cap_scope"),
                     unknown_name("cap scope", scope, kCapScopes));
  }
  const std::string priority = reader.string_or("priority", "age");
  if (priority == "error") {
    cap.priority = TriggerCap::Priority::kError;
  } else if (priority != "age") {
    throw InputError(join_path(reader.path(), "priority"),
                     unknown_name("priority", priority, kPriorities));
  }
  return cap;
}

json cap_json(const TriggerCap& cap) {
  if (!cap.active()) return json::object();
  return {{"max_solves", cap.max_solves},
          {"cap_scope", cap.scope == TriggerCap::Scope::kFormation ? "formation" : "neighbourhood"},
          {"priority", cap.priority == TriggerCap::Priority::kError ? "error" : "age"}};
}

/// reader.finish(), with `context` appended to its message (why the field is unknown here).
void finish_with(const JsonObjectReader& reader, const std::string& context) {
  try {
    reader.finish();
  } catch (const InputError& e) {
    throw InputError(e.path(), e.reason() + " " + context);
  }
}

/// "conditions": a non-empty array of strings, none repeated. Names are checked against the
/// registry when built, so the unknown-name message lives in one place.
std::vector<std::string> read_condition_names(JsonObjectReader& reader) {
  const std::string path = join_path(reader.path(), "conditions");
  const json& array = expect_array(reader.value("conditions"), path);
  if (array.empty()) {
    throw InputError(path, "empty; expected at least one condition, e.g. [\"E6\"] (known: " +
                               name_list(trigger_condition_names()) + ")");
  }
  std::vector<std::string> names;
  for (std::size_t k = 0; k < array.size(); ++k) {
    const std::string name = expect_string(array[k], index_path(path, k));
    const auto seen = std::find(names.begin(), names.end(), name);
    if (seen != names.end()) {
      throw InputError(index_path(path, k),
                       "\"" + name + "\" is listed twice (also at " +
                           index_path(path, static_cast<std::size_t>(seen - names.begin())) +
                           "); list each condition once");
    }
    names.push_back(name);
  }
  return names;
}

/// The field name when `e` says a field directly under `path` is absent from `spec` (a factory's
/// required threshold), or nullopt for any other error.
std::optional<std::string> missing_field(const InputError& e, const json& spec,
                                         const std::string& path) {
  const std::string prefix = path.empty() ? "" : path + ".";
  if (e.path().rfind(prefix, 0) != 0) return std::nullopt;
  const std::string key = e.path().substr(prefix.size());
  if (key.empty() || key.find_first_of(".[") != std::string::npos || spec.contains(key)) {
    return std::nullopt;
  }
  return key;
}

}  // namespace

TriggerPolicy TriggerPolicy::from_json(const json& spec, const std::string& path) {
  JsonObjectReader reader(spec, path);
  const std::string policy = reader.string("policy");
  TriggerPolicy out;
  if (policy == "always") {
    // Time-triggered (Algorithm 1): nothing to configure.
    finish_with(reader, "(policy \"always\" takes no other fields)");
    out.always_ = true;
    out.spec_ = {{"policy", "always"}};
    return out;
  }
  if (policy != "event") {
    throw InputError(join_path(path, "policy"), unknown_name("policy", policy, kPolicies));
  }
  out.always_ = false;
  const std::vector<std::string> names = read_condition_names(reader);
  out.cap_ = read_cap(reader);
  // Build every condition before reporting a missing threshold, so that each has claimed its
  // fields: then a misspelt threshold ("eps_oo") is reported as such rather than as missing.
  std::optional<InputError> missing;
  const std::string list_path = join_path(path, "conditions");
  for (std::size_t k = 0; k < names.size(); ++k) {
    try {
      out.conditions_.push_back(make_trigger_condition(names[k], reader, index_path(list_path, k)));
    } catch (const InputError& e) {
      if (!missing_field(e, spec, path)) throw;
      if (!missing) missing = InputError(e.path(), e.reason() + " (" + names[k] + " needs it)");
    }
  }
  if (missing) {
    const std::string key = *missing_field(*missing, spec, path);
    try {
      reader.finish();
    } catch (const InputError& unknown) {
      if (unknown.reason().find("\"" + key + "\"") != std::string::npos) {
        throw InputError(unknown.path(), unknown.reason() + " (" + key + " is required)");
      }
    }
    throw *missing;
  }
  finish_with(reader, "(no listed condition uses it; conditions: " + name_list(names) + ")");
  out.spec_ = {{"policy", "event"}, {"conditions", names}};
  for (const auto& c : out.conditions_) out.spec_.update(c->parameters());
  out.spec_.update(cap_json(out.cap_));
  return out;
}

TriggerDecision TriggerPolicy::decide(const TriggerContext& ctx,
                                      std::span<TriggerMemory> memory) const {
  if (always_) return {true, "always", {"always"}};
  if (memory.size() != conditions_.size()) {
    throw std::logic_error("TriggerPolicy::decide: one memory per condition expected");
  }
  TriggerDecision d;
  // All conditions are evaluated, not only up to the first, so that records show every
  // condition that would have fired and every stateful condition sees every instant; `first` is
  // the one that decided, in policy order.
  for (std::size_t k = 0; k < conditions_.size(); ++k) {
    if (conditions_[k]->fires(ctx, memory[k])) d.fired.push_back(conditions_[k]->name());
  }
  d.solve = !d.fired.empty();
  if (d.solve) d.first = d.fired.front();
  return d;
}

TriggerDecision TriggerPolicy::decide(const TriggerContext& ctx) const {
  std::vector<TriggerMemory> memory = initial_memory();
  return decide(ctx, memory);
}

std::vector<TriggerMemory> TriggerPolicy::initial_memory() const {
  std::vector<TriggerMemory> memory;
  memory.reserve(conditions_.size());
  for (const auto& c : conditions_) memory.push_back(c->initial_memory());
  return memory;
}

bool TriggerPolicy::reads_horizon() const {
  return std::any_of(conditions_.begin(), conditions_.end(),
                     [](const auto& c) { return c->reads_horizon(); });
}

bool TriggerPolicy::reads_centroid_horizon() const {
  return std::any_of(conditions_.begin(), conditions_.end(),
                     [](const auto& c) { return c->reads_centroid_horizon(); });
}

std::vector<std::string> TriggerPolicy::condition_names() const {
  if (always_) return {"always"};
  std::vector<std::string> names;
  for (const auto& c : conditions_) names.push_back(c->name());
  return names;
}

double relative_position_error(const TriggerContext& ctx) {
  if (ctx.neighbor_positions.size() != ctx.neighbor_offsets.size()) {
    throw std::logic_error("neighbor_positions and neighbor_offsets differ in size");
  }
  const Eigen::Vector2d p(ctx.state.px, ctx.state.py);
  double largest = 0.0;
  for (std::size_t k = 0; k < ctx.neighbor_positions.size(); ++k) {
    const Eigen::Vector2d e = p - ctx.neighbor_positions[k] - ctx.neighbor_offsets[k];
    largest = std::max(largest, std::hypot(e.x(), e.y()));
  }
  return largest;
}

double centroid_error(const TriggerContext& ctx) {
  const Eigen::Vector2d e = ctx.estimated_centroid - ctx.reference;
  return std::hypot(e.x(), e.y());
}

double predicted_relative_position_error(const TriggerContext& ctx, std::size_t node) {
  if (ctx.neighbor_tracks.size() != ctx.offsets_ahead.size()) {
    throw std::logic_error("neighbor_tracks and offsets_ahead differ in size");
  }
  if (ctx.own_track.size() <= node) throw std::logic_error("own_track ends before the node");
  double largest = 0.0;
  for (std::size_t k = 0; k < ctx.neighbor_tracks.size(); ++k) {
    if (ctx.neighbor_tracks[k].size() <= node || ctx.offsets_ahead[k].size() <= node) {
      throw std::logic_error("a neighbour's track or offsets end before the node");
    }
    const Eigen::Vector2d e =
        ctx.own_track[node] - ctx.neighbor_tracks[k][node] - ctx.offsets_ahead[k][node];
    largest = std::max(largest, std::hypot(e.x(), e.y()));
  }
  return largest;
}

double predicted_centroid_error(const TriggerContext& ctx, std::size_t node) {
  if (ctx.centroid_ahead.size() <= node || ctx.reference_ahead.size() <= node) {
    throw std::logic_error("centroid_ahead or reference_ahead missing or end before the node");
  }
  const Eigen::Vector2d e = ctx.centroid_ahead[node] - ctx.reference_ahead[node];
  return std::hypot(e.x(), e.y());
}

double read_positive_threshold(JsonObjectReader& policy_fields, std::string_view key) {
  const double x = policy_fields.number(key);
  if (!(x > 0.0)) {
    throw InputError(join_path(policy_fields.path(), key),
                     json(x).dump() + " is not positive; expected a threshold > 0");
  }
  return x;
}

std::int64_t read_lookahead_periods(JsonObjectReader& policy_fields) {
  const std::int64_t periods = policy_fields.integer("lookahead_periods");
  if (periods < 0) {
    throw InputError(join_path(policy_fields.path(), "lookahead_periods"),
                     std::to_string(periods) +
                         " is negative; expected a whole number of periods >= 0 (0 is the "
                         "condition at t_c alone; K or more looks over the whole horizon)");
  }
  return periods;
}

}  // namespace etdmpc::mpc
