// etdmpc reproduce: flies every variant of the paper's Tables 3-5 and prints them beside the
// paper's numbers; with --figures DIR it also draws the paper's Figs. 11-24 from the records
// (tools/plot_run.py, Python 3 + matplotlib) and a GIF of each example's event-triggered flight
// (tools/animate_run.py).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include <sys/wait.h>
#include <unistd.h>

#include "apps/cli_support.hpp"
#include "bench/reproduction.hpp"
#include "bench/study_spec.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "common/resources.hpp"
#include "mpc/thread_pool.hpp"

namespace etdmpc::apps {
namespace {

namespace fs = std::filesystem;

struct ReproduceOptions {
  std::string out = "results/reproduce";
  std::string data;     ///< "" for the shipped data (common/resources.hpp)
  std::string figures;  ///< "" for none
  std::string python = "/usr/bin/python3";
  std::string seeds;  ///< "" for each scenario's own seed
  int threads = 2;
  bool force = false;
};

/// Which runs the paper's figures show (Section IV). The default variant of each example is the
/// one its figures describe; the paper's figures also overlay the variants the table compares
/// (the columns with the paper's numbers): Fig. 11 traditional / eps 20-30 / eps 40-50, Fig. 16
/// traditional / dk = 1 / dk = 3, Fig. 21 d_safe = 1200 / 1800.
struct PaperFigureSet {
  const char* table;    ///< the ReproductionRun's table
  const char* name;     ///< file-name stem
  const char* example;  ///< words
  const char* figures;  ///< words
  const char* numbers;  ///< plot_run.py --paper-figures
};
constexpr PaperFigureSet kFigureSets[] = {
    {"table3", "example1", "Example 1", "Figs. 11-15",
     "tracks=11,centroid=12,pairwise=13,events=14,controls=15"},
    {"table4", "example2", "Example 2", "Figs. 16-20",
     "tracks=16,pairwise=17,centroid=18,events=19,controls=20"},
    {"table5", "example3", "Example 3", "Figs. 21-24",
     "tracks=21,pairwise=22,events=23,controls=24"},  // the paper has no centroid figure here
};

/// One invocation of a figure tool.
struct PlotJob {
  std::string description;
  std::vector<std::string> arguments;
  std::vector<std::string> written;  ///< file names, from the script's output
  std::string script = "plot_run.py";
  std::string out_file;  ///< "" : --out FOLDER; else --out FOLDER/out_file (animate_run.py)
};

std::string plot_script() { return tool_path("plot_run.py"); }

/// The animations: a GIF (Pillow, which Debian's matplotlib depends on, so --figures needs
/// nothing more; an mp4 would need ffmpeg) of 800 x 600 at 10 frames per second, 10 s of flight
/// per second: 108 frames for a paper example's 108 s.
const std::vector<std::string> kAnimationArguments = {"--width", "800", "--fps", "10",
                                                      "--speed", "10"};

/// Before anything is flown: can we draw at all?
void check_figure_tools(const ReproduceOptions& o) {
  check_output_folder(o.figures, "--figures");
  check_plot_tool("plot_run.py", o.python, "--figures");
  check_plot_tool("animate_run.py", o.python, "--figures");
}

std::vector<PlotJob> plot_jobs(const std::vector<bench::ReproductionRun>& runs,
                               const nlohmann::json& reference) {
  std::vector<PlotJob> jobs;
  for (const PaperFigureSet& set : kFigureSets) {
    for (const auto& run : runs) {
      if (run.table != set.table || !run.variant.empty()) continue;
      PlotJob job;
      job.description = std::string(set.figures) + ", " + set.example + " " + run.label;
      job.arguments = {run.record_file, "--prefix", set.name, "--paper-figures", set.numbers};
      jobs.push_back(std::move(job));
      PlotJob animation;
      animation.description = std::string(set.example) + " " + run.label + ", the flight (GIF)";
      animation.script = "animate_run.py";
      animation.arguments = {run.record_file};
      animation.arguments.insert(animation.arguments.end(), kAnimationArguments.begin(),
                                 kAnimationArguments.end());
      animation.out_file = std::string(set.name) + "_flight.gif";
      jobs.push_back(std::move(animation));
    }
    // The overlay of the variants the paper draws in the same figures.
    PlotJob overlay;
    overlay.description = std::string(set.figures) + ", " + set.example + ", variants overlaid:";
    overlay.arguments = {"--overlay", "--prefix", std::string(set.name) + "-variants",
                         "--paper-figures", set.numbers};
    int count = 0;
    for (const auto& table : reference.at("tables")) {
      if (table.at("id") != set.table) continue;
      for (const auto& column : table.at("columns")) {
        if (!column.contains("paper")) continue;
        for (const auto& run : runs) {
          if (run.table != set.table || run.label != column.at("label")) continue;
          overlay.arguments.insert(overlay.arguments.begin() + count, run.record_file);
          overlay.arguments.push_back("--label");
          overlay.arguments.push_back(run.label);
          overlay.description += (count == 0 ? " " : ", ") + run.label;
          ++count;
        }
      }
    }
    if (count >= 2) jobs.push_back(std::move(overlay));
  }
  return jobs;
}

/// Runs plot_run.py for `job`, drawing into `folder`; the file names it wrote go to job.written.
void run_plot_job(const ReproduceOptions& o, const std::string& folder, PlotJob& job) {
  const std::string script = tool_path(job.script);
  std::string command = shell_quote(o.python);
  command.append(" ").append(shell_quote(script));
  for (const auto& a : job.arguments) command.append(" ").append(shell_quote(a));
  const std::string out =
      job.out_file.empty() ? folder : (fs::path(folder) / job.out_file).string();
  command.append(" --out ").append(shell_quote(out));
  // stderr passes through: errors (and animate_run.py's progress lines) reach the user.
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("--figures: cannot start " + o.python);
  char line[4096];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    std::string path(line);
    while (!path.empty() && (path.back() == '\n' || path.back() == '\r')) path.pop_back();
    if (!path.empty()) job.written.push_back(fs::path(path).filename().string());
  }
  const int status = ::pclose(pipe);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("--figures: " + script + " failed for " + job.description);
  }
}

/// Draws every figure into a temporary folder beside `o.figures` and moves the files in only
/// when all succeeded, so a failure leaves no partial figure folder.
void draw_figures(const ReproduceOptions& o, std::vector<PlotJob>& jobs) {
  const fs::path target(o.figures);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent);
  const fs::path temporary =
      parent / ("." + target.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(temporary);
  fs::create_directories(temporary);
  try {
    mpc::parallel_for(static_cast<int>(jobs.size()), o.threads,
                      [&](int k) { run_plot_job(o, temporary.string(), jobs[k]); });
  } catch (...) {
    fs::remove_all(temporary);
    throw;
  }
  if (!fs::exists(target)) {
    fs::rename(temporary, target);
    return;
  }
  for (const auto& entry : fs::directory_iterator(temporary)) {
    fs::rename(entry.path(), target / entry.path().filename());
  }
  fs::remove_all(temporary);
}

/// Refuses, unless --force, to write into a folder that holds run records of another
/// reproduction (other scenario files, from another --data or since changed): the folder's
/// records would no longer all describe the tables of its summary.
void check_records_folder(const ReproduceOptions& o, const nlohmann::json& reference,
                          const std::string& scenarios_dir) {
  std::error_code error;
  if (o.force || !fs::is_directory(o.out, error)) return;
  std::vector<nlohmann::json> flown;
  for (const auto& table : reference.at("tables")) {
    const problems::Scenario scenario =
        problems::read_scenario_file(scenarios_dir + "/" + table.at("scenario").get<std::string>());
    for (const auto& column : table.at("columns")) {
      const std::string variant = column.at("variant");
      nlohmann::json document = problems::to_json(
          variant.empty() ? scenario : problems::scenario_variant(scenario, variant));
      document.erase("seed");  // --seeds flies the same scenarios with other seeds
      flown.push_back(std::move(document));
    }
  }
  for (const auto& entry : fs::directory_iterator(o.out)) {
    if (entry.path().extension() != ".json" || entry.path().filename() == "summary.json") continue;
    check_overwrite(entry.path().string(), "--out", false, [&](const nlohmann::json& existing) {
      if (existing.value("schema", "").rfind("etdmpc.run/", 0) != 0) {
        return std::string("not a run record");
      }
      nlohmann::json scenario = existing.at("scenario");
      scenario.erase("seed");
      const bool ours = std::find(flown.begin(), flown.end(), scenario) != flown.end();
      return ours ? std::string()
                  : "its scenario is none of those of Tables 3-5 in " + scenarios_dir + "/";
    });
  }
}

void reproduce(const ReproduceOptions& o, const CLI::App& command) {
  check_threads(o.threads);
  if (command.count("--python") > 0 && o.figures.empty()) {
    warn_no_effect("--python", "without --figures");
  }
  if (!o.figures.empty()) check_figure_tools(o);
  check_output_folder(o.out, "--out");
  check_output_file(o.out + "/summary.json", "--out");
  bench::ReproductionOptions options;
  const std::string data = o.data.empty() ? resource_path("data") : o.data;
  options.scenarios_dir = data + "/scenarios";
  options.reference_file = data + "/reference/paper-tables.json";
  options.out_dir = o.out;
  if (!o.seeds.empty()) options.seeds = bench::parse_seed_list(o.seeds, "--seeds");
  options.threads = o.threads;
  options.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  const nlohmann::json reference = read_json_file(options.reference_file);
  check_records_folder(o, reference, options.scenarios_dir);
  std::cerr << "etdmpc reproduce: flying the runs of Tables 3-5 (" << o.threads
            << " at a time); records go to " << o.out << "/\n";
  const auto runs = bench::reproduce_paper(options, reference);
  std::cout << bench::format_tables(runs, reference);
  const std::string summary = o.out + "/summary.json";
  write_file_atomically(summary, bench::reproduction_summary(runs, reference).dump(1) + "\n");
  std::cout << "\nsummary: " << summary << '\n';
  if (o.figures.empty()) return;
  std::vector<PlotJob> jobs = plot_jobs(runs, reference);
  std::cerr << "etdmpc reproduce: drawing the paper's figures and the examples' animations ("
            << jobs.size() << " jobs) with " << plot_script() << " and "
            << tool_path("animate_run.py") << '\n';
  draw_figures(o, jobs);
  std::cout << "\nfigures in " << o.figures << "/ (figN_*: cf. the paper's Fig. N):\n";
  for (const PlotJob& job : jobs) {
    std::cout << "  " << job.description << '\n';
    for (const auto& name : job.written) std::cout << "    " << name << '\n';
  }
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  static ReproduceOptions options;
  auto* cmd = app.add_subcommand(
      "reproduce",
      "Fly every variant of the paper's Tables 3-5 (plus baselines) and print the "
      "tables beside the paper's numbers; --figures also draws Figs. 11-24");
  cmd->add_option("--out", options.out,
                  "Folder for the run records and summary.json (a folder holding records of "
                  "other scenarios is refused unless --force)")
      ->capture_default_str();
  cmd->add_flag("--force", options.force,
                "Write into --out even when it holds records of other scenarios");
  cmd->add_option("--data", options.data,
                  "The data folder (scenarios/, reference/); default: the shipped data, found "
                  "beside the program wherever it is run from");
  cmd->add_option("--seeds", options.seeds,
                  "Fly every run once per seed, e.g. 1-10 or 1,4,9, and show each number as "
                  "median [min-max] over them (default: each scenario's own seed)");
  cmd->add_option("--threads", options.threads, "Runs flown (and figure sets drawn) in parallel")
      ->capture_default_str();
  cmd->add_option(
      "--figures", options.figures,
      "Also draw the paper's figures into this folder (tools/plot_run.py; Python 3 with "
      "matplotlib, checked before flying): Example 1 eO=20 ep=30 -> Figs. 11-15 (tracks, "
      "centroid error, pairwise, events and cost, controls and states), Example 2 dk=1 -> "
      "Figs. 16-20, Example 3 d_safe=1200 -> Figs. 21-24, as figN_exampleK_KIND.png; and the "
      "variants each of those figures overlays in the paper (Example 1: traditional, eO=20 "
      "ep=30, eO=40 ep=50; Example 2: traditional, dk=1, dk=3; Example 3: d_safe=1200, 1800) "
      "as figN_exampleK-variants_KIND.png; and an animation of each of those three "
      "event-triggered flights as exampleK_flight.gif (tools/animate_run.py: 800 x 600, "
      "10 frames per second, 10 s of flight per second)");
  cmd->add_option("--python", options.python, "Python 3 interpreter for --figures")
      ->capture_default_str();
  cmd->callback([cmd] { reproduce(options, *cmd); });
}

}  // namespace etdmpc::apps
