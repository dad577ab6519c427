#pragma once
// `etdmpc export FILE --csv OUT.csv`: the program's result files as one flat table each, for
// pandas and spreadsheets (docs/compare-format.md, "Flat CSV export"). The kind is read from the
// file's "schema":
//   etdmpc.run/2 (a run record)                 one row per (update instant, agent);
//   a cells file (JSON Lines, etdmpc.suite/1,   one row per cell, in cell order;
//     etdmpc.sweep/1 or any other cell store)
//   etdmpc.compare/1 (a backend comparison)     one row per backend x problem x seed run.
// Nested objects become dotted column names ("solver.status", "result.centroid_error_m.final");
// arrays of numbers one column per entry ("state.0" ... "state.3"); other arrays (of strings or
// objects) one column holding their JSON text; null an empty field. Columns appear in the order
// first met. Fields are quoted as RFC 4180 says (CRLF line ends, "" inside quotes).
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace etdmpc::bench {

/// One CSV field: as it is, or in double quotes (quotes doubled) when it holds a comma, a quote,
/// a CR or an LF, or starts or ends with a space.
std::string csv_field(const std::string& text);

/// A row: (column, value) in order.
using CsvRow = std::vector<std::pair<std::string, std::string>>;

/// Appends `value` to `row` under `prefix`, flattened as the header comment says.
void flatten_json(const nlohmann::json& value, const std::string& prefix, CsvRow& row);

/// The rows as CSV text: a header of every column (in the order first met) and one line per row
/// (empty fields where a row lacks a column), CRLF after every line.
std::string csv_text(const std::vector<CsvRow>& rows);

/// What export_csv found: the kind ("run", "cells <schema>", "compare") and the rows.
struct CsvExport {
  std::string kind;
  std::vector<CsvRow> rows;
};

/// Reads FILE (a JSON document, or JSON Lines of cells) and flattens it by its schema. Throws
/// InputError naming the file (or file.schema) when it is none of the kinds above.
CsvExport export_csv(const std::string& file);

}  // namespace etdmpc::bench
