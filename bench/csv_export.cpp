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

// The readers take any fields they do not flatten by name (the formats grow), but every field
// they do use is looked up through the strict reader: a wrong type or a missing field is an
// InputError naming the file and the JSON path, e.g. "run.json: agents[0].id: missing ...".

std::vector<CsvRow> run_record_rows(const json& record, const std::string& file) {
  const std::string agents_path = join_path(file, "agents");
  const json& agents = expect_array(expect_member(record, "agents", file), agents_path);
  std::size_t instants = 0;
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const std::string path = index_path(agents_path, a);
    expect_member(agents[a], "id", path);
    const json& steps = expect_array(expect_member(agents[a], "steps", path), path + ".steps");
    for (std::size_t k = 0; k < steps.size(); ++k) {
      expect_object(steps[k], index_path(path + ".steps", k));
    }
    instants = std::max(instants, steps.size());
  }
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

std::vector<CsvRow> compare_rows(const json& result, const std::string& file) {
  std::map<std::string, std::string> function_ids;
  const std::string problems_path = join_path(file, "problems");
  const json& problems = expect_array(expect_member(result, "problems", file), problems_path);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const std::string path = index_path(problems_path, k);
    const json& p = expect_object(problems[k], path);
    function_ids[expect_string(expect_member(p, "name", path), path + ".name")] =
        scalar_text(p.value("function_id", json()));
  }
  std::vector<std::string> targets, tolerances;
  for (const json& t : expect_array(expect_member(result, "targets", file), join_path(file, "targets"))) {
    targets.push_back(t.dump());
  }
  if (const auto it = result.find("data_profile_tolerances"); it != result.end()) {
    for (const json& t : expect_array(*it, join_path(file, "data_profile_tolerances"))) {
      tolerances.push_back(t.dump());
    }
  }
  std::vector<CsvRow> rows;
  const std::string backends_path = join_path(file, "backends");
  const json& backends = expect_array(expect_member(result, "backends", file), backends_path);
  for (std::size_t bi = 0; bi < backends.size(); ++bi) {
    const std::string b_path = index_path(backends_path, bi);
    const json& b = backends[bi];
    const std::string label = expect_string(expect_member(b, "label", b_path), b_path + ".label");
    const json& b_problems =
        expect_array(expect_member(b, "problems", b_path), b_path + ".problems");
    for (std::size_t pi = 0; pi < b_problems.size(); ++pi) {
      const std::string p_path = index_path(b_path + ".problems", pi);
      const json& p = b_problems[pi];
      const std::string name =
          expect_string(expect_member(p, "problem", p_path), p_path + ".problem");
      const std::string reference_cost = scalar_text(expect_member(p, "reference_cost", p_path));
      const json& runs = expect_array(expect_member(p, "runs", p_path), p_path + ".runs");
      for (std::size_t ri = 0; ri < runs.size(); ++ri) {
        const std::string r_path = index_path(p_path + ".runs", ri);
        const json& run = expect_object(runs[ri], r_path);
        CsvRow row{{"backend", label},
                   {"problem", name},
                   {"function_id", function_ids[name]},
                   {"seed", scalar_text(run.value("seed", json()))},
                   {"status", scalar_text(run.value("status", json()))},
                   {"claim", scalar_text(run.value("claim", json()))},
                   {"reference_cost", reference_cost}};
        for (const auto& [key, value] : run.items()) {
          if (key != "seed" && key != "status" && key != "claim" && key != "to_target" &&
              key != "to_convergence") {
            flatten_json(value, key, row);
          }
        }
        const json hits = run.value("to_target", json::array());
        expect_array(hits, r_path + ".to_target");
        for (std::size_t k = 0; k < targets.size() && k < hits.size(); ++k) {
          const std::string h_path = index_path(r_path + ".to_target", k);
          row.emplace_back("evaluations_to_" + targets[k],
                           hits[k].is_null()
                               ? ""
                               : scalar_text(expect_member(hits[k], "evaluations", h_path)));
          row.emplace_back(
              "seconds_to_" + targets[k],
              hits[k].is_null() ? "" : scalar_text(expect_member(hits[k], "seconds", h_path)));
        }
        const json converged = run.value("to_convergence", json::array());
        expect_array(converged, r_path + ".to_convergence");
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
  if (schema.empty() || !first.contains("spec") || !first.at("spec").is_object() ||
      !first.at("spec").contains("digest")) {
    throw InputError(file + ":1", "expected a cells line with \"schema\" and \"spec\".\"digest\"");
  }
  const std::string digest = expect_string(first.at("spec").at("digest"), file + ":1: spec.digest");
  std::vector<json> lines =
      CellStore(file, schema, digest,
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
    if (schema == "etdmpc.compare/1") return {"compare", compare_rows(document, file)};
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
