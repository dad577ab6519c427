#include "bench/reproduction.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "mpc/thread_pool.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

std::string file_stem(std::string text) {
  for (char& ch : text) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '-';
  }
  return text;
}

std::string fixed(double x, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, x);
  return buffer;
}

/// A column-aligned text table.
class TextTable {
 public:
  void row(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  std::string str() const {
    std::vector<std::size_t> width;
    for (const auto& r : rows_) {
      width.resize(std::max(width.size(), r.size()), 0);
      for (std::size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
    }
    std::ostringstream out;
    for (const auto& r : rows_) {
      for (std::size_t k = 0; k < r.size(); ++k) {
        out << (k == 0 ? "  " : "   ") << r[k] << std::string(width[k] - r[k].size(), ' ');
      }
      out << '\n';
    }
    return out.str();
  }

 private:
  std::vector<std::vector<std::string>> rows_;
};

const ReproductionRun* find_run(const std::vector<ReproductionRun>& runs, const std::string& table,
                                const std::string& label) {
  for (const auto& r : runs) {
    if (r.table == table && r.label == label) return &r;
  }
  return nullptr;
}

int by_condition(const mpc::RunSummary& summary, const std::string& name, std::size_t agent) {
  const auto row = summary.solves_by_condition.find(name);
  return row == summary.solves_by_condition.end() ? 0 : row->second[agent];
}

std::string steady_text(const mpc::ErrorSummary& error) {
  return error.max_steady ? fixed(*error.max_steady, 1) : "-";
}

std::string with_paper(const std::string& ours, const json* paper) {
  return paper ? ours + " (" + paper->dump() + ")" : ours;
}

void error_rows(TextTable& t, const json& table, const std::vector<ReproductionRun>& runs) {
  const std::string window =
      fixed(find_run(runs, table["id"], table["columns"][0]["label"])->summary.steady_after_s, 0);
  std::vector<std::string> centroid{"centroid err > " + window + " s (m)"},
      pairwise{"pairwise err > " + window + " s (m)"}, clearance{"least zone clearance (m)"};
  bool zones = false;
  for (const json& column : table["columns"]) {
    const auto* run = find_run(runs, table["id"], column["label"]);
    const mpc::RunSummary& s = run->summary;
    centroid.push_back(steady_text(s.centroid_error_m));
    pairwise.push_back(steady_text(s.pairwise_error_m));
    const std::optional<double> least = s.least_zone_clearance();
    zones = zones || least.has_value();
    clearance.push_back(least ? fixed(*least, 0) : "-");
  }
  t.row(centroid);
  t.row(pairwise);
  if (zones) t.row(clearance);
}

std::string count_table(const json& table, const std::vector<ReproductionRun>& runs) {
  TextTable t;
  std::vector<std::string> header{"UAV"};
  for (const json& column : table["columns"]) header.push_back(column["label"]);
  t.row(header);
  const auto agents =
      static_cast<std::size_t>(find_run(runs, table["id"], table["columns"][0]["label"])->agents);
  for (std::size_t i = 0; i < agents; ++i) {
    std::vector<std::string> row{std::to_string(i + 1)};
    for (const json& column : table["columns"]) {
      const auto* run = find_run(runs, table["id"], column["label"]);
      const int ours = run->summary.solves[i];
      const json* paper = nullptr;  // the paper's total solves, when it printed them
      if (column.contains("paper")) {
        paper = column["paper"].is_object() ? &column["paper"]["total"][i] : &column["paper"][i];
      }
      row.push_back(with_paper(std::to_string(ours), paper));
    }
    t.row(row);
  }
  error_rows(t, table, runs);
  return t.str();
}

std::string condition_table(const json& table, const std::vector<ReproductionRun>& runs) {
  std::ostringstream out;
  const auto names = table["per_condition"].get<std::vector<std::string>>();
  for (const json& column : table["columns"]) {
    if (!column.contains("paper")) continue;
    const auto* run = find_run(runs, table["id"], column["label"]);
    const mpc::RunSummary& s = run->summary;
    TextTable t;
    std::vector<std::string> header{"UAV (" + column["label"].get<std::string>() + ")"};
    for (const auto& n : names) header.push_back(n);
    header.insert(header.end(), {"initial", "total"});
    t.row(header);
    for (std::size_t i = 0; i < s.solves.size(); ++i) {
      std::vector<std::string> row{std::to_string(i + 1)};
      for (const auto& n : names) {
        row.push_back(with_paper(std::to_string(by_condition(s, n, i)), &column["paper"][n][i]));
      }
      row.push_back(std::to_string(by_condition(s, "initial", i)));
      row.push_back(with_paper(std::to_string(s.solves[i]), &column["paper"]["total"][i]));
      t.row(row);
    }
    out << t.str();
  }
  return out.str();
}

}  // namespace

std::vector<ReproductionRun> reproduce_paper(const ReproductionOptions& options,
                                             const json& reference) {
  std::vector<ReproductionRun> runs;
  for (const json& table : reference.at("tables")) {
    for (const json& column : table.at("columns")) {
      runs.push_back({table.at("id"),
                      column.at("label"),
                      table.at("scenario"),
                      column.at("variant"),
                      {},
                      0,
                      ""});
    }
  }
  std::mutex progress_mutex;
  std::size_t done = 0;
  mpc::parallel_for(static_cast<int>(runs.size()), options.threads, [&](int k) {
    ReproductionRun& run = runs[k];
    problems::Scenario scenario =
        problems::read_scenario_file(options.scenarios_dir + "/" + run.scenario);
    if (!run.variant.empty()) scenario = problems::scenario_variant(scenario, run.variant);
    const mpc::RunResult result = mpc::fly(scenario, mpc::closed_loop_options(scenario));
    run.summary = result.summary;
    run.agents = scenario.num_agents();
    run.record_file = (std::filesystem::path(options.out_dir) /
                       (run.table + "-" + file_stem(run.label) + ".json"))
                          .string();
    write_file_atomically(run.record_file, mpc::run_record(result).dump(1) + "\n");
    if (options.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      // (Built by appending: GCC 12 warns falsely on "literal" + std::string&&, PR 105329.)
      std::string line = "[";
      line.append(std::to_string(done)).append("/").append(std::to_string(runs.size()));
      line.append("] ").append(run.table).append(" ").append(run.label).append(": ");
      line.append(fixed(result.summary.wall_seconds, 1)).append(" s");
      options.progress(line);
    }
  });
  return runs;
}

std::string format_tables(const std::vector<ReproductionRun>& runs, const json& reference) {
  std::ostringstream out;
  for (const json& table : reference["tables"]) {
    out << '\n' << table["title"].get<std::string>() << " — ours (paper)\n";
    if (table.contains("per_condition")) out << condition_table(table, runs);
    out << count_table(table, runs);
  }
  out << "\nNotes on the paper's numbers:\n";
  for (const json& note : reference["notes"]) out << "  - " << note.get<std::string>() << '\n';
  return out.str();
}

json reproduction_summary(const std::vector<ReproductionRun>& runs, const json& reference) {
  json tables = json::array();
  for (const json& table : reference["tables"]) {
    json columns = json::array();
    for (const json& column : table["columns"]) {
      const auto* run = find_run(runs, table["id"], column["label"]);
      json c = {{"label", column["label"]},
                {"scenario", run->scenario},
                {"variant", run->variant},
                {"record", run->record_file},
                {"ours", run->summary.to_json()}};
      if (column.contains("paper")) c["paper"] = column["paper"];
      columns.push_back(std::move(c));
    }
    tables.push_back({{"id", table["id"]}, {"title", table["title"]}, {"columns", columns}});
  }
  return {{"schema", "etdmpc.reproduce/1"}, {"tables", tables}, {"notes", reference["notes"]}};
}

}  // namespace etdmpc::bench
