#pragma once
// How a backend's answer becomes the Result, the same way for every backend. The backend says
// what its library ended with, in the library's words (a Proposal); finish_result adds what the
// EvaluationGuard saw:
//  - status: the guard's recorded stop (a budget, the target, a failure) overrides the library's
//    own ending, since a library we stopped may report anything (a failed line search, a
//    restoration failure, a forced stop);
//  - point: the library's, clipped into the bounds, when the library ended by itself
//    (authoritative) and the point is usable (finite cost, max violation within the guard's
//    feasibility tolerance): the library ranks points by its own merit (a KKT test, a penalised
//    fitness), which may rightly put a point above one of lower cost that is feasible only
//    within the tolerance.
//    Otherwise the better of the library's usable point and the guard's best feasible one (the
//    library's on a tie), the guard's when the library's is not usable or absent, and the
//    library's when the guard has none; for kFailed (x only for the record) the guard's when it
//    has one. "; x is the best feasible point evaluated" is added when the guard's point replaced
//    the library's;
//  - verdict: a usable status whose point violates the constraints by more than the tolerance
//    becomes kInfeasible, one whose cost is not finite kFailed, one with no point at all kFailed;
//  - cost: f(x) as evaluated during the solve when it is known (the guard's best cost, or the
//    backend's value at the library's point), otherwise computed once more on the problem itself
//    and not counted (a throwing problem gives +inf): at most one evaluation after the solve,
//    which Result::evaluations does not count; +inf for kFailed;
//  - evaluations, seconds and the trace: the guard's.
// Then a backend is only the translation of its library's API: settings, the library calls, and
// the library's codes mapped to a Status and a message.
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "solvers/evaluation_guard.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::solvers {

struct Proposal {
  Status status = Status::kFailed;  ///< the library's own ending, in our terms
  std::string message;              ///< the library's words (the backend's prefix included)
  Eigen::VectorXd x;                ///< the library's point; empty (or not finite) when none
  std::optional<double> cost;       ///< f(x) when the backend knows it (PSO's J at gbest,
                                    ///< Ipopt's cost at its final point)
  bool authoritative = false;       ///< the library ended by itself: its usable point stands
  std::int64_t iterations = 0;      ///< Result::iterations, in the library's sense
};

/// The Result of the solve the guard watched. Never throws.
Result finish_result(EvaluationGuard& guard, Proposal proposal);

}  // namespace etdmpc::solvers
