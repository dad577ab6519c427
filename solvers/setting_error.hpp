#pragma once
// What a settings check reports: the bad field, named relative to the solver spec (e.g.
// "budget.evaluations" or "particles"), and what is expected. Every backend's validation_error()
// prints it as "<field>: <what>" and its from_json throws it as an InputError at
// "<spec path>.<field>", so the two always say the same thing.
#include <optional>
#include <string>

namespace etdmpc::solvers {

struct SettingError {
  std::string field;
  std::string message;
};

/// "" when there is no error, otherwise "<field>: <message>".
std::string error_text(const std::optional<SettingError>& error);

/// Throws InputError at join_path(path, error->field) when there is an error.
void throw_if_invalid(const std::optional<SettingError>& error, const std::string& path);

/// A number as the messages print it (the stream's default: 0.5, 1e-06, inf).
std::string number_text(double x);

}  // namespace etdmpc::solvers
