// etdmpc reproduce: flies every variant of the paper's Tables 3-5 and prints them beside the
// paper's numbers.
#include <iostream>

#include "apps/cli_support.hpp"
#include "bench/reproduction.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::apps {
namespace {

struct ReproduceOptions {
  std::string out = "results/reproduce";
  std::string data = "data";
  int threads = 2;
};

void reproduce(const ReproduceOptions& o) {
  if (o.threads < 1) throw InputError("--threads", "expected a whole number >= 1");
  bench::ReproductionOptions options;
  options.scenarios_dir = o.data + "/scenarios";
  options.reference_file = o.data + "/reference/paper-tables.json";
  options.out_dir = o.out;
  options.threads = o.threads;
  options.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  const nlohmann::json reference = read_json_file(options.reference_file);
  std::cerr << "etdmpc reproduce: flying the runs of Tables 3-5 (" << o.threads
            << " at a time); records go to " << o.out << "/\n";
  const auto runs = bench::reproduce_paper(options, reference);
  std::cout << bench::format_tables(runs, reference);
  const std::string summary = o.out + "/summary.json";
  write_file_atomically(summary, bench::reproduction_summary(runs, reference).dump(1) + "\n");
  std::cout << "\nsummary: " << summary << '\n';
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  static ReproduceOptions options;
  auto* cmd = app.add_subcommand(
      "reproduce",
      "Fly every variant of the paper's Tables 3-5 (plus baselines) and print the "
      "tables beside the paper's numbers");
  cmd->add_option("--out", options.out, "Folder for the run records and summary.json")
      ->capture_default_str();
  cmd->add_option("--data", options.data, "The data folder (scenarios/, reference/)")
      ->capture_default_str();
  cmd->add_option("--threads", options.threads, "Runs flown in parallel")->capture_default_str();
  cmd->callback([] { reproduce(options); });
}

}  // namespace etdmpc::apps
