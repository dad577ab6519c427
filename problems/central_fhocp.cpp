#include "problems/central_fhocp.hpp"

#include <stdexcept>

#include "problems/no_fly_zone.hpp"
#include "problems/plan_terms.hpp"
#include "problems/prediction.hpp"

namespace etdmpc::problems {
namespace {

Eigen::VectorXd all_control_bounds(const CentralFhocpData& d, double sign) {
  Eigen::VectorXd b(2 * d.intervals * d.num_agents());
  for (Eigen::Index k = 0; k < b.size(); k += 2) {
    b[k] = sign * d.limits.a_max;
    b[k + 1] = sign * d.limits.omega_max;
  }
  return b;
}

}  // namespace

CentralFhocp::CentralFhocp(CentralFhocpData data)
    : solvers::Problem(all_control_bounds(data, -1.0), all_control_bounds(data, +1.0),
                       2 * data.intervals * data.num_agents()),
      data_(std::move(data)) {
  if (data_.edges.size() != data_.edge_offsets.size() ||
      data_.reference.size() != static_cast<std::size_t>(data_.num_nodes())) {
    throw std::invalid_argument("CentralFhocpData: edges/offsets or reference size mismatch");
  }
  for (const auto& [i, j] : data_.edges) {
    if (i < 0 || j < 0 || i >= data_.num_agents() || j >= data_.num_agents() || i == j) {
      throw std::invalid_argument("CentralFhocpData: edge out of range");
    }
  }
  const double h = data_.delta / data_.substeps;
  quadrature_.assign(static_cast<std::size_t>(data_.num_nodes()), h);
  quadrature_.front() = quadrature_.back() = h / 2;
}

double CentralFhocp::cost(const ConstVectorRef& x) const {
  const int n_agents = data_.num_agents();
  const int nodes = data_.num_nodes();
  // Every agent's node positions, in a per-thread buffer that only ever grows: the cost couples
  // all agents at each node, so the rollouts are stored before the running cost is summed.
  thread_local std::vector<Eigen::Vector2d> positions;
  positions.resize(static_cast<std::size_t>(n_agents * nodes));
  double total = 0.0;
  for (int i = 0; i < n_agents; ++i) {
    const double* u = x.data() + static_cast<Eigen::Index>(i) * block_size();
    Eigen::Vector2d* track = positions.data() + static_cast<std::ptrdiff_t>(i) * nodes;
    track[0] = {data_.states[i].px, data_.states[i].py};
    rollout_nodes(data_.states[i], u, data_.intervals, data_.delta, data_.substeps,
                  [&](int node, const NodeState& s) {
                    track[node] = {s.px, s.py};
                    for (const NoFlyZone& zone : data_.zones) {
                      total += zone_penalty(s.px, s.py, s.cos_theta, s.sin_theta, zone,
                                            data_.weights.mu);
                    }
                  });
    total += control_effort(u, data_.intervals, data_.delta, data_.weights.gamma, data_.limits);
  }
  for (int node = 0; node < nodes; ++node) {  // (16)
    double running = 0.0;
    for (std::size_t e = 0; e < data_.edges.size(); ++e) {
      const auto [i, j] = data_.edges[e];
      running += data_.weights.alpha *
                 (positions[i * nodes + node] - positions[j * nodes + node] - data_.edge_offsets[e])
                     .squaredNorm();
    }
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (int i = 0; i < n_agents; ++i) centroid += positions[i * nodes + node];
    centroid /= n_agents;
    running += data_.weights.beta * (centroid - data_.reference[node]).squaredNorm();
    total += quadrature_[node] * running;
  }
  return total;
}

void CentralFhocp::inequalities(const ConstVectorRef& x, VectorRef c) const {
  for (int i = 0; i < data_.num_agents(); ++i) {
    const Eigen::Index offset = static_cast<Eigen::Index>(i) * block_size();
    airspeed_constraints(data_.states[i].v, x.data() + offset, data_.intervals, data_.delta,
                         data_.limits, c.data() + offset);
  }
}

}  // namespace etdmpc::problems
