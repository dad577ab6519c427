#include "solvers/pagmo/pagmo_solver.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/bee_colony.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/de1220.hpp>
#include <pagmo/algorithms/gwo.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/unconstrain.hpp>
#include <pagmo/threading.hpp>
#include <pagmo/types.hpp>

#include "common/did_you_mean.hpp"
#include "common/json_reader.hpp"
#include "solvers/evaluation_guard.hpp"
#include "solvers/random.hpp"
#include "solvers/solve_result.hpp"
#include "solvers/solver_spec.hpp"

namespace etdmpc::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// The largest explicit generation count: far beyond any budget, and it fits pagmo's unsigned.
constexpr std::int64_t kMaxGenerations = 1'000'000'000;
/// The generation count of a run limited only by time: evolve never gets that far.
constexpr unsigned kUnlimitedGenerations = std::numeric_limits<unsigned>::max();

/// pagmo::cmaes and pagmo::xnes hold Eigen members that libpagmo allocates (plain malloc: it is
/// built trusting malloc's 16-byte alignment) and that their inline destructors free in this
/// file. Where this build's Eigen does not trust malloc (EIGEN_MALLOC_ALREADY_ALIGNED 0: under
/// AddressSanitizer, or with AVX's 32-byte alignment) it frees through its own aligned
/// allocator instead, which corrupts the heap: those two algorithms are then refused.
constexpr bool kEigenAlgorithmsSafe = EIGEN_MALLOC_ALREADY_ALIGNED != 0;

// ---- the algorithm table -----------------------------------------------------------------------

struct AlgorithmInfo {
  std::string name;
  int min_population;               ///< pagmo's own check in evolve (pso: none, 1 for us)
  int evaluations_per_individual;   ///< per generation: 1, or 2 for bee_colony
  bool has_tolerances;              ///< ftol/xtol can end the run early (kConverged)
  std::vector<std::string> fields;  ///< the algorithm's own JSON settings
  bool holds_eigen = false;         ///< see kEigenAlgorithmsSafe
};

const std::vector<AlgorithmInfo>& algorithms() {
  static const std::vector<std::string> pso_fields{
      "variant",   "neighbourhood", "neighbourhood_size", "inertia",
      "cognitive", "social",        "max_velocity",       "memory"};
  static const std::vector<AlgorithmInfo> table{
      {"pso", 1, 1, false, pso_fields},
      {"pso_gen", 1, 1, false, pso_fields},
      {"de", 5, 1, true, {"variant", "F", "CR", "ftol", "xtol"}},
      {"sade", 7, 1, true, {"variant", "variant_adptv", "ftol", "xtol", "memory"}},
      {"de1220", 7, 1, true, {"allowed_variants", "variant_adptv", "ftol", "xtol", "memory"}},
      {"cmaes",
       5,
       1,
       true,
       {"cc", "cs", "c1", "cmu", "sigma0", "ftol", "xtol", "memory", "force_bounds"},
       true},
      {"xnes",
       5,
       1,
       true,
       {"eta_mu", "eta_sigma", "eta_b", "sigma0", "ftol", "xtol", "memory", "force_bounds"},
       true},
      {"gwo", 3, 1, false, {}},
      {"bee_colony", 2, 2, false, {"limit"}},
  };
  return table;
}

const AlgorithmInfo* find_algorithm(std::string_view name) {
  for (const AlgorithmInfo& info : algorithms()) {
    if (info.name == name) return &info;
  }
  return nullptr;
}

bool uses(const AlgorithmInfo& info, std::string_view field) {
  return std::find(info.fields.begin(), info.fields.end(), field) != info.fields.end();
}

/// The fields every algorithm accepts.
const std::vector<std::string>& common_fields() {
  static const std::vector<std::string> fields{"backend",
                                               "algorithm",
                                               "population",
                                               "generations",
                                               "unconstrain",
                                               "weights",
                                               "feasibility_tolerance",
                                               "budget"};
  return fields;
}

/// Index + 1 is pagmo's neighb_type.
const std::vector<std::string>& neighbourhood_names() {
  static const std::vector<std::string> names{"gbest", "lbest", "von-neumann", "adaptive-random"};
  return names;
}

const std::vector<std::string>& unconstrain_names() {
  static const std::vector<std::string> names{"death penalty", "kuri", "weighted", "ignore_c",
                                              "ignore_o"};
  return names;
}

bool contains(const std::vector<std::string>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// ---- validation --------------------------------------------------------------------------------

std::int64_t evaluations_per_generation(const AlgorithmInfo& info, int population) {
  return static_cast<std::int64_t>(info.evaluations_per_individual) * population;
}

/// "[lo, hi]" or "(lo, hi]".
std::string interval_text(double lo, double hi, bool open_low) {
  return (open_low ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
}

bool inside_interval(double value, double lo, double hi, bool open_low) {
  return std::isfinite(value) && (open_low ? value > lo : value >= lo) && value <= hi;
}

std::optional<SettingError> in_range(std::string field, double value, double lo, double hi,
                                     bool open_low = false) {
  if (inside_interval(value, lo, hi, open_low)) return std::nullopt;
  return SettingError{std::move(field), "expected a number in " + interval_text(lo, hi, open_low) +
                                            ", got " + number_text(value)};
}

/// cmaes's cc, cs, c1, cmu: -1 (automatic) or [0, 1]; xnes's rates: -1 or (0, 1].
std::optional<SettingError> automatic_or_in_range(std::string field, double value, bool open_low) {
  if (value == -1.0 || inside_interval(value, 0.0, 1.0, open_low)) return std::nullopt;
  return SettingError{std::move(field), "expected -1 (automatic) or a number in " +
                                            interval_text(0.0, 1.0, open_low) + ", got " +
                                            number_text(value)};
}

std::optional<SettingError> whole_in_range(std::string field, std::int64_t value, std::int64_t lo,
                                           std::int64_t hi) {
  if (value >= lo && value <= hi) return std::nullopt;
  return SettingError{std::move(field), "expected a whole number in [" + std::to_string(lo) + ", " +
                                            std::to_string(hi) + "], got " + std::to_string(value)};
}

std::optional<SettingError> invalid_pso(const PagmoSettings& s) {
  if (auto e = whole_in_range("variant", s.variant, 1, 6)) return e;
  if (!contains(neighbourhood_names(), s.neighbourhood)) {
    return SettingError{"neighbourhood",
                        unknown_name("neighbourhood", s.neighbourhood, neighbourhood_names())};
  }
  if (auto e = whole_in_range("neighbourhood_size", s.neighbourhood_size, 1,
                              std::numeric_limits<int>::max())) {
    return e;
  }
  if (s.neighbourhood == "lbest") {
    // pagmo's ring takes neighbourhood_size / 2 neighbours on each side, indexing the swarm
    // without a check: a radius of 0 or above P reads out of range (pagmo crashes).
    if (s.neighbourhood_size < 2) {
      return SettingError{"neighbourhood_size",
                          "the lbest ring needs at least 2 (one neighbour on each side), got " +
                              std::to_string(s.neighbourhood_size)};
    }
    if (s.neighbourhood_size / 2 > s.population) {
      return SettingError{"neighbourhood_size",
                          "the lbest ring takes neighbourhood_size / 2 = " +
                              std::to_string(s.neighbourhood_size / 2) +
                              " neighbours on each side, more than the population " +
                              std::to_string(s.population)};
    }
  }
  if (auto e = in_range("inertia", s.inertia, 0.0, 1.0)) return e;
  if (auto e = in_range("cognitive", s.cognitive, 0.0, 4.0)) return e;
  if (auto e = in_range("social", s.social, 0.0, 4.0)) return e;
  return in_range("max_velocity", s.max_velocity, 0.0, 1.0, /*open_low=*/true);
}

std::optional<SettingError> invalid_tolerances(const PagmoSettings& s) {
  if (!std::isfinite(s.ftol) || s.ftol < 0.0) {
    return SettingError{"ftol", "expected a finite number >= 0, got " + number_text(s.ftol)};
  }
  if (!std::isfinite(s.xtol) || s.xtol < 0.0) {
    return SettingError{"xtol", "expected a finite number >= 0, got " + number_text(s.xtol)};
  }
  return std::nullopt;
}

std::optional<SettingError> invalid_algorithm_settings(const PagmoSettings& s,
                                                       const AlgorithmInfo& info) {
  const std::string& a = info.name;
  if (a == "pso" || a == "pso_gen") return invalid_pso(s);
  if (uses(info, "ftol")) {
    if (auto e = invalid_tolerances(s)) return e;
  }
  if (a == "de") {
    if (auto e = whole_in_range("variant", s.variant, 1, 10)) return e;
    if (auto e = in_range("F", s.differential_weight, 0.0, 1.0)) return e;
    return in_range("CR", s.crossover, 0.0, 1.0);
  }
  if (a == "sade" || a == "de1220") {
    if (a == "sade") {
      if (auto e = whole_in_range("variant", s.variant, 1, 18)) return e;
    } else {
      if (s.allowed_variants.empty()) {
        return SettingError{"allowed_variants", "expected at least one variant in [1, 18]"};
      }
      for (std::size_t k = 0; k < s.allowed_variants.size(); ++k) {
        if (auto e =
                whole_in_range(index_path("allowed_variants", k), s.allowed_variants[k], 1, 18)) {
          return e;
        }
      }
    }
    return whole_in_range("variant_adptv", s.variant_adptv, 1, 2);
  }
  if (a == "cmaes") {
    for (const auto& [field, value] :
         {std::pair<const char*, double>{"cc", s.cc}, {"cs", s.cs}, {"c1", s.c1}, {"cmu", s.cmu}}) {
      if (auto e = automatic_or_in_range(field, value, /*open_low=*/false)) return e;
    }
    if (!std::isfinite(s.sigma0) || s.sigma0 <= 0.0) {
      return SettingError{"sigma0", "expected a finite number > 0 (a fraction of ub - lb), got " +
                                        number_text(s.sigma0)};
    }
    return std::nullopt;
  }
  if (a == "xnes") {
    for (const auto& [field, value] : {std::pair<const char*, double>{"eta_mu", s.eta_mu},
                                       {"eta_sigma", s.eta_sigma},
                                       {"eta_b", s.eta_b},
                                       {"sigma0", s.sigma0}}) {
      if (auto e = automatic_or_in_range(field, value, /*open_low=*/true)) return e;
    }
    return std::nullopt;
  }
  if (a == "bee_colony") {
    return whole_in_range("limit", s.limit, 1, std::numeric_limits<int>::max());
  }
  return std::nullopt;  // gwo: nothing to set
}

std::optional<SettingError> invalid_constraints(const PagmoSettings& s) {
  if (!contains(unconstrain_names(), s.unconstrain)) {
    return SettingError{"unconstrain",
                        unknown_name("unconstrain method", s.unconstrain, unconstrain_names())};
  }
  if (s.unconstrain == "weighted") {
    if (s.weights.empty()) {
      return SettingError{"weights",
                          "\"weighted\" needs one weight per constraint (or one for all)"};
    }
  } else if (!s.weights.empty()) {
    return SettingError{
        "weights", "only used with \"unconstrain\": \"weighted\", not \"" + s.unconstrain + "\""};
  }
  for (std::size_t k = 0; k < s.weights.size(); ++k) {
    if (!std::isfinite(s.weights[k]) || s.weights[k] < 0.0) {
      return SettingError{index_path("weights", k),
                          "expected a finite number >= 0, got " + number_text(s.weights[k])};
    }
  }
  if (!std::isfinite(s.feasibility_tolerance) || s.feasibility_tolerance < 0.0) {
    return SettingError{"feasibility_tolerance", "expected a finite number >= 0, got " +
                                                     number_text(s.feasibility_tolerance)};
  }
  return std::nullopt;
}

std::optional<SettingError> invalid_budget(const PagmoSettings& s, const AlgorithmInfo& info) {
  const Budget& b = s.budget;
  if (auto e = b.first_invalid()) return e;
  if (b.max_evaluations != 0 && b.max_evaluations < s.population) {
    return SettingError{"budget.evaluations",
                        "expected 0 (unlimited) or at least the initial population (" +
                            std::to_string(s.population) + "), got " +
                            std::to_string(b.max_evaluations)};
  }
  if (s.generations > 0 && b.max_evaluations > 0) {
    const std::int64_t needed =
        s.population + evaluations_per_generation(info, s.population) * s.generations;
    if (needed > b.max_evaluations) {
      return SettingError{
          "generations",
          std::to_string(s.generations) + " generations of " + std::to_string(s.population) +
              " cost " + std::to_string(needed) + " evaluations, more than budget.evaluations = " +
              std::to_string(b.max_evaluations) + "; set budget.evaluations to 0 or at least " +
              std::to_string(needed) + ", or leave generations 0"};
    }
  }
  if (s.generations == 0 && b.max_evaluations == 0 && b.max_iterations == 0 &&
      b.max_seconds == 0.0) {
    return SettingError{"budget",
                        "no limit at all: give generations, budget.evaluations, "
                        "budget.iterations or budget.seconds"};
  }
  return std::nullopt;
}

std::optional<SettingError> first_invalid(const PagmoSettings& s) {
  const AlgorithmInfo* info = find_algorithm(s.algorithm);
  if (info == nullptr) {
    std::vector<std::string> names = pagmo_algorithm_names();
    return SettingError{"algorithm", unknown_name("pagmo algorithm", s.algorithm, names)};
  }
  if (info->holds_eigen && !kEigenAlgorithmsSafe) {
    return SettingError{"algorithm",
                        "pagmo's " + info->name +
                            " is unavailable in this build: its Eigen allocator does not match "
                            "libpagmo's (AddressSanitizer or AVX; build with "
                            "-DEIGEN_MALLOC_ALREADY_ALIGNED=1 to use it)"};
  }
  if (s.population < info->min_population) {
    return SettingError{"population", "pagmo's " + info->name + " needs at least " +
                                          std::to_string(info->min_population) +
                                          " individuals, got " + std::to_string(s.population)};
  }
  if (auto e = whole_in_range("generations", s.generations, 0, kMaxGenerations)) return e;
  if (auto e = invalid_algorithm_settings(s, *info)) return e;
  if (auto e = invalid_constraints(s)) return e;
  return invalid_budget(s, *info);
}

// ---- JSON reading ------------------------------------------------------------------------------

int read_int(JsonObjectReader& reader, std::string_view key, int fallback) {
  const std::int64_t value = reader.integer_or(key, fallback);
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    throw InputError(join_path(reader.path(), key),
                     "expected a whole number that fits an int, got " + std::to_string(value));
  }
  return static_cast<int>(value);
}

/// A field that belongs to another algorithm gets its own message (finish() would only say
/// "unknown field").
void refuse_fields_of_other_algorithms(const nlohmann::json& spec, const AlgorithmInfo& info,
                                       const std::string& path) {
  for (const auto& [key, unused] : spec.items()) {
    if (contains(common_fields(), key) || uses(info, key)) continue;
    std::string owners;
    for (const AlgorithmInfo& other : algorithms()) {
      if (uses(other, key)) {
        if (!owners.empty()) owners += ", ";
        owners += other.name;
      }
    }
    if (owners.empty()) continue;  // truly unknown: finish() suggests the nearest name
    std::string message = "not a setting of pagmo algorithm \"" + info.name + "\" (it is one of ";
    message += owners;
    message += "); ";
    message += info.name;
    message +=
        info.fields.empty() ? " has no settings of its own" : " takes: " + name_list(info.fields);
    throw InputError(join_path(path, key), message);
  }
}

void read_algorithm_fields(JsonObjectReader& reader, const AlgorithmInfo& info, PagmoSettings& s) {
  const auto has = [&info](std::string_view field) { return uses(info, field); };
  if (has("variant")) s.variant = read_int(reader, "variant", s.variant);
  if (has("neighbourhood")) s.neighbourhood = reader.string_or("neighbourhood", s.neighbourhood);
  if (has("neighbourhood_size")) {
    s.neighbourhood_size = read_int(reader, "neighbourhood_size", s.neighbourhood_size);
  }
  if (has("inertia")) s.inertia = reader.number_or("inertia", s.inertia);
  if (has("cognitive")) s.cognitive = reader.number_or("cognitive", s.cognitive);
  if (has("social")) s.social = reader.number_or("social", s.social);
  if (has("max_velocity")) s.max_velocity = reader.number_or("max_velocity", s.max_velocity);
  if (has("F")) s.differential_weight = reader.number_or("F", s.differential_weight);
  if (has("CR")) s.crossover = reader.number_or("CR", s.crossover);
  if (has("variant_adptv")) s.variant_adptv = read_int(reader, "variant_adptv", s.variant_adptv);
  if (has("allowed_variants")) {
    if (const nlohmann::json* list = reader.optional("allowed_variants")) {
      const std::string list_path = join_path(reader.path(), "allowed_variants");
      const nlohmann::json& array = expect_array(*list, list_path);
      s.allowed_variants.clear();
      for (std::size_t k = 0; k < array.size(); ++k) {
        const std::int64_t v = expect_integer(array[k], index_path(list_path, k));
        if (v < 1 || v > 18) {
          throw InputError(index_path(list_path, k),
                           "expected a whole number in [1, 18], got " + std::to_string(v));
        }
        s.allowed_variants.push_back(static_cast<int>(v));
      }
    }
  }
  if (has("ftol")) s.ftol = reader.number_or("ftol", s.ftol);
  if (has("xtol")) s.xtol = reader.number_or("xtol", s.xtol);
  if (has("memory")) s.memory = reader.boolean_or("memory", s.memory);
  if (has("cc")) s.cc = reader.number_or("cc", s.cc);
  if (has("cs")) s.cs = reader.number_or("cs", s.cs);
  if (has("c1")) s.c1 = reader.number_or("c1", s.c1);
  if (has("cmu")) s.cmu = reader.number_or("cmu", s.cmu);
  if (has("sigma0")) s.sigma0 = reader.number_or("sigma0", s.sigma0);
  if (has("eta_mu")) s.eta_mu = reader.number_or("eta_mu", s.eta_mu);
  if (has("eta_sigma")) s.eta_sigma = reader.number_or("eta_sigma", s.eta_sigma);
  if (has("eta_b")) s.eta_b = reader.number_or("eta_b", s.eta_b);
  if (has("force_bounds")) s.force_bounds = reader.boolean_or("force_bounds", s.force_bounds);
  if (has("limit")) s.limit = read_int(reader, "limit", s.limit);
}

// ---- the problem as pagmo sees it --------------------------------------------------------------

pagmo::vector_double to_pagmo(const Eigen::VectorXd& v) {
  return pagmo::vector_double(v.data(), v.data() + v.size());
}

/// The Problem as a pagmo UDP: fitness [f, d_1..d_e, c_1..c_m] (pagmo's order: equalities
/// first), NaN -> +inf. pagmo needs UDPs default-constructible and copyable: a plain pointer.
struct ProblemUdp {
  const Problem* problem = nullptr;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const Eigen::Map<const Eigen::VectorXd> point(x.data(), static_cast<Eigen::Index>(x.size()));
    const int nec = problem->num_equalities();
    const int nic = problem->num_inequalities();
    pagmo::vector_double f(static_cast<std::size_t>(1 + nec + nic));
    f[0] = problem->cost(point);
    if (nec > 0) {
      Eigen::Map<Eigen::VectorXd> d(f.data() + 1, nec);
      problem->equalities(point, d);
    }
    if (nic > 0) {
      Eigen::Map<Eigen::VectorXd> c(f.data() + 1 + nec, nic);
      problem->inequalities(point, c);
    }
    // NaN is the worst value (and a violated constraint): otherwise every comparison with it
    // is false and pagmo's rankings would depend on where it sits.
    for (double& v : f) {
      if (std::isnan(v)) v = kInf;
    }
    return f;
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {to_pagmo(problem->lower()), to_pagmo(problem->upper())};
  }
  pagmo::vector_double::size_type get_nec() const {
    return static_cast<pagmo::vector_double::size_type>(problem->num_equalities());
  }
  pagmo::vector_double::size_type get_nic() const {
    return static_cast<pagmo::vector_double::size_type>(problem->num_inequalities());
  }
  std::string get_name() const { return problem->name(); }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
};

/// What the algorithm evaluates: the problem (through pagmo::unconstrain when it has
/// constraints) at x clipped into the bounds (cmaes and xnes without force_bounds sample outside
/// them). The problem is the solve's EvaluationGuard, which counts, keeps the best feasible point
/// and throws its StopToken out of evolve once a limit is reached.
struct ClippedUdp {
  ProblemUdp direct;                        ///< an unconstrained problem, called directly
  std::optional<pagmo::problem> penalised;  ///< pagmo::unconstrain around ProblemUdp, if any
  pagmo::vector_double lower, upper;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    bool inside = true;
    for (std::size_t i = 0; i < x.size() && inside; ++i) {
      inside = x[i] >= lower[i] && x[i] <= upper[i];
    }
    pagmo::vector_double clipped;  // only allocated for a point outside the box
    if (!inside) {
      clipped.resize(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) clipped[i] = std::clamp(x[i], lower[i], upper[i]);
    }
    const pagmo::vector_double& point = inside ? x : clipped;
    pagmo::vector_double f = penalised ? penalised->fitness(point) : direct.fitness(point);
    // The worst fitness is the largest finite number, not +inf: pagmo 2.18's bee_colony picks
    // its onlookers with probabilities 1 / (1 + f), which are all 0 (and loop forever) when
    // every fitness is +inf. Every algorithm ranks DBL_MAX as the worst all the same.
    if (!(f[0] < kInf)) f[0] = std::numeric_limits<double>::max();
    return f;
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {lower, upper};
  }
  std::string get_name() const { return direct.get_name(); }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
};

/// pagmo::unconstrain around the problem when it has constraints (unconstrain refuses an
/// unconstrained problem), else nothing.
std::optional<pagmo::problem> penalised_problem(const Problem& problem, const PagmoSettings& s) {
  const int constraints = problem.num_equalities() + problem.num_inequalities();
  if (constraints == 0) return std::nullopt;
  pagmo::problem raw{ProblemUdp{&problem}};
  raw.set_c_tol(s.feasibility_tolerance);
  pagmo::vector_double weights;
  if (s.unconstrain == "weighted") {
    if (s.weights.size() == 1) {
      weights.assign(static_cast<std::size_t>(constraints), s.weights[0]);
    } else if (s.weights.size() == static_cast<std::size_t>(constraints)) {
      weights = s.weights;
    } else {
      throw std::invalid_argument(
          "\"weighted\" has " + std::to_string(s.weights.size()) + " weights, the problem has " +
          std::to_string(constraints) + " constraints (" +
          std::to_string(problem.num_equalities()) + " equalities, then " +
          std::to_string(problem.num_inequalities()) + " inequalities), or give one weight");
    }
  }
  return pagmo::problem{pagmo::unconstrain{raw, s.unconstrain, weights}};
}

pagmo::algorithm make_algorithm(const PagmoSettings& s, unsigned gen) {
  const auto u = [](int v) { return static_cast<unsigned>(v); };
  const std::string& a = s.algorithm;
  if (a == "pso" || a == "pso_gen") {
    const auto topology = static_cast<unsigned>(
        std::find(neighbourhood_names().begin(), neighbourhood_names().end(), s.neighbourhood) -
        neighbourhood_names().begin() + 1);
    if (a == "pso") {
      return pagmo::algorithm{pagmo::pso{gen, s.inertia, s.cognitive, s.social, s.max_velocity,
                                         u(s.variant), topology, u(s.neighbourhood_size),
                                         s.memory}};
    }
    return pagmo::algorithm{pagmo::pso_gen{gen, s.inertia, s.cognitive, s.social, s.max_velocity,
                                           u(s.variant), topology, u(s.neighbourhood_size),
                                           s.memory}};
  }
  if (a == "de") {
    return pagmo::algorithm{
        pagmo::de{gen, s.differential_weight, s.crossover, u(s.variant), s.ftol, s.xtol}};
  }
  if (a == "sade") {
    return pagmo::algorithm{
        pagmo::sade{gen, u(s.variant), u(s.variant_adptv), s.ftol, s.xtol, s.memory}};
  }
  if (a == "de1220") {
    std::vector<unsigned> variants;
    for (const int v : s.allowed_variants) variants.push_back(u(v));
    return pagmo::algorithm{
        pagmo::de1220{gen, variants, u(s.variant_adptv), s.ftol, s.xtol, s.memory}};
  }
  if (a == "cmaes") {
    return pagmo::algorithm{pagmo::cmaes{gen, s.cc, s.cs, s.c1, s.cmu, s.sigma0, s.ftol, s.xtol,
                                         s.memory, s.force_bounds}};
  }
  if (a == "xnes") {
    return pagmo::algorithm{pagmo::xnes{gen, s.eta_mu, s.eta_sigma, s.eta_b, s.sigma0, s.ftol,
                                        s.xtol, s.memory, s.force_bounds}};
  }
  if (a == "gwo") return pagmo::algorithm{pagmo::gwo{gen}};
  if (a == "bee_colony") return pagmo::algorithm{pagmo::bee_colony{gen, u(s.limit)}};
  throw std::logic_error("pagmo algorithm \"" + a + "\" has no constructor");  // validated
}

/// How many generations one solve runs, and which limit decided it.
struct GenerationPlan {
  unsigned generations = 0;
  bool by_evaluations = false;  ///< the evaluation budget is the binding limit
};

GenerationPlan plan_generations(const PagmoSettings& s, const AlgorithmInfo& info) {
  std::optional<std::int64_t> g;
  bool by_evaluations = false;
  if (s.budget.max_evaluations > 0) {
    g = (s.budget.max_evaluations - s.population) / evaluations_per_generation(info, s.population);
    by_evaluations = true;
  }
  for (const std::int64_t cap : {s.generations, s.budget.max_iterations}) {
    if (cap > 0 && (!g || cap < *g)) {
      g = cap;
      by_evaluations = false;
    }
  }
  GenerationPlan plan;
  plan.generations = g ? static_cast<unsigned>(std::min<std::int64_t>(*g, kMaxGenerations))
                       : kUnlimitedGenerations;
  plan.by_evaluations = by_evaluations;
  return plan;
}

/// pagmo_throw's "function: ... where: ... what: MESSAGE" reduced to MESSAGE: pagmo's own words.
std::string library_words(const std::exception& e) {
  std::string what = e.what();
  const std::size_t at = what.find("what: ");
  if (at != std::string::npos) what = what.substr(at + 6);
  while (!what.empty() && std::isspace(static_cast<unsigned char>(what.back()))) what.pop_back();
  return what;
}

}  // namespace

// ---- settings ----------------------------------------------------------------------------------

std::vector<std::string> pagmo_algorithm_names() {
  std::vector<std::string> names;
  for (const AlgorithmInfo& info : algorithms()) names.push_back(info.name);
  return names;
}

bool pagmo_algorithm_available(const std::string& name) {
  const AlgorithmInfo* info = find_algorithm(name);
  return info != nullptr && (!info->holds_eigen || kEigenAlgorithmsSafe);
}

PagmoSettings PagmoSettings::defaults(const std::string& algorithm) {
  PagmoSettings s;
  s.algorithm = algorithm;
  // pagmo's defaults differ by algorithm for the shared names.
  if (algorithm == "de" || algorithm == "sade") s.variant = 2;
  if (algorithm == "xnes") s.sigma0 = -1.0;
  return s;
}

std::string PagmoSettings::validation_error() const { return error_text(first_invalid(*this)); }

PagmoSettings PagmoSettings::from_json(const nlohmann::json& spec, const std::string& path) {
  JsonObjectReader reader(spec, path);
  check_backend_field(reader, "pagmo");
  const std::string algorithm = reader.string_or("algorithm", "pso");
  const AlgorithmInfo* info = find_algorithm(algorithm);
  if (info == nullptr) {
    throw InputError(join_path(path, "algorithm"),
                     unknown_name("pagmo algorithm", algorithm, pagmo_algorithm_names()));
  }
  refuse_fields_of_other_algorithms(spec, *info, path);

  PagmoSettings s = defaults(algorithm);
  s.population = read_int(reader, "population", s.population);
  s.generations = reader.integer_or("generations", s.generations);
  read_algorithm_fields(reader, *info, s);
  s.unconstrain = reader.string_or("unconstrain", s.unconstrain);
  if (const nlohmann::json* weights = reader.optional("weights")) {
    const std::string weights_path = join_path(path, "weights");
    const nlohmann::json& array = expect_array(*weights, weights_path);
    for (std::size_t k = 0; k < array.size(); ++k) {
      s.weights.push_back(expect_finite_number(array[k], index_path(weights_path, k)));
    }
  }
  s.feasibility_tolerance = reader.number_or("feasibility_tolerance", s.feasibility_tolerance);
  // Explicit generations are the limit: the default evaluation budget then steps aside.
  Budget budget_defaults = s.budget;
  if (s.generations > 0) budget_defaults.max_evaluations = 0;
  s.budget = read_budget(reader, budget_defaults);
  reader.finish();
  throw_if_invalid(first_invalid(s), path);
  return s;
}

nlohmann::json PagmoSolver::settings_with_budget_scaled(double factor) const {
  nlohmann::json spec = Solver::settings_with_budget_scaled(factor);
  spec["generations"] = scaled_count(settings_.generations, factor);
  return spec;
}

nlohmann::json PagmoSettings::to_json() const {
  nlohmann::json j{{"backend", "pagmo"},
                   {"algorithm", algorithm},
                   {"population", population},
                   {"generations", generations},
                   {"unconstrain", unconstrain},
                   {"feasibility_tolerance", feasibility_tolerance},
                   {"budget", budget_to_json(budget)}};
  if (unconstrain == "weighted" || !weights.empty()) j["weights"] = weights;
  const AlgorithmInfo* info = find_algorithm(algorithm);
  if (info == nullptr) return j;
  const auto put = [&](const char* field, const nlohmann::json& value) {
    if (uses(*info, field)) j[field] = value;
  };
  put("variant", variant);
  put("neighbourhood", neighbourhood);
  put("neighbourhood_size", neighbourhood_size);
  put("inertia", inertia);
  put("cognitive", cognitive);
  put("social", social);
  put("max_velocity", max_velocity);
  put("F", differential_weight);
  put("CR", crossover);
  put("variant_adptv", variant_adptv);
  put("allowed_variants", allowed_variants);
  put("ftol", ftol);
  put("xtol", xtol);
  put("memory", memory);
  put("cc", cc);
  put("cs", cs);
  put("c1", c1);
  put("cmu", cmu);
  put("sigma0", sigma0);
  put("eta_mu", eta_mu);
  put("eta_sigma", eta_sigma);
  put("eta_b", eta_b);
  put("force_bounds", force_bounds);
  put("limit", limit);
  return j;
}

// ---- the solver --------------------------------------------------------------------------------

struct PagmoSolver::Workspace {
  /// Kept between solves only with settings.memory (pagmo's state is sized by the dimension).
  std::optional<pagmo::algorithm> algorithm;
  int dimension = -1;
  /// The problem as pagmo evaluates it. Its StopToken ends evolve at the evaluation that
  /// reaches the target, spends the time or would exceed the evaluation budget: pagmo cannot be
  /// told to stop otherwise (and its "memory" chunking, evolve(gen = 1) repeated, would change
  /// the run: pso and pso_gen keep only the velocities between calls).
  EvaluationGuard guard{GuardOptions{/*keep_best=*/true, /*check_target=*/true,
                                     /*throw_on_stop=*/true}};
};

namespace {

/// Generations completed: the evaluations after the initial population, in whole generations.
std::int64_t generations_done(const EvaluationGuard& guard, const PagmoSettings& s,
                              const AlgorithmInfo& info) {
  return std::max<std::int64_t>(0, guard.evaluations() - s.population) /
         evaluations_per_generation(info, s.population);
}

/// Uniform in the box from our stream (every individual drawn, so that the others do not depend
/// on the number of starts), the first replaced by the starts clipped into the bounds.
std::vector<pagmo::vector_double> initial_individuals(const Problem& problem,
                                                      const SolveRequest& request, int population) {
  Xoshiro256pp rng(request.seed);
  const auto size = static_cast<std::size_t>(population);
  std::vector<pagmo::vector_double> individuals(
      size, pagmo::vector_double(static_cast<std::size_t>(problem.dimension())));
  for (auto& x : individuals) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto d = static_cast<Eigen::Index>(i);
      x[i] = rng.uniform(problem.lower()[d], problem.upper()[d]);
    }
  }
  for (std::size_t k = 0; k < std::min(request.starts.size(), size); ++k) {
    individuals[k] =
        to_pagmo(request.starts[k].cwiseMax(problem.lower()).cwiseMin(problem.upper()));
  }
  return individuals;
}

/// The run's status and its description, from how it ended.
struct Outcome {
  Status status = Status::kFailed;
  std::string why;
};

Outcome outcome_of(const EvaluationGuard& guard, const PagmoSettings& s, const AlgorithmInfo& info,
                   const GenerationPlan& plan) {
  const std::int64_t planned = s.population + evaluations_per_generation(info, s.population) *
                                                  static_cast<std::int64_t>(plan.generations);
  const std::optional<Status>& stop = guard.stop_reason();
  Outcome o;
  if (stop == Status::kTargetReached || stop == Status::kMaxTime) {
    o = {*stop, guard.stop_message()};
  } else if (!stop && info.has_tolerances && guard.evaluations() < planned) {
    // evolve returned before its generations: the algorithm's own ftol/xtol test ended it.
    o = {Status::kConverged, "population flat: ftol " + number_text(s.ftol) + " / xtol " +
                                 number_text(s.xtol) + " met"};
  } else if (stop || plan.by_evaluations) {
    o = {Status::kMaxEvaluations, s.budget.spent_text(Status::kMaxEvaluations)};
  } else {
    o = {Status::kMaxIterations, std::to_string(plan.generations) + " generations done"};
  }
  o.why += " after " + std::to_string(generations_done(guard, s, info)) + " generations of " +
           std::to_string(s.population) + " (" + std::to_string(guard.evaluations()) +
           " evaluations)";
  return o;
}

Eigen::VectorXd from_pagmo(const pagmo::vector_double& x) {
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

}  // namespace

PagmoSolver::PagmoSolver(PagmoSettings settings)
    : settings_(std::move(settings)), work_(std::make_unique<Workspace>()) {
  if (const std::string error = settings_.validation_error(); !error.empty()) {
    throw std::invalid_argument("PagmoSettings: " + error);
  }
}

PagmoSolver::~PagmoSolver() = default;

Result PagmoSolver::solve(const Problem& problem, const SolveRequest& request) {
  Workspace& w = *work_;
  EvaluationGuard& guard = w.guard;
  guard.arm(problem, settings_.budget, settings_.feasibility_tolerance, request.record_trace);
  Proposal proposal;
  const std::string label = "pagmo " + settings_.algorithm;
  const AlgorithmInfo& info = *find_algorithm(settings_.algorithm);  // validated
  try {
    if (const std::string bad = start_error(request, problem.dimension()); !bad.empty()) {
      proposal.message = label + ": " + bad;
      return finish_result(guard, std::move(proposal));
    }
    const GenerationPlan plan = plan_generations(settings_, info);
    const pagmo::problem evaluated{
        ClippedUdp{ProblemUdp{&guard}, penalised_problem(guard, settings_),
                   to_pagmo(problem.lower()), to_pagmo(problem.upper())}};

    // The algorithm: fresh for every solve, or kept with its adapted state (memory; pagmo's
    // state is sized by the dimension), then seeded so that the random stream is the solve's.
    if (!settings_.memory || !w.algorithm || w.dimension != problem.dimension()) {
      w.algorithm = make_algorithm(settings_, plan.generations);
      w.dimension = problem.dimension();
    }
    pagmo::algorithm& algorithm = *w.algorithm;
    algorithm.set_seed(static_cast<unsigned>(stream_seed(request.seed, 1) >> 32));

    const std::vector<pagmo::vector_double> individuals =
        initial_individuals(problem, request, settings_.population);
    std::optional<double> champion_fitness;
    try {
      pagmo::population pop{evaluated, 0u, static_cast<unsigned>(stream_seed(request.seed, 2))};
      for (const auto& x : individuals) pop.push_back(x);
      pop = algorithm.evolve(pop);
      // pagmo's champion (the best individual ever, by the penalised fitness) is its answer.
      proposal.x = from_pagmo(pop.champion_x());
      champion_fitness = pop.champion_f()[0];
      proposal.authoritative = true;
    } catch (const EvaluationGuard::StopToken&) {
      // Target, time or the evaluation budget: the population is lost with evolve's stack, and
      // the answer is the guard's best feasible point; with none, the first point evaluated.
      if (!guard.has_best()) proposal.x = from_pagmo(individuals.front());
    }
    const Outcome outcome = outcome_of(guard, settings_, info, plan);
    proposal.status = outcome.status;
    proposal.message = algorithm.get_name() + ": " + outcome.why;
    if (problem.num_equalities() + problem.num_inequalities() > 0) {
      proposal.message += "; constraints by unconstrain \"" + settings_.unconstrain + "\"";
      if (champion_fitness) proposal.message += ", fitness " + number_text(*champion_fitness);
    }
  } catch (const std::exception& e) {
    guard.fail(library_words(e));
    proposal.message = label + ": " + library_words(e);
    w.algorithm.reset();  // its state may be half-updated: the next solve starts afresh
  } catch (...) {
    guard.fail("unknown exception");
    proposal.message = label + ": unknown exception";
    w.algorithm.reset();
  }
  proposal.iterations = generations_done(guard, settings_, info);
  return finish_result(guard, std::move(proposal));
}

std::unique_ptr<Solver> make_pagmo_solver(const nlohmann::json& spec, const std::string& path) {
  return std::make_unique<PagmoSolver>(PagmoSettings::from_json(spec, path));
}

}  // namespace etdmpc::solvers
