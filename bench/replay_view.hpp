#pragma once
// `etdmpc view RECORD`: a run record as one self-contained HTML page that replays the flight
// (docs/viewer.md). This half reads the record strictly and works out what the page draws that
// the record holds only implicitly (the planned slots and the reference from the scenario, the
// formation errors, clearances and separations per instant), with the library's own functions,
// so that the page shows the numbers the summary was computed from. The page's HTML and script
// are apps/view/; replay_page() puts the data into them.
#include <string>

#include <nlohmann/json.hpp>

namespace etdmpc::bench {

/// The schema of the data the page embeds (its layout: docs/viewer.md, "The embedded data").
inline constexpr const char* kReplaySchema = "etdmpc.view/1";

/// Bits of a step's flags in the replay data (docs/viewer.md); the deciding condition's index
/// into "conditions", plus one, sits above kConditionShift (0: nothing fired).
namespace replay_flags {
inline constexpr int kSolved = 1;
inline constexpr int kAvoiding = 2;
inline constexpr int kDeferred = 4;
inline constexpr int kSilent = 8;
inline constexpr int kLost = 16;
inline constexpr int kFailed = 32;
inline constexpr int kConditionShift = 8;
}  // namespace replay_flags

/// Reads `file` as a run record (etdmpc.run/1 or /2): a missing or unreadable file, malformed
/// JSON, JSON Lines (a cells file), another schema, or a record whose scenario or steps do not
/// read throws InputError naming the file and the field.
nlohmann::json read_run_record(const std::string& file);

/// The replay's data from a record read by read_run_record (`file` names it in errors and on the
/// page). Throws InputError naming the field of whatever it cannot show.
nlohmann::json replay_data(const nlohmann::json& record, const std::string& file);

/// The page: `page_template` with `data` in place of its one marker line
/// "/*ETDMPC_VIEW_DATA*/", written so that no text inside the data can end the script element
/// ("</" and "<!--" are escaped) and non-ASCII is escaped as \u. Throws std::logic_error when
/// the template has no marker (a broken build, not bad input).
std::string replay_page(const std::string& page_template, const nlohmann::json& data);

/// `data` as JSON text that can stand inside a <script> element: "<" escaped as \u003c (so no
/// "</script>" or "<!--" inside a string ends or confuses the element), non-ASCII as \u.
std::string script_safe_json(const nlohmann::json& data);

}  // namespace etdmpc::bench
