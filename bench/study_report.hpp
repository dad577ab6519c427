#pragma once
// The HTML report of a study: `etdmpc suite` (the trigger study included), `etdmpc sweep` /
// `merge` and `etdmpc compare` write, beside their JSON summary, one self-contained offline page
// with the summary's tables (sortable) and its figures drawn as SVG by the page's script. This
// half builds the data the page embeds (schema etdmpc.report/1, docs/suite-format.md "Report"):
// the tables, read generically from the summary's arrays of objects (each row flattened to dotted
// keys, so a column added to a summary appears in its report with no change here), the summary
// itself for the figures, and for a suite each run's link to its replay page when its record is
// kept. The page's HTML and script are apps/report/; report_page() puts the data into them.
// Building a report reads the summary and never changes it.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace etdmpc::bench {

/// The schema of the data a report page embeds.
inline constexpr const char* kReportSchema = "etdmpc.report/1";

/// Where a study's report goes: its summary file with ".json" replaced by ".html"
/// (results/suite-x.summary.json -> results/suite-x.summary.html); ".html" appended otherwise.
std::string report_path(const std::string& summary_file);

/// `rows` (an array of objects) as a table {"id", "title", "columns", "rows"}: the columns are
/// the union of the rows' flattened keys, `lead` first, then in order of first appearance; each
/// row an array aligned with them (null where a row lacks a column). Flattening: an object's
/// members become "key.member"; an array of scalars stays one value (e.g. a [min, max] range);
/// an array of objects that each carry a "label", "name", "run", "scenario", "tier" or "target"
/// (the first of these it has) becomes
/// "key.<that value>.member" (a list of named loops, per-target readings); other arrays of
/// objects are left out (a table of their own holds them).
nlohmann::json table_of(const std::string& id, const std::string& title, const nlohmann::json& rows,
                        const std::vector<std::string>& lead = {});

/// The file a suite cell's full record is kept in when the suite flies with --records DIR:
/// DIR/cell<k>-<scenario>-<configuration>-<controller>-s<seed>.json, the labels made safe for a
/// file name. `line` is the cell's line (etdmpc.suite/1).
std::string suite_record_file(const std::string& records_dir, const nlohmann::json& line);

/// The report of a suite: tables "overall" (the summary's), "families" (every family's rows, the
/// family as the first column) and "runs" (one row per cell line: what it reads, the varied
/// values, and "replay": the link from `report_file`'s folder to <record>.html where the cell's
/// record exists in `records_dir`, null otherwise). `records_dir` "" keeps no links.
nlohmann::json suite_report_data(const nlohmann::json& summary,
                                 const std::vector<nlohmann::json>& lines,
                                 const std::string& summary_file, const std::string& report_file,
                                 const std::string& records_dir);

/// The report of a sweep summary (etdmpc.sweep-summary/1): table "cells" (each cell flattened,
/// with "pareto" and "compromise" marks first) and a table per other array of objects.
nlohmann::json sweep_report_data(const nlohmann::json& summary, const std::string& summary_file);

/// The report of a comparison (etdmpc.compare/1): tables "backends" (each backend's summary),
/// "problems" (backend x problem), "closed_loop" (its rows) and "library" (the problems).
nlohmann::json compare_report_data(const nlohmann::json& result, const std::string& result_file);

/// The records a report links to whose replay page (<record>.html) is missing or older than the
/// record: what the command writes with the view library before the report.
std::vector<std::string> replays_to_write(const nlohmann::json& report_data,
                                          const std::string& report_file);

/// The page: `page_template` with `data` in place of its marker "/*ETDMPC_REPORT_DATA*/",
/// escaped as the replay page's data is (bench/replay_view.hpp). Throws std::logic_error when
/// the template has no marker (a broken build, not bad input).
std::string report_page(const std::string& page_template, const nlohmann::json& data);

/// The line that marks a page as a report, near its top.
inline constexpr const char* kReportGenerator =
    "<meta name=\"generator\" content=\"etdmpc report\">";

/// Throws InputError at `option` unless `file` can be written and is absent or a report (a page
/// carrying kReportGenerator): a report is cheap to write again, anything else may not be.
/// `fix` ends the message, e.g. "give another --out, or --no-report".
void check_report_file(const std::string& file, const std::string& option, const std::string& fix);

}  // namespace etdmpc::bench
