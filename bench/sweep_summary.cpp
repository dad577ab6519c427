#include "bench/sweep_summary.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "bench/cell_store.hpp"
#include "common/input_error.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;
constexpr const char* kSummarySchema = "etdmpc.sweep-summary/1";

/// The library field the summary ranks cells by: the spec block's "gap".
std::string gap_key(const json& spec_block) {
  return spec_block.value("gap", std::string("relative")) == "normalised" ? "median_normalised_gap"
                                                                          : "median_gap";
}

/// Non-dominated cells of (median seconds, median gap), both minimised, sorted by seconds.
std::vector<int> pareto_front(const std::vector<json>& cells, const std::string& key) {
  std::vector<int> front;
  for (const json& a : cells) {
    const json& la = a.at("library");
    if (la.is_null() || la.at(key).is_null()) continue;
    const double ta = la.at("median_seconds"), ga = la.at(key);
    bool dominated = false;
    for (const json& b : cells) {
      const json& lb = b.at("library");
      if (&a == &b || lb.is_null() || lb.at(key).is_null()) continue;
      const double tb = lb.at("median_seconds"), gb = lb.at(key);
      if (tb <= ta && gb <= ga && (tb < ta || gb < ga)) dominated = true;
    }
    if (!dominated) front.push_back(cell_index(a));
  }
  std::map<int, double> seconds;
  for (const json& c : cells) {
    if (!c.at("library").is_null()) seconds[cell_index(c)] = c.at("library").at("median_seconds");
  }
  std::sort(front.begin(), front.end(), [&](int x, int y) { return seconds[x] < seconds[y]; });
  return front;
}

/// The PSO settings of the paper's examples (M = 40, NIT = 100, the PSO's default w, c1, c2):
/// the cell the tables and the figure mark, wherever it lies.
json paper_cell(const std::vector<json>& lines) {
  const json paper = PsoCell{}.settings_json();
  for (const json& c : lines) {
    const json& s = c.at("settings");
    bool same = true;
    for (const char* key : {"particles", "iterations", "inertia", "cognitive", "social"}) {
      same = same && s.at(key).get<double>() == paper.at(key).get<double>();
    }
    if (same) return cell_index(c);
  }
  return nullptr;
}

/// The errors a named loop is judged by, each against its threshold.
constexpr std::array<std::pair<const char*, const char*>, 4> kJudgedErrors = {{
    {"median_centroid_error_m", "centroid_m"},
    {"median_pairwise_error_m", "pairwise_m"},
    {"worst_centroid_error_m", "centroid_m"},
    {"worst_pairwise_error_m", "pairwise_m"},
}};

/// The largest ratio of a named loop's errors to its thresholds (<= 1: the loop holds), and
/// which error it is.
std::pair<double, const char*> worst_ratio(const json& part, const json& thresholds) {
  std::pair<double, const char*> worst = {-1.0, kJudgedErrors[0].first};
  for (const auto& [error, limit] : kJudgedErrors) {
    const double r = part.at(error).get<double>() / thresholds.at(limit).get<double>();
    if (r > worst.first) worst = {r, error};
  }
  return worst;
}

json summary_of(const json& spec_block, std::vector<json> lines) {
  std::sort(lines.begin(), lines.end(),
            [](const json& a, const json& b) { return cell_index(a) < cell_index(b); });
  const double tolerance = spec_block.at("gap_tolerance");
  const std::string key = gap_key(spec_block);
  const bool named = spec_block.contains("loops");
  const double centroid_limit =
      named ? 0.0 : spec_block.at("thresholds").at("centroid_m").get<double>();
  const double pairwise_limit =
      named ? 0.0 : spec_block.at("thresholds").at("pairwise_m").get<double>();
  const auto within_gap = [&](const json& c) {
    const json& lib = c.at("library");
    return !lib.is_null() && !lib.at(key).is_null() && lib.at(key).get<double>() <= tolerance;
  };
  // The fewest evaluations per solve, then the smaller gap (none: last).
  const auto rank = [&](const json& x) {
    const json& lib = x.at("library");
    const double gap = lib.is_null() || lib.at(key).is_null()
                           ? std::numeric_limits<double>::infinity()
                           : lib.at(key).get<double>();
    return std::make_pair(x.at("evaluations_per_solve").get<std::int64_t>(), gap);
  };
  const auto cheapest_where = [&](const std::function<bool(const json&)>& meets) -> json {
    const json* best = nullptr;
    for (const json& c : lines) {
      if (meets(c) && (best == nullptr || rank(c) < rank(*best))) best = &c;
    }
    return best ? json(cell_index(*best)) : json(nullptr);
  };
  // The cheapest cell meeting the criteria (the one-object form's: its median errors).
  auto cheapest = [&](bool need_closed_loop) -> json {
    return cheapest_where([&](const json& c) {
      if (!within_gap(c)) return false;
      if (!need_closed_loop || named) return true;
      const json& loop = c.at("closed_loop");
      return !loop.is_null() &&
             loop.at("median_centroid_error_m").get<double>() <= centroid_limit &&
             loop.at("median_pairwise_error_m").get<double>() <= pairwise_limit;
    });
  };
  std::set<int> present;
  for (const json& c : lines) present.insert(cell_index(c));
  json missing = json::array();
  for (int k = 0; k < spec_block.at("cells").get<int>(); ++k) {
    if (!present.count(k)) missing.push_back(k);
  }
  const std::vector<int> front = pareto_front(lines, key);
  if (named) {
    // Each named loop's compromise: within the gap tolerance, and its median and worst errors
    // over the seeds within its thresholds.
    const json& loops = spec_block.at("loops");
    const auto holds = [&](const json& c, std::size_t k) {
      return worst_ratio(c.at("closed_loops").at(k), loops.at(k).at("thresholds")).first <= 1.0;
    };
    json per_loop = json::array();
    for (std::size_t k = 0; k < loops.size(); ++k) {
      json entry = loops.at(k);
      entry["judged_by"] = "median and worst over the seeds";
      entry["compromise"] =
          cheapest_where([&](const json& c) { return within_gap(c) && holds(c, k); });
      entry["compromise_loop_only"] = cheapest_where([&](const json& c) { return holds(c, k); });
      entry["reason"] = nullptr;
      if (entry.at("compromise").is_null()) {
        // Why none: no cell within the gap tolerance, or the closest of those that are (by the
        // largest ratio of an error to its threshold), with the error that decided.
        const json* closest = nullptr;
        std::pair<double, const char*> closest_ratio = {0.0, ""};
        for (const json& c : lines) {
          if (!within_gap(c)) continue;
          const auto r = worst_ratio(c.at("closed_loops").at(k), loops.at(k).at("thresholds"));
          if (closest == nullptr || r.first < closest_ratio.first) {
            closest = &c;
            closest_ratio = r;
          }
        }
        if (closest == nullptr) {
          entry["reason"] = {{"cause", "library_gap"}, {"gap_tolerance", tolerance}};
        } else {
          const json& part = closest->at("closed_loops").at(k);
          json reason = {{"cause", closest_ratio.second},
                         {"closest_cell", cell_index(*closest)},
                         {"ratio", closest_ratio.first}};
          for (const auto& [error, limit] : kJudgedErrors) reason[error] = part.at(error);
          entry["reason"] = reason;
        }
      }
      per_loop.push_back(entry);
    }
    return {{"schema", kSummarySchema},
            {"name", spec_block.at("name")},
            {"digest", spec_block.at("digest")},
            {"gap", key == "median_gap" ? "relative" : "normalised"},
            {"gap_tolerance", tolerance},
            {"thresholds", nullptr},
            {"cells", lines},
            {"missing_cells", missing},
            {"pareto_front", front},
            {"paper_cell", paper_cell(lines)},
            {"loops", per_loop},
            // One cell for every loop at once.
            {"compromise", cheapest_where([&](const json& c) {
               if (!within_gap(c)) return false;
               for (std::size_t k = 0; k < loops.size(); ++k) {
                 if (!holds(c, k)) return false;
               }
               return true;
             })},
            {"compromise_library_only", cheapest(false)}};
  }
  const bool has_loop = std::any_of(lines.begin(), lines.end(),
                                    [](const json& c) { return !c.at("closed_loop").is_null(); });
  return {{"schema", kSummarySchema},
          {"name", spec_block.at("name")},
          {"digest", spec_block.at("digest")},
          {"gap", key == "median_gap" ? "relative" : "normalised"},
          {"gap_tolerance", tolerance},
          {"thresholds", spec_block.at("thresholds")},
          {"cells", lines},
          {"missing_cells", missing},
          {"pareto_front", front},
          {"paper_cell", paper_cell(lines)},
          {"compromise", has_loop ? cheapest(true) : cheapest(false)},
          {"compromise_library_only", cheapest(false)}};
}

}  // namespace

json sweep_summary(const SweepSpec& spec, const std::vector<json>& lines) {
  return summary_of(sweep_spec_block(spec), lines);
}

json sweep_summary_from_lines(const std::vector<json>& lines) {
  if (lines.empty()) throw InputError("merge", "no cells to summarise");
  return summary_of(lines.front().at("spec"), lines);
}

namespace {

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

std::string scientific(const json& v) {
  if (v.is_null()) return "-";
  std::ostringstream o;
  o << std::scientific << std::setprecision(2) << v.get<double>();
  return o.str();
}

/// "24.5 (worst 30.1)": a named loop's median and worst error over its seeds.
std::string median_worst(const json& part, const char* what) {
  return fixed(part.at(std::string("median_") + what + "_error_m").get<double>(), 1) + " (" +
         fixed(part.at(std::string("worst_") + what + "_error_m").get<double>(), 1) + ")";
}

/// "worst pairwise error" for "worst_pairwise_error_m".
std::string error_name(const std::string& field) {
  std::string name = field.substr(0, field.size() - 2);  // without "_m"
  std::replace(name.begin(), name.end(), '_', ' ');
  return name;
}

/// A threshold as the spec gives it: "20", "0.001".
std::string plain(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string limit_of(const std::string& error, const json& thresholds) {
  const bool centroid = error.find("centroid") != std::string::npos;
  return plain(thresholds.at(centroid ? "centroid_m" : "pairwise_m").get<double>());
}

/// The table and the compromises of a sweep with named loops: the library's front with the
/// paper's cell and every loop's compromise beside it, one table of closed-loop errors per loop,
/// and each loop's compromise, or "none" with why.
std::string format_named_loops(const json& summary, const std::map<int, const json*>& by_cell,
                               const std::function<std::string(const json&)>& describe) {
  std::ostringstream out;
  const json& loops = summary.at("loops");
  const bool normalised = summary.value("gap", std::string("relative")) == "normalised";
  const std::string gap_name = normalised ? "median norm. gap" : "median gap";
  const std::string gap_field = normalised ? "median_normalised_gap" : "median_gap";
  // The rows: the front, the paper's cell and each loop's compromise, by median solve time.
  std::map<int, std::vector<std::string>> marks;
  for (const json& id : summary.at("pareto_front")) marks[id.get<int>()].push_back("front");
  if (!summary.at("paper_cell").is_null()) {
    marks[summary.at("paper_cell").get<int>()].push_back("paper's 40 x 100");
  }
  for (const json& loop : loops) {
    if (!loop.at("compromise").is_null()) {
      marks[loop.at("compromise").get<int>()].push_back("compromise of " +
                                                        loop.at("name").get<std::string>());
    }
  }
  std::vector<int> rows;
  for (const auto& [id, m] : marks) rows.push_back(id);
  const auto seconds = [&](int id) {
    const json& lib = by_cell.at(id)->at("library");
    return lib.is_null() ? std::numeric_limits<double>::infinity()
                         : lib.at("median_seconds").get<double>();
  };
  std::stable_sort(rows.begin(), rows.end(), [&](int a, int b) { return seconds(a) < seconds(b); });
  const auto settings = [&](int id) {
    const json& c = *by_cell.at(id);
    return std::to_string(c.at("settings").at("particles").get<int>()) + " | " +
           std::to_string(c.at("settings").at("iterations").get<int>()) + " | " +
           std::to_string(c.at("evaluations_per_solve").get<std::int64_t>());
  };
  out << "Library (median gap to the best known cost, median solve time): its quality/time "
         "Pareto front, the paper's M = 40, NIT = 100 and each loop's compromise:\n\n"
      << "| M | NIT | evaluations | median gap | median norm. gap | median solve ms | cell |\n"
      << "|---|---|---|---|---|---|---|\n";
  for (int id : rows) {
    const json& lib = by_cell.at(id)->at("library");
    std::string mark;
    for (const std::string& m : marks.at(id)) mark += (mark.empty() ? "" : "; ") + m;
    out << "| " << settings(id) << " | " << (lib.is_null() ? "-" : scientific(lib.at("median_gap")))
        << " | "
        << (lib.is_null() ? "-" : scientific(lib.value("median_normalised_gap", json(nullptr))))
        << " | " << (lib.is_null() ? "-" : fixed(1e3 * seconds(id), 2)) << " | " << mark << " |\n";
  }
  // A loop whose flights are an earlier loop's (the same numbers in every cell) is not printed
  // twice.
  const auto same_flights = [&](std::size_t k, std::size_t j) {
    for (const auto& [id, cell] : by_cell) {
      json a = cell->at("closed_loops").at(k), b = cell->at("closed_loops").at(j);
      for (json* part : {&a, &b}) {
        for (const char* label : {"name", "scenario", "median_solver_seconds"}) part->erase(label);
      }
      if (a != b) return false;
    }
    return true;
  };
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const json& loop = loops.at(k);
    const json& th = loop.at("thresholds");
    std::size_t twin = 0;
    while (twin < k && !(loops.at(twin).at("thresholds") == th && same_flights(k, twin))) ++twin;
    if (twin < k) {
      out << "\nLoop " << loop.at("name").get<std::string>() << " ("
          << loop.at("label").get<std::string>() << "): the same flights and thresholds as "
          << loops.at(twin).at("name").get<std::string>() << ", whose table it is\n";
      continue;
    }
    out << "\nLoop " << loop.at("name").get<std::string>() << " ("
        << loop.at("label").get<std::string>() << "; thresholds "
        << plain(th.at("centroid_m").get<double>()) << " m centre / "
        << plain(th.at("pairwise_m").get<double>())
        << " m pairwise): errors are maxima over the steady window, median (worst) over the "
           "seeds\n\n"
        << "| M | NIT | evaluations | solves | centroid err m | pairwise err m | loop solver s | "
           "holds |\n|---|---|---|---|---|---|---|---|\n";
    for (int id : rows) {
      const json& part = by_cell.at(id)->at("closed_loops").at(k);
      const bool holds = worst_ratio(part, th).first <= 1.0;
      out << "| " << settings(id) << " | " << fixed(part.at("median_solves").get<double>(), 0)
          << " | " << median_worst(part, "centroid") << " | " << median_worst(part, "pairwise")
          << " | " << fixed(part.at("median_solver_seconds").get<double>(), 2) << " | "
          << (holds ? "yes" : "no") << " |\n";
    }
  }
  out << "\nCompromise per loop (fewest evaluations with " << gap_name
      << " <= " << summary.at("gap_tolerance").get<double>()
      << " and the loop's errors, median and worst over its seeds, within its thresholds):\n";
  std::vector<std::string> unheld;
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const json& loop = loops.at(k);
    const std::string name = loop.at("name").get<std::string>();
    out << "  " << name << ": ";
    const json& chosen = loop.at("compromise");
    if (!chosen.is_null()) {
      const json& part = by_cell.at(chosen.get<int>())->at("closed_loops").at(k);
      out << describe(chosen) << ", " << gap_name << " "
          << scientific(by_cell.at(chosen.get<int>())->at("library").at(gap_field)) << ": centroid "
          << median_worst(part, "centroid") << " m, pairwise " << median_worst(part, "pairwise")
          << " m, " << fixed(part.at("median_solves").get<double>(), 0) << " solves";
      const json& alone = loop.at("compromise_loop_only");
      if (alone != chosen) {
        // The gap tolerance decided, not the loop: say from where the loop alone holds.
        out << "; the loop alone is held from " << describe(alone) << " ("
            << by_cell.at(alone.get<int>())->at("evaluations_per_solve").get<std::int64_t>()
            << " evaluations, " << gap_name << " "
            << scientific(by_cell.at(alone.get<int>())->at("library").value(gap_field, json()))
            << ")";
      }
      out << "\n";
      continue;
    }
    unheld.push_back(name);
    const json& reason = loop.at("reason");
    if (reason.at("cause") == "library_gap") {
      out << "none: no cell's " << gap_name << " is within the tolerance\n";
      continue;
    }
    const std::string cause = reason.at("cause").get<std::string>();
    const json& part = by_cell.at(reason.at("closest_cell").get<int>())->at("closed_loops").at(k);
    out << "none: no cell within the gap tolerance keeps its " << error_name(cause) << " within "
        << limit_of(cause, loop.at("thresholds")) << " m; the closest is "
        << describe(reason.at("closest_cell")) << ": " << error_name(cause) << " "
        << fixed(reason.at(cause).get<double>(), 1) << " m; centroid "
        << median_worst(part, "centroid") << " m, pairwise " << median_worst(part, "pairwise")
        << " m";
    if (!loop.at("compromise_loop_only").is_null()) {
      const json& alone = loop.at("compromise_loop_only");
      out << "; outside the tolerance, " << describe(alone) << " holds it (" << gap_name << " "
          << scientific(by_cell.at(alone.get<int>())->at("library").value(gap_field, json(nullptr)))
          << ")";
    }
    out << "\n";
  }
  out << "Every loop at once: ";
  if (!summary.at("compromise").is_null()) {
    out << describe(summary.at("compromise")) << "\n";
  } else if (!unheld.empty()) {
    std::string names;
    for (const std::string& n : unheld) names += (names.empty() ? "" : ", ") + n;
    out << "none: " << names << (unheld.size() == 1 ? " has" : " have") << " no compromise\n";
  } else {
    out << "none: each loop has a compromise, but no one cell within the gap tolerance holds "
           "them all\n";
  }
  out << "By the library gap alone: " << describe(summary.at("compromise_library_only")) << "\n";
  if (!summary.at("paper_cell").is_null()) {
    const json& paper = summary.at("paper_cell");
    const json& cell = *by_cell.at(paper.get<int>());
    out << "The paper's " << describe(paper) << ": " << gap_name << " "
        << (cell.at("library").is_null() ? "-" : scientific(cell.at("library").at(gap_field)));
    for (std::size_t k = 0; k < loops.size(); ++k) {
      const json& part = cell.at("closed_loops").at(k);
      const auto [ratio, error] = worst_ratio(part, loops.at(k).at("thresholds"));
      out << (k == 0 ? "; " : ", ") << loops.at(k).at("name").get<std::string>() << " ";
      if (ratio <= 1.0) {
        out << "holds";
      } else {
        out << "fails (" << error_name(error) << " " << fixed(part.at(error).get<double>(), 1)
            << " m > " << limit_of(error, loops.at(k).at("thresholds")) << " m)";
      }
    }
    out << "\n";
  }
  if (!summary.at("missing_cells").empty()) {
    out << "Incomplete: " << summary.at("missing_cells").size() << " cells missing "
        << summary.at("missing_cells").dump() << "\n";
  }
  return out.str();
}

}  // namespace

std::string format_sweep_summary(const json& summary) {
  std::ostringstream out;
  std::map<int, const json*> by_cell;
  for (const json& c : summary.at("cells")) by_cell[cell_index(c)] = &c;
  auto describe = [&](const json& id) {
    if (id.is_null()) return std::string("none");
    const json& s = by_cell.at(id.get<int>())->at("settings");
    std::ostringstream d;
    d << "M = " << s.at("particles").get<int>() << ", NIT = " << s.at("iterations").get<int>()
      << ", w = " << s.at("inertia").get<double>() << ", c1 = " << s.at("cognitive").get<double>()
      << ", c2 = " << s.at("social").get<double>() << " (cell " << id.get<int>() << ")";
    return d.str();
  };
  if (summary.contains("loops")) return format_named_loops(summary, by_cell, describe);
  const json& th = summary.at("thresholds");
  out << "Quality/time Pareto front (library: median gap to the best known cost, median solve "
         "time; closed loop: medians over seeds, maximum errors over the scenario's steady "
         "window):\n\n"
      << "| M | NIT | evaluations | median gap | median norm. gap | median solve ms | solves | "
         "centroid err m | pairwise err m | loop solver s "
         "|\n|---|---|---|---|---|---|---|---|---|---|"
         "\n";
  for (const json& id : summary.at("pareto_front")) {
    const json& c = *by_cell.at(id.get<int>());
    const json& lib = c.at("library");
    const json& loop = c.at("closed_loop");
    out << "| " << c.at("settings").at("particles").get<int>() << " | "
        << c.at("settings").at("iterations").get<int>() << " | "
        << c.at("evaluations_per_solve").get<std::int64_t>() << " | " << std::scientific
        << std::setprecision(2) << lib.at("median_gap").get<double>() << " | "
        << (lib.value("median_normalised_gap", json(nullptr)).is_null()
                ? std::string("-")
                : [&] {
                    std::ostringstream g;
                    g << std::scientific << std::setprecision(2)
                      << lib.at("median_normalised_gap").get<double>();
                    return g.str();
                  }())
        << " | " << std::fixed
        << std::setprecision(2) << 1e3 * lib.at("median_seconds").get<double>() << " | ";
    if (loop.is_null()) {
      out << "- | - | - | - |\n";
    } else {
      out << std::setprecision(0) << loop.at("median_solves").get<double>() << " | "
          << std::setprecision(1) << loop.at("median_centroid_error_m").get<double>() << " | "
          << loop.at("median_pairwise_error_m").get<double>() << " | " << std::setprecision(2)
          << loop.at("median_solver_seconds").get<double>() << " |\n";
    }
  }
  const bool normalised = summary.value("gap", std::string("relative")) == "normalised";
  out << std::defaultfloat << "\nCompromise (fewest evaluations with median "
      << (normalised ? "norm. gap" : "gap") << " <= " << summary.at("gap_tolerance").get<double>()
      << " and closed-loop errors within " << th.at("centroid_m").get<double>() << " m / "
      << th.at("pairwise_m").get<double>() << " m): " << describe(summary.at("compromise")) << "\n";
  if (summary.at("compromise").is_null()) {
    // Say how close the closed loop came, so a reader sees whether thresholds or gap decided.
    const json* closest = nullptr;
    double closest_ratio = std::numeric_limits<double>::infinity();
    for (const json& c : summary.at("cells")) {
      const json& loop = c.at("closed_loop");
      if (loop.is_null()) continue;
      const double ratio = std::max(
          loop.at("median_centroid_error_m").get<double>() / th.at("centroid_m").get<double>(),
          loop.at("median_pairwise_error_m").get<double>() / th.at("pairwise_m").get<double>());
      if (ratio < closest_ratio) {
        closest_ratio = ratio;
        closest = &c;
      }
    }
    if (closest != nullptr) {
      out << std::setprecision(3)
          << "  No cell keeps the closed-loop errors within the thresholds; the closest is "
          << describe(closest->at("cell")) << ": centroid "
          << closest->at("closed_loop").at("median_centroid_error_m").get<double>()
          << " m, pairwise "
          << closest->at("closed_loop").at("median_pairwise_error_m").get<double>() << " m.\n";
    }
  }
  out << "By the library gap alone: " << describe(summary.at("compromise_library_only")) << "\n";
  if (!summary.at("missing_cells").empty()) {
    out << "Incomplete: " << summary.at("missing_cells").size() << " cells missing "
        << summary.at("missing_cells").dump() << "\n";
  }
  return out.str();
}

}  // namespace etdmpc::bench
