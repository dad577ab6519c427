#include "mpc/disturbances.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "solvers/random.hpp"

namespace etdmpc::mpc {
namespace {

constexpr std::uint64_t kWindKey = 0x77696E64;   // "wind"
constexpr std::uint64_t kNoiseKey = 0x6E6F6973;  // "nois"

}  // namespace

Eigen::Vector2d standard_normal_pair(std::uint64_t seed, std::uint64_t key1, std::uint64_t key2) {
  solvers::Xoshiro256pp rng(solvers::stream_seed(seed, key1, key2));
  const double u1 = 1.0 - rng.uniform();  // in (0, 1]: log is finite
  const double u2 = rng.uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  return {r * std::cos(2.0 * std::numbers::pi * u2), r * std::sin(2.0 * std::numbers::pi * u2)};
}

WindField::WindField(const problems::Wind& wind, std::uint64_t seed, int agents, double substep)
    : wind_(wind), seed_(solvers::stream_seed(seed, kWindKey)) {
  const double direction = wind.direction_deg * std::numbers::pi / 180.0;
  mean_ = wind.speed * Eigen::Vector2d(std::cos(direction), std::sin(direction));
  decay_ = std::exp(-substep / wind.gust_time);
  kick_ = wind.gust * std::sqrt(1.0 - decay_ * decay_);
  gust_.assign(static_cast<std::size_t>(agents), Eigen::Vector2d::Zero());
  steps_.assign(static_cast<std::size_t>(agents), 0);
  if (wind.gust > 0.0) {
    for (int i = 0; i < agents; ++i) {
      gust_[i] = wind.gust * standard_normal_pair(seed_, static_cast<std::uint64_t>(i), 0);
    }
  }
}

void WindField::advance(int agent) {
  if (wind_.gust == 0.0) return;
  const std::uint64_t step = ++steps_[agent];
  gust_[agent] = decay_ * gust_[agent] +
                 kick_ * standard_normal_pair(seed_, static_cast<std::uint64_t>(agent), step);
}

problems::UnicycleState<double> measured_state(const problems::SensorNoise& noise,
                                               std::uint64_t seed, int agent, int instant,
                                               const problems::UnicycleState<double>& truth) {
  if (!noise.active()) return truth;
  const std::uint64_t stream =
      solvers::stream_seed(seed, kNoiseKey, static_cast<std::uint64_t>(agent));
  const Eigen::Vector2d p = standard_normal_pair(stream, static_cast<std::uint64_t>(instant), 0);
  const Eigen::Vector2d hv = standard_normal_pair(stream, static_cast<std::uint64_t>(instant), 1);
  problems::UnicycleState<double> m = truth;
  m.px += noise.position * p.x();
  m.py += noise.position * p.y();
  m.theta += noise.heading * hv.x();
  m.v = std::max(0.0, m.v + noise.speed * hv.y());
  return m;
}

}  // namespace etdmpc::mpc
