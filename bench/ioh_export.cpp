#include "bench/ioh_export.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "bench/csv_export.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;

std::string value_text(double value, int digits) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "Inf" : "-Inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%+.*e", digits, value);
  return buffer;
}

/// The lines of one run: (evaluations, best so far), ending at its last evaluation.
std::vector<std::pair<std::int64_t, double>> run_lines(const IohRun& run) {
  std::vector<std::pair<std::int64_t, double>> lines = run.best_so_far;
  if (lines.empty()) {
    lines.emplace_back(run.final_evaluations, HUGE_VAL);
  } else if (lines.back().first < run.final_evaluations) {
    lines.emplace_back(run.final_evaluations, lines.back().second);
  }
  return lines;
}

// Built by appending: GCC 12 at -O3 warns (-Wrestrict, a false positive) on "literal" + a
// temporary std::string.
std::string function_stem(const IohFunction& f) {
  std::string stem = "f";
  stem += std::to_string(f.id);
  stem += '_';
  stem += ioh_file_name(f.name);
  return stem;
}

std::string dat_path(const IohFunction& f) {
  std::string path = "data_";
  path += function_stem(f);
  path += "/IOHprofiler_f";
  path += std::to_string(f.id);
  path += "_DIM";
  path += std::to_string(f.dimension);
  path += ".dat";
  return path;
}

std::string info_name(const IohFunction& f) {
  std::string name = "IOHprofiler_";
  name += function_stem(f);
  name += ".info";
  return name;
}

/// Single quotes delimit the .info values: any in the text become double quotes.
std::string info_value(std::string text) {
  for (char& ch : text) {
    if (ch == '\'') ch = '"';
  }
  return "'" + text + "'";
}

void write_plain(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::string message = "cannot write ";
    message += path.string();
    throw std::runtime_error(message);
  }
}

}  // namespace

std::string ioh_file_name(const std::string& text) {
  std::string out = text;
  for (char& ch : out) {
    const bool keep = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                      (ch >= '0' && ch <= '9') || ch == '-' || ch == '.';
    if (!keep) ch = '_';
  }
  return out;
}

std::string ioh_info_text(const IohAlgorithm& algorithm, const IohFunction& function,
                          const std::string& suite) {
  std::ostringstream out;
  out << "suite = " << info_value(suite) << ", funcId = " << function.id
      << ", funcName = " << info_value(function.name) << ", DIM = " << function.dimension
      << ", maximization = 'F', algId = " << info_value(algorithm.label) << "\n%\n"
      << dat_path(function);
  for (const IohRun& run : function.runs) {
    const auto lines = run_lines(run);
    out << ", 1:" << lines.back().first << "|" << value_text(lines.back().second, 5);
  }
  out << "\n";
  return out.str();
}

std::string ioh_dat_text(const IohFunction& function) {
  std::ostringstream out;
  for (const IohRun& run : function.runs) {
    out << "\"function evaluation\" \"current f(x)\" \"best-so-far f(x)\"\n";
    for (const auto& [evaluations, value] : run_lines(run)) {
      // Only improvements are recorded: the current value is the best so far.
      out << evaluations << " " << value_text(value, 10) << " " << value_text(value, 10) << "\n";
    }
  }
  return out.str();
}

std::string ioh_long_csv(const std::vector<IohAlgorithm>& algorithms) {
  std::vector<CsvRow> rows;
  for (const IohAlgorithm& a : algorithms) {
    for (const IohFunction& f : a.functions) {
      for (std::size_t r = 0; r < f.runs.size(); ++r) {
        for (const auto& [evaluations, value] : run_lines(f.runs[r])) {
          rows.push_back({{"evaluation", std::to_string(evaluations)},
                          {"best_so_far", value_text(value, 10)},
                          {"function_id", std::to_string(f.id)},
                          {"function_name", f.name},
                          {"algorithm_id", a.label},
                          {"dimension", std::to_string(f.dimension)},
                          {"run_id", std::to_string(r + 1)},
                          {"seed", std::to_string(f.runs[r].seed)}});
        }
      }
    }
  }
  return csv_text(rows);
}

std::vector<std::string> write_ioh_folder(const std::vector<IohAlgorithm>& algorithms,
                                          const std::string& dir, const std::string& suite) {
  const fs::path target(dir);
  std::string tag = ".tmp-";
  tag += std::to_string(::getpid());
  const fs::path staging = target.string() + tag, old = target.string() + ".old" + tag;
  fs::remove_all(staging);
  std::vector<std::string> folders;
  std::set<std::string> used;
  for (const IohAlgorithm& a : algorithms) {
    std::string folder = ioh_file_name(a.label);
    for (int k = 2; !used.insert(folder).second; ++k) {
      folder = ioh_file_name(a.label);
      folder += '-';
      folder += std::to_string(k);
    }
    folders.push_back(folder);
    for (const IohFunction& f : a.functions) {
      write_plain(staging / folder / info_name(f), ioh_info_text(a, f, suite));
      write_plain(staging / folder / dat_path(f), ioh_dat_text(f));
    }
  }
  fs::create_directories(staging);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const bool had_old = fs::exists(target);
  if (had_old) fs::rename(target, old);
  fs::rename(staging, target);
  if (had_old) fs::remove_all(old);
  return folders;
}

}  // namespace etdmpc::bench
