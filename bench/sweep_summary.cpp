#include "bench/sweep_summary.hpp"

#include <algorithm>
#include <cstdint>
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

json summary_of(const json& spec_block, std::vector<json> lines) {
  std::sort(lines.begin(), lines.end(),
            [](const json& a, const json& b) { return cell_index(a) < cell_index(b); });
  const double tolerance = spec_block.at("gap_tolerance");
  const std::string key = gap_key(spec_block);
  const double centroid_limit = spec_block.at("thresholds").at("centroid_m");
  const double pairwise_limit = spec_block.at("thresholds").at("pairwise_m");
  // The cheapest cell (fewest evaluations per solve, then the smaller gap) meeting the criteria.
  auto cheapest = [&](bool need_closed_loop) -> json {
    const json* best = nullptr;
    for (const json& c : lines) {
      const json& lib = c.at("library");
      if (lib.is_null() || lib.at(key).is_null() || lib.at(key).get<double>() > tolerance) {
        continue;
      }
      if (need_closed_loop) {
        const json& loop = c.at("closed_loop");
        if (loop.is_null() || loop.at("median_centroid_error_m").get<double>() > centroid_limit ||
            loop.at("median_pairwise_error_m").get<double>() > pairwise_limit) {
          continue;
        }
      }
      const auto rank = [&](const json& x) {
        return std::make_pair(x.at("evaluations_per_solve").get<std::int64_t>(),
                              x.at("library").at(key).get<double>());
      };
      if (best == nullptr || rank(c) < rank(*best)) best = &c;
    }
    return best ? json(cell_index(*best)) : json(nullptr);
  };
  std::set<int> present;
  for (const json& c : lines) present.insert(cell_index(c));
  json missing = json::array();
  for (int k = 0; k < spec_block.at("cells").get<int>(); ++k) {
    if (!present.count(k)) missing.push_back(k);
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
          {"pareto_front", pareto_front(lines, key)},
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
