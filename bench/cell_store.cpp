#include "bench/cell_store.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <unistd.h>

#include "bench/machine_info.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// A JSONL file's complete lines, and where its torn last line starts (-1: none).
struct JsonLines {
  std::vector<std::string> lines;
  std::int64_t torn_at = -1;
};

JsonLines read_lines(const std::string& path) {
  if (fs::is_directory(path)) throw InputError(path, "is a folder; expected a cells file (.jsonl)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the file; check its permissions");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  JsonLines out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {  // a line is complete only once its newline is written
      out.torn_at = static_cast<std::int64_t>(start);
      break;
    }
    out.lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

bool is_cell_line(const json& line, const std::string& schema) {
  // A json fallback: a "schema" that is not a string makes no cell line, not a type_error.
  if (!line.is_object() || line.value("schema", json()) != schema) return false;
  const auto spec = line.find("spec");
  const auto cell = line.find("cell");
  return spec != line.end() && spec->is_object() && spec->contains("digest") &&
         spec->at("digest").is_string() && cell != line.end() && cell->is_number_integer() &&
         cell->get<std::int64_t>() >= 0 &&
         cell->get<std::int64_t>() <= std::numeric_limits<int>::max();
}

std::string digest_of(const json& line) { return line.at("spec").at("digest").get<std::string>(); }

bool has_type(const json& value, const std::string& type) {
  if (type == "number") return value.is_number();
  if (type == "integer") return value.is_number_integer();
  if (type == "string") return value.is_string();
  if (type == "boolean") return value.is_boolean();
  if (type == "object") return value.is_object();
  if (type == "array") return value.is_array();
  return type == "any";
}

void check_shape_at(const json& value, const json& shape, const std::string& path,
                    const std::string& where) {
  const auto refuse = [&](const std::string& expected) {
    throw InputError(where, "field " + path + ": expected " + expected + ", got " +
                                (value.is_null() ? std::string("null") : value.type_name()) +
                                "; this line was not written by this version of etdmpc, or was "
                                "edited: remove it and rerun to measure that cell again");
  };
  if (shape.is_string()) {
    std::string type = shape.get<std::string>();
    const bool nullable = !type.empty() && type.back() == '?';
    if (nullable) type.pop_back();
    if ((nullable && value.is_null()) || has_type(value, type)) return;
    refuse((type == "integer" ? "an " : "a ") + type + (nullable ? " or null" : ""));
  }
  const bool nullable = shape.contains("?") && shape.at("?") == true;
  if (nullable && value.is_null()) return;
  if (!value.is_object()) refuse(nullable ? "an object or null" : "an object");
  for (const auto& [key, field] : shape.items()) {
    if (key == "?") continue;
    const std::string inner = path.empty() ? key : path + "." + key;
    const auto it = value.find(key);
    if (it == value.end()) {
      throw InputError(where, "field " + inner +
                                  " is missing; this line was not written by this "
                                  "version of etdmpc, or was edited: remove it "
                                  "and rerun to measure that cell again");
    }
    check_shape_at(*it, field, inner, where);
  }
}

/// The line of a cells file at `where` (file:line), checked to be a cell line of `schema`.
json parse_cell_line(const std::string& text, const std::string& where, const std::string& schema) {
  if (!json::accept(text)) {
    throw InputError(where, "not a JSON line; is this an " + schema + " cells file?");
  }
  // Read as every JSON input is: nesting deeper than 200 levels (copying or writing such a line,
  // as `etdmpc merge` does, overflowed the stack) and a key given twice are refused.
  json line = parse_json_text(text, where);
  if (!is_cell_line(line, schema)) throw InputError(where, "not an " + schema + " cell line");
  return line;
}

/// FNV-1a, 64 bits, from the offset basis 1469598103934665603 rather than the standard
/// 14695981039346656037 (a digit short): kept, because every cells file written so far carries
/// digests made from it, and a changed digest would make reruns refuse their own files.
std::string fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace

std::string spec_digest(const json& canonical) { return fnv1a(canonical.dump()); }

int cell_index(const json& line) { return line.at("cell").get<int>(); }

void check_line_shape(const json& line, const json& shape, const std::string& where) {
  if (!shape.is_null()) check_shape_at(line, shape, "", where);
}

CellStore::CellStore(std::string path, std::string schema, std::string digest, int cell_count,
                     json shape)
    : path_(std::move(path)),
      schema_(std::move(schema)),
      digest_(std::move(digest)),
      cell_count_(cell_count),
      shape_(std::move(shape)) {}

std::vector<json> CellStore::read(bool repair) const {
  std::vector<json> lines;
  if (!fs::exists(path_)) return lines;
  const JsonLines text = read_lines(path_);
  std::set<int> seen;
  for (std::size_t k = 0; k < text.lines.size(); ++k) {
    const std::string where = path_ + ":" + std::to_string(k + 1);
    json line = parse_cell_line(text.lines[k], where, schema_);
    if (digest_of(line) != digest_) {
      const std::string why = explain_ ? explain_(line) : std::string();
      throw InputError(where, "written by a different spec (digest " + digest_of(line) +
                                  ", this spec " + digest_ + (why.empty() ? "" : "; " + why) +
                                  "); use another --out or the original spec");
    }
    if (cell_index(line) >= cell_count_) {
      throw InputError(where, "cell " + std::to_string(cell_index(line)) +
                                  " is not a cell of this study (it has " +
                                  std::to_string(cell_count_) + ")");
    }
    if (!seen.insert(cell_index(line)).second) {
      throw InputError(where, "cell " + std::to_string(cell_index(line)) + " appears twice");
    }
    check_line_shape(line, shape_, where);
    lines.push_back(std::move(line));
  }
  // Only once every complete line has passed: a refused file is left as it is.
  if (text.torn_at >= 0 && repair) {
    fs::resize_file(path_, static_cast<std::uintmax_t>(text.torn_at));
  }
  return lines;
}

void CellStore::append(const json& line) const {
  if (!is_cell_line(line, schema_) || digest_of(line) != digest_) {
    throw std::logic_error("CellStore::append: a line without the store's schema (" + schema_ +
                           "), digest (" + digest_ + ") or a cell index");
  }
  if (const fs::path parent = fs::path(path_).parent_path(); !parent.empty()) {
    fs::create_directories(parent);
  }
  const int fd = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
  if (fd < 0) {
    throw std::runtime_error("cannot open " + path_ + " for appending: " + std::strerror(errno));
  }
  // Where the line starts, to cut off a part of it if the write fails half-way: later lines must
  // not be appended to a fragment.
  const off_t start = ::lseek(fd, 0, SEEK_END);
  const std::string text = line.dump() + "\n";
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    // Best effort: should even this fail, the next read reports the fragment as a torn line.
    [[maybe_unused]] const int cut = start >= 0 ? ::ftruncate(fd, start) : 0;
    ::close(fd);
    throw std::runtime_error("cannot " + what + " " + path_ + ": " + reason);
  };
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write to");
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("flush");
  ::close(fd);
}

void measure_cells(const CellStore& store, const std::vector<int>& todo, int threads,
                   const std::function<json(int)>& measure,
                   const std::function<void(int, const json&)>& finished) {
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  auto worker = [&] {
    while (true) {
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      try {
        json line = measure(todo[k]);
        line["provenance"] = cell_provenance(0, 1, threads);
        const std::lock_guard lock(mutex);
        store.append(line);
        if (finished) finished(todo[k], line);
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        next = todo.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(threads, static_cast<int>(todo.size())); ++t) {
    pool.emplace_back(worker);
  }
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    s.index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("index");
    const std::string count = text.substr(slash + 1);
    s.count = std::stoi(count, &used);
    if (used != count.size()) throw std::invalid_argument("count");
  } catch (const std::exception&) {
    throw InputError("--shard", "expected i/K, e.g. 0/4, got \"" + text + "\"");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count) {
    throw InputError("--shard", "expected 0 <= i < K in i/K, got \"" + text + "\"");
  }
  return s;
}

std::vector<json> merge_cell_files(const std::vector<std::string>& files, const std::string& schema,
                                   const json& shape) {
  std::vector<json> merged;
  std::map<int, std::string> origin;  // cell -> file:line
  std::string digest, first_file;
  for (const std::string& file : files) {
    if (!fs::exists(file)) throw InputError(file, "no such file");
    const JsonLines text = read_lines(file);
    if (text.torn_at >= 0) {
      throw InputError(file,
                       "ends in a torn line (a run was killed while writing); rerun that "
                       "shard's command to repair and finish it");
    }
    for (std::size_t k = 0; k < text.lines.size(); ++k) {
      const std::string where = file + ":" + std::to_string(k + 1);
      json line = parse_cell_line(text.lines[k], where, schema);
      const std::string d = digest_of(line);
      if (digest.empty()) {
        digest = d;
        first_file = file;
      } else if (d != digest) {
        throw InputError(where, "from a different spec (digest " + d + ") than " + first_file +
                                    " (digest " + digest + "); shards of one study only");
      }
      const int cell = cell_index(line);
      if (const auto cells = line.at("spec").find("cells"); cells != line.at("spec").end()) {
        if (!cells->is_number_integer() || cell >= cells->get<std::int64_t>()) {
          throw InputError(where, "cell " + std::to_string(cell) +
                                      " is not a cell of its study (spec.cells = " + cells->dump() +
                                      ")");
        }
      }
      if (const auto it = origin.find(cell); it != origin.end()) {
        throw InputError(where, "cell " + std::to_string(cell) + " is also in " + it->second +
                                    "; shards must not overlap");
      }
      origin[cell] = where;
      check_line_shape(line, shape, where);
      merged.push_back(std::move(line));
    }
  }
  std::sort(merged.begin(), merged.end(),
            [](const json& a, const json& b) { return cell_index(a) < cell_index(b); });
  return merged;
}

}  // namespace etdmpc::bench
