#pragma once
// The resumable store of a study's cells: a JSON Lines file, one line per finished cell, that a
// rerun of the same study reads back to skip what is done. A study that measures a grid of cells
// (the PSO sweep, and any later one) keeps its results here; the lines are its own, and the store
// only relies on three fields that every line carries:
//   {"schema": "<the study's line schema, e.g. etdmpc.sweep/1>",
//    "spec": {"digest": "<spec_digest of the study's spec>", ...}, "cell": <index>, ...}
// The rules that make a run killed at any moment safe to rerun:
// - a line is appended with one write and an fsync, so a finished cell is on disk and a run
//   never leaves a partial line behind unless it is killed mid-write;
// - a torn last line (no newline: the cell that was being written) is detected, and cut off the
//   file before new lines are appended;
// - every line must carry the store's schema and digest: a line from another spec (the grid
//   changed, or --out names another study's file) is refused, not silently mixed in;
// - a cell appears at most once.
// Shards (i/K) split the cells of one study between jobs, each with its own file;
// merge_cell_files joins those files.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace etdmpc::bench {

/// A stable digest of a spec's canonical JSON (FNV-1a's scheme over its dump, 16 hex digits):
/// the same on every compiler and run, unlike std::hash.
std::string spec_digest(const nlohmann::json& canonical);

/// The "cell" index of a line.
int cell_index(const nlohmann::json& line);

/// Throws InputError at `where` unless `line` has the fields of `shape`, each of its type. A
/// shape is a JSON object whose values are type names ("number", "integer", "string",
/// "boolean", "object", "array", "any"; a trailing "?" also allows null) or nested shapes (an
/// object; with "?": true it may be null). Fields a shape does not name are not checked. A study
/// passes the shape of the fields its summary reads, so a line that parses but was edited (or
/// written by another version) is refused with its file and line, never read half-way.
void check_line_shape(const nlohmann::json& line, const nlohmann::json& shape,
                      const std::string& where);

class CellStore {
 public:
  /// The store in `path` for lines of `schema` written for the spec with `digest`, whose cells
  /// are 0 .. cell_count - 1, each line with the fields of `shape` (check_line_shape; null: no
  /// fields checked beyond schema, digest and cell).
  CellStore(std::string path, std::string schema, std::string digest, int cell_count,
            nlohmann::json shape = nullptr);

  const std::string& path() const { return path_; }

  /// A study's account of what differs in a line of another spec (e.g. "grid changed"), added
  /// to the refusal's one line; "" adds nothing.
  void explain_other_specs(std::function<std::string(const nlohmann::json& line)> explain) {
    explain_ = std::move(explain);
  }

  /// The lines of the cells already in the file, in file order (none when there is no file).
  /// A torn last line is left out and, when `repair` is set, cut off the file. Throws InputError
  /// naming file:line for a line that is not JSON, not of this schema, from another spec, of
  /// another shape or of a cell outside 0 .. cell_count - 1, and for a cell that appears twice.
  std::vector<nlohmann::json> read(bool repair) const;

  /// Appends one line (which must carry the store's schema, digest and a cell index) and fsyncs.
  /// Creates the file and its folder when missing. Throws std::runtime_error when the line
  /// cannot be written, having cut off whatever part of it reached the file.
  void append(const nlohmann::json& line) const;

 private:
  std::string path_;
  std::string schema_;
  std::string digest_;
  int cell_count_;
  nlohmann::json shape_;
  std::function<std::string(const nlohmann::json& line)> explain_;
};

/// Measures the cells `todo` (indices into the study's cells) on `threads` threads, each finished
/// line given its "provenance" (cell_provenance, bench/machine_info.hpp: where and how it ran),
/// appended to `store` at once (one at a time, under a lock) and handed to `finished` (also
/// under the lock, e.g. for a progress line). The first exception stops the others from taking
/// new cells and is rethrown once every thread is done; the lines finished before it are kept.
void measure_cells(const CellStore& store, const std::vector<int>& todo, int threads,
                   const std::function<nlohmann::json(int)>& measure,
                   const std::function<void(int cell, const nlohmann::json& line)>& finished);

/// "i/K" with 0 <= i < K: the cells with index % K == i.
struct Shard {
  int index = 0;
  int count = 1;
  bool contains(int cell) const { return cell % count == index; }
};
/// Throws InputError at "--shard" unless `text` is i/K with 0 <= i < K.
Shard parse_shard(const std::string& text);

/// Joins the files of a study's shards: their lines sorted by cell. Every line must be of
/// `schema` and `shape` and carry the same digest, no cell may appear twice or lie outside the
/// study (its spec block's "cells", where the lines carry one), and no file may end in a torn
/// line (its shard is unfinished). Throws InputError naming the file (and line) otherwise.
std::vector<nlohmann::json> merge_cell_files(const std::vector<std::string>& files,
                                             const std::string& schema,
                                             const nlohmann::json& shape = nullptr);

}  // namespace etdmpc::bench
