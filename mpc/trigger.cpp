// TriggerPolicy: reads a policy spec, builds its conditions through the registry and evaluates
// them at each update instant (Section III.C, (30)-(42)).
#include "mpc/trigger.hpp"

#include <algorithm>
#include <optional>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

const std::vector<std::string> kPolicies{"always", "event"};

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
  return out;
}

TriggerDecision TriggerPolicy::decide(const TriggerContext& ctx) const {
  if (always_) return {true, "always", {"always"}};
  TriggerDecision d;
  // All conditions are evaluated, not only up to the first, so that records show every
  // condition that would have fired; `first` is the one that decided, in policy order.
  for (const auto& c : conditions_) {
    if (c->fires(ctx)) d.fired.push_back(c->name());
  }
  d.solve = !d.fired.empty();
  if (d.solve) d.first = d.fired.front();
  return d;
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
  if (periods < 0 || periods > 10000) {
    throw InputError(join_path(policy_fields.path(), "lookahead_periods"),
                     std::to_string(periods) +
                         " is out of range; expected a whole number of periods in [0, K] "
                         "(0 is the condition at t_c alone; larger than K looks over the whole "
                         "horizon)");
  }
  return periods;
}

}  // namespace etdmpc::mpc
