#include "problems/central_fhocp.hpp"

#include <stdexcept>

#include "problems/no_fly_zone.hpp"
#include "problems/plan_terms.hpp"
#include "problems/prediction.hpp"
#include "problems/zone_clearance.hpp"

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

int rows_per_agent(const CentralFhocpData& d) {
  return 2 * d.intervals +
         (d.zone_model == ZoneModel::kClearanceConstraint
              ? clearance_constraint_count(d.intervals, d.substeps, d.zones.size())
              : 0);
}

}  // namespace

CentralFhocp::CentralFhocp(CentralFhocpData data)
    : solvers::Problem(all_control_bounds(data, -1.0), all_control_bounds(data, +1.0),
                       rows_per_agent(data) * data.num_agents()),
      data_(std::move(data)) {
  if (data_.edges.size() != data_.edge_offsets.size() ||
      data_.reference.size() != static_cast<std::size_t>(data_.num_nodes()) ||
      (!data_.offset_rotation.empty() &&
       data_.offset_rotation.size() != static_cast<std::size_t>(data_.num_nodes()))) {
    throw std::invalid_argument(
        "CentralFhocpData: edges/offsets, reference or offset_rotation size mismatch");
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
                    if (!uses_penalty()) return;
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
                 (positions[i * nodes + node] - positions[j * nodes + node] - data_.offset(e, node))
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

int CentralFhocp::constraints_per_agent() const { return rows_per_agent(data_); }

std::vector<NodeState>& CentralFhocp::tapes(const ConstVectorRef& x) const {
  thread_local std::vector<NodeState> tape;
  const int nodes = data_.num_nodes();
  tape.resize(static_cast<std::size_t>(data_.num_agents() * nodes));
  for (int i = 0; i < data_.num_agents(); ++i) {
    rollout_tape(data_.states[i], x.data() + static_cast<Eigen::Index>(i) * block_size(),
                 data_.intervals, data_.delta, data_.substeps, tape.data() + i * nodes);
  }
  return tape;
}

double CentralFhocp::cost_and_gradient(const ConstVectorRef& x, VectorRef gradient) const {
  const int n_agents = data_.num_agents();
  const int nodes = data_.num_nodes();
  const std::vector<NodeState>& tape = tapes(x);
  thread_local std::vector<NodeSensitivity> sensitivity;
  sensitivity.assign(tape.size(), NodeSensitivity{});
  double total = 0.0;
  for (int i = 0; i < n_agents; ++i) {
    const double* u = x.data() + static_cast<Eigen::Index>(i) * block_size();
    if (uses_penalty()) {
      for (int n = 1; n < nodes; ++n) {
        const NodeState& s = tape[i * nodes + n];
        for (const NoFlyZone& zone : data_.zones) {
          const PenaltyAndGradient z = zone_penalty_and_gradient(
              s.px, s.py, s.cos_theta, s.sin_theta, zone, data_.weights.mu);
          total += z.value;
          NodeSensitivity& g = sensitivity[i * nodes + n];
          g.px += z.d_px;
          g.py += z.d_py;
          g.theta += z.d_theta;
        }
      }
    }
    total += control_effort(u, data_.intervals, data_.delta, data_.weights.gamma, data_.limits);
  }
  auto position = [&](int agent, int node) {
    const NodeState& s = tape[agent * nodes + node];
    return Eigen::Vector2d(s.px, s.py);
  };
  auto add = [&](int agent, int node, const Eigen::Vector2d& g) {
    NodeSensitivity& s = sensitivity[agent * nodes + node];
    s.px += g.x();
    s.py += g.y();
  };
  for (int node = 0; node < nodes; ++node) {  // (16)
    const double w = quadrature_[node];
    double running = 0.0;
    for (std::size_t e = 0; e < data_.edges.size(); ++e) {
      const auto [i, j] = data_.edges[e];
      const Eigen::Vector2d r = position(i, node) - position(j, node) - data_.offset(e, node);
      running += data_.weights.alpha * r.squaredNorm();
      add(i, node, 2.0 * w * data_.weights.alpha * r);
      add(j, node, -2.0 * w * data_.weights.alpha * r);
    }
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (int i = 0; i < n_agents; ++i) centroid += position(i, node);
    centroid /= n_agents;
    const Eigen::Vector2d r = centroid - data_.reference[node];
    running += data_.weights.beta * r.squaredNorm();
    for (int i = 0; i < n_agents; ++i) add(i, node, 2.0 * w * data_.weights.beta / n_agents * r);
    total += w * running;
  }
  gradient.setZero();
  for (int i = 0; i < n_agents; ++i) {
    const Eigen::Index offset = static_cast<Eigen::Index>(i) * block_size();
    rollout_adjoint(tape.data() + i * nodes, sensitivity.data() + i * nodes, nodes - 1,
                    x.data() + offset, data_.intervals, data_.delta, data_.substeps,
                    gradient.data() + offset);
    add_control_effort_gradient(x.data() + offset, data_.intervals, data_.delta,
                                data_.weights.gamma, data_.limits, gradient.data() + offset);
  }
  return total;
}

void CentralFhocp::inequalities(const ConstVectorRef& x, VectorRef c) const {
  const int rows = constraints_per_agent();
  const bool clearance = rows > 2 * data_.intervals;
  const int nodes = data_.num_nodes();
  const std::vector<NodeState>* tape = clearance ? &tapes(x) : nullptr;
  for (int i = 0; i < data_.num_agents(); ++i) {
    const Eigen::Index offset = static_cast<Eigen::Index>(i) * block_size();
    double* out = c.data() + static_cast<Eigen::Index>(i) * rows;
    airspeed_constraints(data_.states[i].v, x.data() + offset, data_.intervals, data_.delta,
                         data_.limits, out);
    if (clearance) {
      clearance_constraints(tape->data() + i * nodes, nodes - 1, data_.zones, data_.zone_margin,
                            out + 2 * data_.intervals);
    }
  }
}

void CentralFhocp::inequality_jacobian(const ConstVectorRef& x, MatrixRef jacobian) const {
  const int rows = constraints_per_agent();
  const int k2 = 2 * data_.intervals;
  const int nodes = data_.num_nodes();
  const std::vector<NodeState>* tape = rows > k2 ? &tapes(x) : nullptr;
  jacobian.setZero();
  for (int i = 0; i < data_.num_agents(); ++i) {
    auto block = jacobian.block(static_cast<Eigen::Index>(i) * rows,
                                static_cast<Eigen::Index>(i) * block_size(), rows, block_size());
    airspeed_jacobian(data_.intervals, data_.delta, block.topRows(k2));
    if (tape != nullptr) {
      clearance_jacobian(tape->data() + i * nodes,
                         x.data() + static_cast<Eigen::Index>(i) * block_size(), data_.intervals,
                         data_.delta, data_.substeps, data_.zones, block.bottomRows(rows - k2));
    }
  }
}

}  // namespace etdmpc::problems
