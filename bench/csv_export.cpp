#include "bench/csv_export.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "bench/cell_store.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

std::string scalar_text(const json& value) {
  if (value.is_null()) return "";
  if (value.is_string()) return value.get<std::string>();
  return value.dump();  // numbers (shortest text that reads back the same) and booleans
}

std::string join_key(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string schema_of(const json& document) {
  if (!document.is_object()) return "";
  const auto it = document.find("schema");
  return it != document.end() && it->is_string() ? it->get<std::string>() : "";
}

std::vector<CsvRow> run_record_rows(const json& record, const std::string& file) {
  if (!record.contains("agents") || !record.at("agents").is_array()) {
    throw InputError(join_path(file, "agents"), "expected the run record's list of agents");
  }
  const json& agents = record.at("agents");
  std::size_t instants = 0;
  for (const json& agent : agents) instants = std::max(instants, agent.at("steps").size());
  std::vector<CsvRow> rows;
  for (std::size_t k = 0; k < instants; ++k) {
    for (const json& agent : agents) {
      const json& steps = agent.at("steps");
      if (k >= steps.size()) continue;
      CsvRow row{{"step", std::to_string(k)},
                 {"agent", scalar_text(agent.at("id"))},
                 {"t", scalar_text(steps[k].value("t", json()))}};
      for (const auto& [key, value] : steps[k].items()) {
        if (key != "t") flatten_json(value, key, row);
      }
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

std::vector<CsvRow> compare_rows(const json& result) {
  std::map<std::string, std::string> function_ids;
  for (const json& p : result.at("problems")) {
    function_ids[p.at("name").get<std::string>()] = scalar_text(p.value("function_id", json()));
  }
  std::vector<std::string> targets, tolerances;
  for (const json& t : result.at("targets")) targets.push_back(t.dump());
  for (const json& t : result.value("data_profile_tolerances", json::array())) {
    tolerances.push_back(t.dump());
  }
  std::vector<CsvRow> rows;
  for (const json& b : result.at("backends")) {
    for (const json& p : b.at("problems")) {
      const std::string name = p.at("problem").get<std::string>();
      for (const json& run : p.at("runs")) {
        CsvRow row{{"backend", b.at("label").get<std::string>()},
                   {"problem", name},
                   {"function_id", function_ids[name]},
                   {"seed", scalar_text(run.value("seed", json()))},
                   {"status", scalar_text(run.value("status", json()))},
                   {"claim", scalar_text(run.value("claim", json()))},
                   {"reference_cost", scalar_text(p.at("reference_cost"))}};
        for (const auto& [key, value] : run.items()) {
          if (key != "seed" && key != "status" && key != "claim" && key != "to_target" &&
              key != "to_convergence") {
            flatten_json(value, key, row);
          }
        }
        const json hits = run.value("to_target", json::array());
        for (std::size_t k = 0; k < targets.size() && k < hits.size(); ++k) {
          row.emplace_back("evaluations_to_" + targets[k],
                           hits[k].is_null() ? "" : scalar_text(hits[k].at("evaluations")));
          row.emplace_back("seconds_to_" + targets[k],
                           hits[k].is_null() ? "" : scalar_text(hits[k].at("seconds")));
        }
        const json converged = run.value("to_convergence", json::array());
        for (std::size_t k = 0; k < tolerances.size() && k < converged.size(); ++k) {
          row.emplace_back("evaluations_to_tau_" + tolerances[k], scalar_text(converged[k]));
        }
        rows.push_back(std::move(row));
      }
    }
  }
  return rows;
}

std::vector<CsvRow> cell_rows(const std::string& file, const json& first) {
  const std::string schema = schema_of(first);
  if (schema.empty() || !first.contains("spec") || !first.at("spec").contains("digest")) {
    throw InputError(file + ":1", "expected a cells line with \"schema\" and \"spec\".\"digest\"");
  }
  std::vector<json> lines =
      CellStore(file, schema, first.at("spec").at("digest").get<std::string>(),
                std::numeric_limits<int>::max())  // the export flattens any fields it finds
          .read(false);
  std::sort(lines.begin(), lines.end(),
            [](const json& a, const json& b) { return cell_index(a) < cell_index(b); });
  std::vector<CsvRow> rows;
  for (const json& line : lines) {
    CsvRow row;
    flatten_json(line, "", row);
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::string csv_field(const std::string& text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) return text;
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

void flatten_json(const json& value, const std::string& prefix, CsvRow& row) {
  if (value.is_object()) {
    for (const auto& [key, item] : value.items()) flatten_json(item, join_key(prefix, key), row);
    return;
  }
  if (value.is_array()) {
    const bool numbers = std::all_of(value.begin(), value.end(),
                                     [](const json& x) { return x.is_number() || x.is_null(); });
    if (numbers && !value.empty()) {
      for (std::size_t k = 0; k < value.size(); ++k) {
        row.emplace_back(join_key(prefix, std::to_string(k)), scalar_text(value[k]));
      }
    } else {
      row.emplace_back(prefix, value.dump());
    }
    return;
  }
  row.emplace_back(prefix, scalar_text(value));
}

std::string csv_text(const std::vector<CsvRow>& rows) {
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> index;
  for (const CsvRow& row : rows) {
    for (const auto& [column, value] : row) {
      if (index.emplace(column, columns.size()).second) columns.push_back(column);
    }
  }
  std::ostringstream out;
  for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << csv_field(columns[c]);
  out << "\r\n";
  std::vector<std::string> fields(columns.size());
  for (const CsvRow& row : rows) {
    std::fill(fields.begin(), fields.end(), std::string());
    for (const auto& [column, value] : row) fields[index.at(column)] = value;
    for (std::size_t c = 0; c < fields.size(); ++c) out << (c ? "," : "") << csv_field(fields[c]);
    out << "\r\n";
  }
  return out.str();
}

CsvExport export_csv(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  // Read as every input is (parse_json_text: no nesting past 200 levels, no key given twice)
  // once it is known to be one JSON document and not JSON Lines.
  if (json::accept(text)) {
    const json document = parse_json_text(text, file);
    const std::string schema = schema_of(document);
    if (schema.rfind("etdmpc.run/", 0) == 0) return {"run", run_record_rows(document, file)};
    if (schema == "etdmpc.compare/1") return {"compare", compare_rows(document)};
    if (document.is_object() && document.contains("spec") && document.contains("cell")) {
      return {"cells " + schema, cell_rows(file, document)};  // a cells file of one line
    }
    throw InputError(join_path(file, "schema"),
                     "expected a run record (etdmpc.run/2), a comparison (etdmpc.compare/1) or "
                     "a cells file (JSON Lines of etdmpc.suite/1 or etdmpc.sweep/1), got " +
                         (schema.empty() ? std::string("none") : "\"" + schema + "\""));
  }
  // JSON Lines: a cells file; its first line says the schema.
  const std::string first_line = text.substr(0, text.find('\n'));
  if (!json::accept(first_line)) {
    throw InputError(file, "neither JSON nor JSON Lines (its first line does not parse)");
  }
  const json first = parse_json_text(first_line, file + ":1");
  if (!first.is_object()) {
    throw InputError(file, "neither JSON nor JSON Lines (its first line does not parse)");
  }
  return {"cells " + schema_of(first), cell_rows(file, first)};
}

}  // namespace etdmpc::bench
