#include "bench/study_report.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string_view>

#include "bench/replay_view.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"

namespace etdmpc::bench {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

bool all_scalars(const json& array) {
  return std::all_of(array.begin(), array.end(), [](const json& x) { return x.is_primitive(); });
}

/// The member an element of an array of objects is named by in a column key, and its value as
/// text; {"", ""} if it has none.
std::pair<std::string, std::string> element_name(const json& element) {
  if (!element.is_object()) return {"", ""};
  for (const char* key : {"label", "name", "run", "scenario", "tier", "target"}) {
    const auto it = element.find(key);
    if (it == element.end()) continue;
    if (it->is_string()) return {key, it->get<std::string>()};
    if (it->is_number()) return {key, it->dump()};
  }
  return {"", ""};
}

/// Appends the flattened members of `value` under `key` to `out` (key order kept).
void flatten(const json& value, const std::string& key,
             std::vector<std::pair<std::string, json>>& out) {
  if (value.is_object()) {
    for (const auto& [member, inner] : value.items()) {
      flatten(inner, key.empty() ? member : key + "." + member, out);
    }
  } else if (value.is_array() && !all_scalars(value)) {
    std::vector<std::pair<std::string, std::string>> names;
    for (const json& element : value) names.push_back(element_name(element));
    const bool named =
        std::none_of(names.begin(), names.end(), [](const auto& n) { return n.first.empty(); });
    if (!named) return;  // a table of its own holds them
    for (std::size_t k = 0; k < names.size(); ++k) {
      json element = value[k];
      element.erase(names[k].first);  // the column's key says it
      flatten(element, key + "." + names[k].second, out);
    }
  } else {
    out.emplace_back(key, value);
  }
}

/// The document's name for a page: the summary's file name.
std::string file_name(const std::string& file) { return fs::path(file).filename().string(); }

/// `file` relative to `folder`, with forward slashes, as a link in a page.
std::string link_from(const std::string& folder, const std::string& file) {
  std::error_code error;
  const fs::path base = fs::absolute(folder.empty() ? fs::path(".") : fs::path(folder), error);
  const fs::path target = fs::absolute(file, error);
  return target.lexically_normal().lexically_relative(base.lexically_normal()).generic_string();
}

/// A label made safe for a file name: letters, digits, '-', '.', '_' kept, runs of anything else
/// one '_'.
std::string safe_stem(const std::string& text) {
  std::string out;
  for (char ch : text) {
    const bool keep = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                      (ch >= '0' && ch <= '9') || ch == '-' || ch == '.' || ch == '_';
    if (keep) {
      out += ch;
    } else if (out.empty() || out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

json page_data(const std::string& kind, const json& summary, const std::string& summary_file,
               json tables) {
  return {{"schema", kReportSchema},
          {"kind", kind},
          {"name", summary.value("name", "")},
          {"description", summary.value("description", "")},
          {"source", file_name(summary_file)},
          {"tables", std::move(tables)},
          {"summary", summary}};
}

}  // namespace

std::string report_path(const std::string& summary_file) {
  fs::path p(summary_file);
  if (p.extension() == ".json") return p.replace_extension(".html").string();
  return summary_file + ".html";
}

json table_of(const std::string& id, const std::string& title, const json& rows,
              const std::vector<std::string>& lead) {
  std::vector<std::string> columns = lead;
  std::vector<std::map<std::string, json>> flat;
  for (const json& row : rows) {
    std::vector<std::pair<std::string, json>> members;
    flatten(row, "", members);
    std::map<std::string, json> values;
    for (auto& [key, value] : members) {
      if (std::find(columns.begin(), columns.end(), key) == columns.end()) columns.push_back(key);
      values[key] = std::move(value);
    }
    flat.push_back(std::move(values));
  }
  json out_rows = json::array();
  for (const auto& values : flat) {
    json row = json::array();
    for (const std::string& c : columns) {
      const auto it = values.find(c);
      row.push_back(it == values.end() ? json(nullptr) : it->second);
    }
    out_rows.push_back(std::move(row));
  }
  return {{"id", id}, {"title", title}, {"columns", columns}, {"rows", std::move(out_rows)}};
}

std::string suite_record_file(const std::string& records_dir, const json& line) {
  const std::string stem = "cell" + std::to_string(line.at("cell").get<int>()) + "-" +
                           line.at("scenario").get<std::string>() + "-" +
                           line.at("configuration").get<std::string>() + "-" +
                           line.at("controller").get<std::string>() + "-s" +
                           std::to_string(line.at("seed").get<std::uint64_t>());
  return (fs::path(records_dir) / (safe_stem(stem) + ".json")).string();
}

json suite_report_data(const json& summary, const std::vector<json>& lines,
                       const std::string& summary_file, const std::string& report_file,
                       const std::string& records_dir) {
  json tables = json::array();
  tables.push_back(table_of("overall", "All scenarios: configuration / controller",
                            summary.at("overall"), {"configuration"}));
  json family_rows = json::array();
  for (const json& family : summary.at("families")) {
    for (const json& row : family.at("rows")) {
      json r = row;
      r["family"] = family.at("family");
      family_rows.push_back(std::move(r));
    }
  }
  tables.push_back(
      table_of("families", "Per scenario family", family_rows, {"family", "configuration"}));

  // The runs in cell order (the cells file holds them in finishing order).
  std::vector<const json*> sorted;
  for (const json& line : lines) sorted.push_back(&line);
  std::sort(sorted.begin(), sorted.end(), [](const json* a, const json* b) {
    return a->at("cell").get<int>() < b->at("cell").get<int>();
  });
  const std::string report_folder = fs::path(report_file).parent_path().string();
  json runs = json::array();
  for (const json* line : sorted) {
    const json& r = line->at("result");
    json run = {{"cell", line->at("cell")},
                {"scenario", line->at("scenario")},
                {"family", line->at("family")},
                {"configuration", line->at("configuration")},
                {"controller", line->at("controller")},
                {"seed", line->at("seed")},
                {"agents", line->at("agents")}};
    if (line->contains("configuration_group")) {
      run["configuration_group"] = line->at("configuration_group");
      run["varied"] = line->at("varied");
    }
    for (const char* key :
         {"settle_time_s", "thresholds_m", "solve_fraction", "solves", "least_zone_clearance_m",
          "least_separation_m", "chattering_index", "failed_solves", "escape_turns"}) {
      if (r.contains(key)) run[key] = r.at(key);
    }
    for (const char* key : {"centroid_error_m", "pairwise_error_m"}) {
      if (r.contains(key)) run[std::string(key)] = {{"max_steady", r.at(key).at("max_steady")}};
    }
    if (r.contains("passages")) {
      run["passages"] = {
          {"count", r.at("passages").at("count")},
          {"rejoin_after_last_exit_s", r.at("passages").at("rejoin_after_last_exit_s")}};
    }
    json replay = nullptr;
    if (!records_dir.empty()) {
      const std::string record = suite_record_file(records_dir, *line);
      std::error_code error;
      if (fs::is_regular_file(record, error)) replay = link_from(report_folder, record + ".html");
    }
    run["replay"] = replay;
    runs.push_back(std::move(run));
  }
  tables.push_back(table_of("runs", "Every run (cell)", runs, {"cell"}));
  return page_data("suite", summary, summary_file, std::move(tables));
}

json sweep_report_data(const json& summary, const std::string& summary_file) {
  const json empty = json::array();
  const json& front = summary.contains("pareto_front") ? summary.at("pareto_front") : empty;
  json cells = json::array();
  for (const json& cell : summary.at("cells")) {
    json c = cell;
    const json id = cell.value("cell", json(nullptr));
    c["pareto"] = std::find(front.begin(), front.end(), id) != front.end();
    std::string mark;
    if (summary.value("compromise", json(nullptr)) == id) mark = "compromise";
    if (summary.value("compromise_library_only", json(nullptr)) == id) {
      mark += mark.empty() ? "library only" : " (and library only)";
    }
    c["compromise"] = mark;
    cells.push_back(std::move(c));
  }
  json tables = json::array();
  tables.push_back(table_of("cells", "Cells", cells, {"cell", "pareto", "compromise"}));
  // Any other list of rows the summary holds (a later summary may add some): a table each.
  for (const auto& [key, value] : summary.items()) {
    if (key == "cells" || !value.is_array() || value.empty() || !value.front().is_object())
      continue;
    tables.push_back(table_of(key, key, value));
  }
  return page_data("sweep", summary, summary_file, std::move(tables));
}

json compare_report_data(const json& result, const std::string& result_file) {
  json backends = json::array();
  json problems = json::array();
  for (const json& b : result.at("backends")) {
    json row = b.at("summary");
    row["label"] = b.at("label");
    backends.push_back(std::move(row));
    for (const json& p : b.at("problems")) {
      json r = p;
      r["backend"] = b.at("label");
      problems.push_back(std::move(r));
    }
  }
  json tables = json::array();
  tables.push_back(table_of("backends", "Backends on the library", backends, {"label"}));
  tables.push_back(table_of("problems", "Backend x problem", problems, {"backend", "problem"}));
  if (result.contains("closed_loop") && !result.at("closed_loop").empty()) {
    tables.push_back(
        table_of("closed_loop", "In closed loop", result.at("closed_loop"), {"run", "backend"}));
  }
  tables.push_back(table_of("library", "The problems", result.at("problems"), {"name"}));
  return page_data("compare", result, result_file, std::move(tables));
}

std::vector<std::string> replays_to_write(const json& report_data, const std::string& report_file) {
  std::vector<std::string> records;
  const fs::path folder = fs::path(report_file).parent_path();
  for (const json& table : report_data.at("tables")) {
    const json& columns = table.at("columns");
    const auto at = std::find(columns.begin(), columns.end(), "replay");
    if (at == columns.end()) continue;
    const auto column = static_cast<std::size_t>(at - columns.begin());
    for (const json& row : table.at("rows")) {
      if (!row[column].is_string()) continue;
      const std::string page = (folder / row[column].get<std::string>()).string();
      const std::string record = page.substr(0, page.size() - 5);  // less ".html"
      std::error_code error;
      const bool fresh = fs::exists(page, error) &&
                         fs::last_write_time(page, error) >= fs::last_write_time(record, error);
      if (!fresh) records.push_back(record);
    }
  }
  return records;
}

std::string report_page(const std::string& page_template, const json& data) {
  static constexpr std::string_view kMarker = "/*ETDMPC_REPORT_DATA*/";
  const std::size_t at = page_template.find(kMarker);
  if (at == std::string::npos) throw std::logic_error("the report's page has no data marker");
  return page_template.substr(0, at) + script_safe_json(data) +
         page_template.substr(at + kMarker.size());
}

void check_report_file(const std::string& file, const std::string& option, const std::string& fix) {
  check_output_file(file, option);
  std::error_code error;
  if (!fs::exists(file, error)) return;
  std::ifstream in(file, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.find(kReportGenerator) != std::string::npos) return;
  throw InputError(option,
                   file + " is not a report of etdmpc and would be replaced by one; " + fix);
}

}  // namespace etdmpc::bench
