// etdmpc generate: writes a generated formation scenario (problems/scenario_generator.hpp).
#include <charconv>
#include <iostream>
#include <stdexcept>
#include <string>

#include "apps/cli_support.hpp"
#include "bench/study_spec.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "mpc/closed_loop.hpp"
#include "mpc/flight_size.hpp"
#include "problems/scenario_generator.hpp"

namespace etdmpc::apps {
namespace {

// Numbers are taken as text and converted here, so that a malformed one gets the same one-line
// "--flag: ..." error as a value out of range.
struct GenerateArguments {
  std::string agents;
  std::string formation;
  std::string topology;
  std::string zones = "0";
  std::string zone_placement = "on-track";
  std::string reference = "straight";
  std::string offsets_frame = "world";
  std::string seed = "1";
  std::string spacing;
  std::string scatter;
  std::string out;
  bool force = false;
};

template <typename T>
T parse_number(const std::string& text, const std::string& flag, const char* expected) {
  T value{};
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, error] = std::from_chars(first, last, value);
  if (text.empty() || error != std::errc() || end != last) {
    throw InputError(flag, std::string("\"") + text + "\" is not " + expected);
  }
  return value;
}

void generate(const GenerateArguments& a, const CLI::App& command) {
  problems::GeneratorOptions o;
  o.agents = parse_number<int>(a.agents, "--agents", "a whole number >= 2");
  o.formation = a.formation;
  o.topology = a.topology;
  o.zones = parse_number<int>(a.zones, "--zones", "a whole number >= 0");
  o.zone_placement = a.zone_placement;
  o.reference = a.reference;
  o.offsets_frame = a.offsets_frame;
  o.seed = bench::parse_seed(a.seed, "--seed");
  if (!a.spacing.empty()) o.spacing = parse_number<double>(a.spacing, "--spacing", "a number (m)");
  if (!a.scatter.empty()) o.scatter = parse_number<double>(a.scatter, "--scatter", "a number (m)");
  if (command.count("--zone-placement") > 0 && o.zones == 0) {
    warn_no_effect("--zone-placement", "without zones (--zones 0)");
  }
  const nlohmann::json document = problems::generate_scenario(o);
  // Read it back, controller, trigger and solver included, before anything is written: a
  // generated file that `etdmpc run` would refuse is a bug here, not bad input (exit code 1) --
  // unless it is too big to fly (too many UAVs on too long a chain), which the options chose.
  try {
    const problems::Scenario scenario = problems::scenario_from_json(document);
    try {
      mpc::closed_loop_options(scenario);
    } catch (const InputError& e) {
      if (mpc::flight_size(scenario).total_bytes() <= mpc::kFlightMemoryLimit) throw;
      throw InputError("--agents", "the generated " + document.at("name").get<std::string>() +
                                       " cannot be flown: " + e.reason());
    }
  } catch (const InputError& e) {
    if (e.path() == "--agents") throw;
    throw std::logic_error(std::string("generated scenario does not validate (a bug): ") +
                           e.what());
  }
  // The default names the file after the scenario, so formations or topologies never overwrite
  // each other's files.
  const std::string out =
      output_file(a.out, "results/" + document.at("name").get<std::string>() + ".json");
  // The name does not hold every option (the seed, the spacing, ...): another scenario in its
  // place is refused rather than replaced. The generator is deterministic, so the same options
  // give the same file and rewriting it is harmless.
  check_overwrite(out, "--out", a.force, [&](const nlohmann::json& existing) {
    return json_difference("its scenario", existing, document);
  });
  print_warnings();
  write_file_atomically(out, document.dump(1) + "\n");
  std::cout << out << '\n';
}

}  // namespace

void add_generate_command(CLI::App& app) {
  static GenerateArguments arguments;
  auto* cmd = app.add_subcommand(
      "generate",
      "Write a generated formation scenario: N UAVs in a formation on a topology, initial states "
      "scattered around the slots, a reference along +x (straight, or with a 60-degree turn), "
      "optional no-fly zones on or beside the UAVs' tracks (every choice: "
      "problems/scenario_generator.hpp)");
  cmd->add_option("--agents", arguments.agents, "Number of UAVs N (>= 2)")->required();
  cmd->add_option("--formation", arguments.formation,
                  "wedge | line | grid | ring | hexagon (the ring of 6)")
      ->required();
  cmd->add_option("--topology", arguments.topology,
                  "line | ring | knn:K (each UAV linked to its K nearest slots) | complete")
      ->required();
  cmd->add_option(
      "--zones", arguments.zones,
      "Number of no-fly zones on UAVs' tracks, 5-12 km ahead of the formation (default 0)");
  cmd->add_option("--zone-placement", arguments.zone_placement,
                  "on-track (centred on a UAV's nominal track; the formation must split or detour) "
                  "| on-route (centre anywhere within +-(R + W/2) of the middle of the formation's "
                  "width W) | beside (beside its outermost track, edge 150-400 m out; default "
                  "on-track)");
  cmd->add_option(
      "--reference", arguments.reference,
      "straight (along +x at 150 m/s; default) | turning (the same, then from 45 s a "
      "left turn of up to 60 degrees at a rate the formation's airspeed margin allows)");
  cmd->add_option("--offsets-frame", arguments.offsets_frame,
                  "world (the formation keeps its orientation; default) | path (the formation "
                  "turns with the reference)");
  cmd->add_option("--seed", arguments.seed,
                  "Seed of the initial states and zones, and the scenario's run seed (default 1)");
  cmd->add_option("--spacing", arguments.spacing,
                  "Distance between neighbouring slots, m (default 1000)");
  cmd->add_option(
      "--scatter", arguments.scatter,
      "Initial positions: slot + uniform noise within +-scatter m per axis (default 300)");
  cmd->add_option("--out", arguments.out,
                  "Scenario file (default results/<scenario name>.json, e.g. "
                  "results/generated-wedge-10-knn3.json; a folder: that name inside it); another "
                  "scenario there is refused "
                  "unless --force");
  cmd->add_flag("--force", arguments.force, "Replace --out even when it holds another scenario");
  cmd->callback([cmd] { generate(arguments, *cmd); });
}

}  // namespace etdmpc::apps
