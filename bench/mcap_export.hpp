#pragma once
// `etdmpc export RECORD --mcap OUT.mcap`: a run record as an MCAP recording (bench/mcap_writer.hpp)
// that Foxglove, Lichtblick and PlotJuggler open (docs/mcap.md). The record is
// read and worked out by the viewer's reader (bench/replay_view.hpp: the planned slots, the
// errors, clearances and separations with the library's own functions), and each update instant
// becomes one message on each per-instant topic, JSON-encoded with Foxglove's published JSON
// schemas:
//   /uavs       foxglove.SceneUpdate   one arrow per UAV at its position along its heading,
//                                      coloured by what it did at the instant
//   /slots      foxglove.SceneUpdate   each UAV's planned slot and a line from the UAV to it
//   /poses      foxglove.PosesInFrame  every UAV's pose (the record's positions, in id order)
//   /metrics    etdmpc.Metrics         the viewer's series: errors, thresholds, solves per
//                                      instant by condition, zone clearance, separation
// and, once at the first instant, the scene that does not move:
//   /zones      foxglove.SceneUpdate   each zone's disc of radius R and its ring at d_safe
//   /reference  foxglove.SceneUpdate   the reference path over the whole flight
// Two Metadata records say where it came from: "etdmpc.export" {"record": the record's file
// name} and "etdmpc.flight" (scenario, controller, trigger, seed, schema of the record).
// Timestamps: log_time = publish_time = the instant's flight time in nanoseconds (the record
// has no wall-clock time of its own; the flight starts at 0).
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace etdmpc::bench {

/// The frame every message is drawn in: the scenario's x-y plane, z up, metres.
inline constexpr const char* kMcapFrame = "world";

/// What export_mcap wrote.
struct McapExport {
  std::string bytes;                              ///< the whole file
  std::map<std::string, std::uint64_t> messages;  ///< per topic
  std::size_t uavs = 0, instants = 0;
};

/// The bytes of the "etdmpc.export" Metadata record of a recording of `record_file` (its file
/// name): what tells an export of a record of this name from any other file.
std::string mcap_source_marker(const std::string& record_file);

/// A flight time in seconds as an MCAP timestamp in nanoseconds, to the nearest. Throws
/// InputError at `path` for a time below 0 or past 1.8e10 s (2^64 ns is 584 years).
std::uint64_t flight_time_ns(double seconds, const std::string& path);

/// The recording of `data`, the replay data replay_data() worked out of a record (schema
/// etdmpc.view/1); `file` names the record in errors.
McapExport mcap_from_replay(const nlohmann::json& data, const std::string& file);

/// Reads `file` as a run record (read_run_record, replay_data: InputError naming the file and
/// the field for anything else) and returns its recording.
McapExport export_mcap(const std::string& file);

}  // namespace etdmpc::bench
