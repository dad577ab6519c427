#pragma once
// The air and the sensors (problems::Wind, problems::SensorNoise; docs/network.md): wind that
// pushes each UAV on the plant — the controllers do not model it — and the noise on each UAV's
// measurement of its own state. Draws come from streams keyed by (seed, agent, step), so a flight
// reproduces whatever the thread count.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "problems/imperfections.hpp"
#include "problems/unicycle.hpp"

namespace etdmpc::mpc {

/// Two independent standard normal draws from the stream keyed by (seed, key1, key2)
/// (Box-Muller on xoshiro256++ uniforms).
Eigen::Vector2d standard_normal_pair(std::uint64_t seed, std::uint64_t key1, std::uint64_t key2);

/// The wind on each UAV: the constant part plus its own Ornstein-Uhlenbeck gust per axis,
/// stepped exactly at each plant sub-step h: g' = a g + s sqrt(1 - a^2) xi, a = exp(-h / tau),
/// starting from its stationary law N(0, s^2).
class WindField {
 public:
  WindField(const problems::Wind& wind, std::uint64_t seed, int agents, double substep);
  bool active() const { return wind_.active(); }
  /// The wind on agent i over its current sub-step, m/s.
  Eigen::Vector2d at(int agent) const { return mean_ + gust_[agent]; }
  /// Moves agent i's gust on to its next sub-step.
  void advance(int agent);

 private:
  problems::Wind wind_;
  std::uint64_t seed_ = 0;
  Eigen::Vector2d mean_{0.0, 0.0};
  double decay_ = 0.0, kick_ = 0.0;
  std::vector<Eigen::Vector2d> gust_;
  std::vector<std::uint64_t> steps_;
};

/// What agent i measures of its own state `truth` at update instant `instant`: the truth plus
/// N(0, sigma^2) noise on each component (the truth itself when the noise is off); the speed is
/// kept >= 0.
problems::UnicycleState<double> measured_state(const problems::SensorNoise& noise,
                                               std::uint64_t seed, int agent, int instant,
                                               const problems::UnicycleState<double>& truth);

}  // namespace etdmpc::mpc
