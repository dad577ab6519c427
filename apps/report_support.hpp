#pragma once
// The pages compiled into the program, put to use: the replay page of a record (what
// `etdmpc view` writes) and a study's report (bench/study_report.hpp), which links each kept run
// record to its replay page and so writes those pages too.
#include <string>

#include <nlohmann/json.hpp>

namespace etdmpc::apps {

/// The line every replay page carries near its top, naming the record it replays: what tells a
/// page `etdmpc view` may replace (a replay of a record of the same name) from any other file.
std::string record_meta(const std::string& record);

/// The replay page of the record `record_file`, whose replay data (bench::replay_data) is `data`.
std::string replay_html(const std::string& record_file, const nlohmann::json& data);

/// Writes the report page of `data` (bench::suite_report_data and its neighbours) to
/// `report_file`, after the replay page (<record>.html) of every record it links to that is
/// missing or older than its record. Both are written atomically. Returns what was written, as
/// the line the command prints ("report: FILE (+ N replay pages)").
std::string write_study_report(const nlohmann::json& data, const std::string& report_file);

}  // namespace etdmpc::apps
