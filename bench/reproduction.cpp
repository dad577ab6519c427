#include "bench/reproduction.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <sstream>

#include "bench/statistics.hpp"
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

/// "115" for one seed; "115 [110-120]" (median [min-max]) over several.
std::string spread_text(const std::vector<double>& values, int decimals) {
  const Spread s = spread(values);
  if (s.count == 0) return "-";
  std::string text = fixed(s.median, decimals);
  if (values.size() > 1) {
    text += " [" + fixed(s.min, decimals) + "-" + fixed(s.max, decimals) + "]";
    if (s.missing > 0) text += " (" + std::to_string(s.missing) + " -)";
  }
  return text;
}

template <typename Of>
std::vector<double> over_seeds(const ReproductionRun& run, Of of) {
  std::vector<double> values;
  for (const mpc::RunSummary& s : run.summaries) values.push_back(of(s));
  return values;
}

double steady_or_nan(const mpc::ErrorSummary& e) {
  return e.max_steady ? *e.max_steady : std::numeric_limits<double>::quiet_NaN();
}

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
    centroid.push_back(spread_text(
        over_seeds(*run, [](const auto& s) { return steady_or_nan(s.centroid_error_m); }), 1));
    pairwise.push_back(spread_text(
        over_seeds(*run, [](const auto& s) { return steady_or_nan(s.pairwise_error_m); }), 1));
    zones = zones || run->summary.least_zone_clearance().has_value();
    clearance.push_back(spread_text(over_seeds(*run,
                                               [](const auto& s) {
                                                 const auto least = s.least_zone_clearance();
                                                 return least ? *least : std::nan("");
                                               }),
                                    0));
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
      const std::string ours = spread_text(
          over_seeds(*run, [i](const auto& s) { return static_cast<double>(s.solves[i]); }), 0);
      const json* paper = nullptr;  // the paper's total solves, when it printed them
      if (column.contains("paper")) {
        paper = column["paper"].is_object() ? &column["paper"]["total"][i] : &column["paper"][i];
      }
      row.push_back(with_paper(ours, paper));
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
    const auto count = [&](const std::string& name, std::size_t agent) {
      return spread_text(
          over_seeds(*run,
                     [&](const auto& summary) {
                       return static_cast<double>(by_condition(summary, name, agent));
                     }),
          0);
    };
    TextTable t;
    std::vector<std::string> header{"UAV (" + column["label"].get<std::string>() + ")"};
    for (const auto& n : names) header.push_back(n);
    header.insert(header.end(), {"initial", "total"});
    t.row(header);
    for (std::size_t i = 0; i < s.solves.size(); ++i) {
      std::vector<std::string> row{std::to_string(i + 1)};
      for (const auto& n : names) {
        row.push_back(with_paper(count(n, i), &column["paper"][n][i]));
      }
      row.push_back(count("initial", i));
      row.push_back(with_paper(spread_text(over_seeds(*run,
                                                      [i](const auto& summary) {
                                                        return static_cast<double>(
                                                            summary.solves[i]);
                                                      }),
                                           0),
                               &column["paper"]["total"][i]));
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
      ReproductionRun run;
      run.table = table.at("id");
      run.label = column.at("label");
      run.scenario = table.at("scenario");
      run.variant = column.at("variant");
      runs.push_back(std::move(run));
    }
  }
  // Every (run, seed) is one flight; seeds.empty(): each scenario's own seed.
  const std::size_t per_run = std::max<std::size_t>(options.seeds.size(), 1);
  for (ReproductionRun& run : runs) {
    run.summaries.resize(per_run);
    run.record_files.resize(per_run);
    run.seeds.resize(per_run);
  }
  std::mutex progress_mutex;
  std::size_t done = 0;
  const std::size_t flights = runs.size() * per_run;
  mpc::parallel_for(static_cast<int>(flights), options.threads, [&](int k) {
    ReproductionRun& run = runs[static_cast<std::size_t>(k) / per_run];
    const std::size_t s = static_cast<std::size_t>(k) % per_run;
    problems::Scenario scenario =
        problems::read_scenario_file(options.scenarios_dir + "/" + run.scenario);
    if (!run.variant.empty()) scenario = problems::scenario_variant(scenario, run.variant);
    if (!options.seeds.empty()) scenario.seed = options.seeds[s];
    const mpc::RunResult result = mpc::fly(scenario, mpc::closed_loop_options(scenario));
    std::string stem = run.table + "-" + file_stem(run.label);
    if (!options.seeds.empty()) stem += "-s" + std::to_string(scenario.seed);
    run.seeds[s] = scenario.seed;
    run.summaries[s] = result.summary;
    run.record_files[s] = (std::filesystem::path(options.out_dir) / (stem + ".json")).string();
    if (s == 0) run.agents = scenario.num_agents();
    write_file_atomically(run.record_files[s], mpc::run_record(result).dump(1) + "\n");
    if (options.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      // (Built by appending: GCC 12 warns falsely on "literal" + std::string&&, PR 105329.)
      std::string line = "[";
      line.append(std::to_string(done)).append("/").append(std::to_string(flights));
      line.append("] ").append(run.table).append(" ").append(run.label);
      if (!options.seeds.empty()) line.append(" seed ").append(std::to_string(scenario.seed));
      line.append(": ").append(fixed(result.summary.wall_seconds, 1)).append(" s");
      options.progress(line);
    }
  });
  for (ReproductionRun& run : runs) {
    run.summary = run.summaries.front();
    run.record_file = run.record_files.front();
  }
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
      if (run->summaries.size() > 1) {
        json per_seed = json::array();
        for (std::size_t k = 0; k < run->summaries.size(); ++k) {
          per_seed.push_back({{"seed", run->seeds[k]},
                              {"record", run->record_files[k]},
                              {"summary", run->summaries[k].to_json()}});
        }
        json solves = json::array();
        for (std::size_t i = 0; i < static_cast<std::size_t>(run->agents); ++i) {
          solves.push_back(spread(over_seeds(*run, [i](const auto& s) {
                             return static_cast<double>(s.solves[i]);
                           })).to_json());
        }
        c["seeds"] = per_seed;
        c["spread"] = {
            {"solves", solves},
            {"centroid_error_m",
             spread(
                 over_seeds(*run, [](const auto& s) { return steady_or_nan(s.centroid_error_m); }))
                 .to_json()},
            {"pairwise_error_m", spread(over_seeds(*run, [](const auto& s) {
                                   return steady_or_nan(s.pairwise_error_m);
                                 })).to_json()}};
      }
      if (column.contains("paper")) c["paper"] = column["paper"];
      columns.push_back(std::move(c));
    }
    tables.push_back({{"id", table["id"]}, {"title", table["title"]}, {"columns", columns}});
  }
  return {{"schema", "etdmpc.reproduce/1"}, {"tables", tables}, {"notes", reference["notes"]}};
}

}  // namespace etdmpc::bench
