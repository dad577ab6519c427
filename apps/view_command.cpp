// etdmpc view RECORD [--out FILE.html]: a run record as one self-contained HTML page that
// replays the flight (bench/replay_view.hpp, docs/viewer.md).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "apps/cli_support.hpp"
#include "apps/report_support.hpp"
#include "bench/replay_view.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/number_text.hpp"

namespace etdmpc::apps {
namespace {

struct ViewCommandOptions {
  std::string record;
  std::string out;
  std::string data;  ///< --data: the replay's data as JSON (then the page only with --out)
  bool force = false;
};

/// Refuses (InputError at --out) to replace a file that is not a replay of a record of this
/// name, unless --force: a view is cheap to write again, anything else may not be.
void check_view_file(const std::string& out, const std::string& record, bool force) {
  check_output_file(out, "--out");  // a folder, a device or an unwritable place
  std::error_code error;
  if (force || !std::filesystem::exists(out, error)) return;
  std::ifstream in(out, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.find("<meta name=\"generator\" content=\"etdmpc view\">") != std::string::npos &&
      head.find(record_meta(record)) != std::string::npos) {
    return;
  }
  throw InputError("--out", out + " is not a replay of " +
                                std::filesystem::path(record).filename().string() +
                                "; give another --out, or --force to replace it");
}

/// Refuses (InputError at --data) to replace a file that is not the replay data of a record of
/// this name, unless --force.
void check_data_file(const std::string& out, const std::string& record, bool force) {
  check_output_file(out, "--data");
  std::error_code error;
  if (force || !std::filesystem::exists(out, error)) return;
  std::ifstream in(out, std::ios::binary);
  const nlohmann::json held = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  const std::string name = std::filesystem::path(record).filename().string();
  if (held.is_object() && held.value("schema", "") == bench::kReplaySchema &&
      held.value("source", "") == name) {
    return;
  }
  throw InputError("--data", out + " is not the replay data of " + name +
                                 "; give another --data, or --force to replace it");
}

void view(const ViewCommandOptions& o) {
  const bool page_wanted = o.data.empty() || !o.out.empty();
  const std::string out = page_wanted ? output_file(o.out, o.record + ".html") : "";
  if (page_wanted) check_view_file(out, o.record, o.force);
  if (!o.data.empty()) check_data_file(o.data, o.record, o.force);
  const nlohmann::json record = bench::read_run_record(o.record);
  const nlohmann::json data = bench::replay_data(record, o.record);
  if (!o.data.empty()) {
    print_warnings();
    write_file_atomically(o.data, data.dump() + "\n");
    std::cout << o.data << ": replay data (" << bench::kReplaySchema << ") of "
              << data.at("ids").size() << " UAV(s) over " << data.at("times").size()
              << " instants\n";
    if (!page_wanted) return;
  }
  const std::string html = replay_html(o.record, data);
  print_warnings();
  write_file_atomically(out, html);  // a temporary renamed into place: never half a page
  std::cout << out << ": replay of " << data.at("ids").size() << " UAV(s) over "
            << data.at("times").size() << " instants ("
            << number_text(static_cast<double>(html.size()) / 1e6) << " MB)\n";
}

}  // namespace

void add_view_command(CLI::App& app) {
  static ViewCommandOptions options;
  auto* cmd = app.add_subcommand(
      "view",
      "Write a run record as one self-contained HTML page that replays the flight in a browser, "
      "offline: the map (zones with R and d_safe, the reference, each UAV's trail, heading, "
      "planned slot and links, markers where solves fired, escape turns, deferred decisions and "
      "faults) and the formation errors, solves, zone clearance and separation per instant under "
      "it, on one time cursor");
  cmd->footer(
      "Controls: play/pause (space), the time slider or a click on the charts (seek), "
      "left/right (one update period), speed, follow the formation or one UAV, wheel to zoom, "
      "drag to pan. The page holds the record's data and needs no network "
      "(docs/viewer.md: what is drawn from which field, and window.etdmpcView for scripts).\n"
      "Reads any etdmpc.run/2 (or /1) record: etdmpc run --out, reproduce, scale --records, "
      "suite --records.\n"
      "Examples:\n"
      "  etdmpc view results/paper-example-3-event.json          (writes ...-event.json.html)\n"
      "  etdmpc view run.json --out replays/                      (replays/run.json.html)");
  cmd->add_option("RECORD", options.record, "Run record (etdmpc.run/2) to replay")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", options.out,
                  "The HTML file (default: beside the record, <RECORD>.html; a folder: that name "
                  "inside it); a file that is not a replay of a record of the same name is "
                  "refused unless --force");
  cmd->add_option("--data", options.data,
                  "Also write what the page draws as JSON (etdmpc.view/1: per UAV and instant the "
                  "position, heading and planned slot, and the series; docs/viewer.md) to this "
                  "file, e.g. for tools/animate_run.py --view-data; with --data the page is "
                  "written only when --out is given too");
  cmd->add_flag("--force", options.force, "Replace --out (and --data) whatever they hold");
  cmd->callback([] { view(options); });
}

}  // namespace etdmpc::apps
