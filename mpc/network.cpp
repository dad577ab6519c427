#include "mpc/network.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "solvers/random.hpp"

namespace etdmpc::mpc {
namespace {

// Keys that keep the network's streams apart from the solvers' (seed, agent, instant) streams.
constexpr std::uint64_t kLossKey = 0x6C6F7373;   // "loss"
constexpr std::uint64_t kBurstKey = 0x62757273;  // "burs"
constexpr std::uint64_t kDelayKey = 0x64656C61;  // "dela"

double uniform(std::uint64_t seed, int link, int instant) {
  solvers::Xoshiro256pp rng(solvers::stream_seed(seed, static_cast<std::uint64_t>(link),
                                                 static_cast<std::uint64_t>(instant)));
  return rng.uniform();
}

}  // namespace

LinkModel::LinkModel(const problems::NetworkModel& model, std::uint64_t seed,
                     const std::vector<std::vector<int>>& neighbors, double update_period,
                     const std::vector<std::vector<int>>& bridges)
    : model_(model),
      loss_seed_(solvers::stream_seed(seed, kLossKey)),
      burst_seed_(solvers::stream_seed(seed, kBurstKey)),
      delay_seed_(solvers::stream_seed(seed, kDelayKey)),
      delta_(update_period) {
  for (std::size_t j = 0; j < neighbors.size(); ++j) {
    first_link_.push_back(static_cast<int>(senders_.size()));
    for (int i : neighbors[j]) {
      senders_.push_back(static_cast<int>(j));
      receivers_.push_back(i);
    }
  }
  for (std::size_t j = 0; j < bridges.size(); ++j) {
    first_bridge_.push_back(static_cast<int>(senders_.size()));
    for (int i : bridges[j]) {
      senders_.push_back(static_cast<int>(j));
      receivers_.push_back(i);
    }
  }
  bad_.assign(senders_.size(), 0);
}

void LinkModel::advance(int instant) {
  if (instant != advanced_ + 1) throw std::logic_error("LinkModel: advance instants in order");
  advanced_ = instant;
  if (!model_.burst.active() || instant == 0) return;
  for (int l = 0; l < links(); ++l) {
    const double u = uniform(burst_seed_, l, instant);
    bad_[l] = bad_[l] ? (u >= model_.burst.leave) : (u < model_.burst.enter);
  }
}

MessageFate LinkModel::fate(int link, int instant) const {
  if (instant != advanced_) throw std::logic_error("LinkModel: fate of an instant not advanced to");
  MessageFate f;
  const double t = instant * delta_;
  for (const problems::LinkOutage& o : model_.outages) {
    // An instant inside [start, end), to within rounding of t = c delta.
    if (o.from == senders_[link] && o.to == receivers_[link] && t >= o.start_s - 1e-9 * delta_ &&
        t < o.end_s - 1e-9 * delta_) {
      f.lost = true;
    }
  }
  const double p = bad_[link] ? model_.burst.loss_bad : model_.loss;
  if (p > 0.0 && uniform(loss_seed_, link, instant) < p) f.lost = true;
  f.delay_periods = model_.delay_periods;
  if (model_.delay_jitter_periods > 0) {
    // Uniform on 0 .. jitter: floor(u (jitter + 1)), u in [0, 1).
    const double u = uniform(delay_seed_, link, instant);
    f.delay_periods += std::min(model_.delay_jitter_periods,
                                static_cast<int>(u * (model_.delay_jitter_periods + 1)));
  }
  return f;
}

std::vector<char> admitted(const problems::NetworkModel& model, std::span<const DueMessage> due) {
  std::vector<char> in(due.size(), 1);
  if (model.bandwidth == 0) return in;
  std::vector<std::size_t> order(due.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const bool by_staleness = model.priority == problems::BandwidthPriority::kStaleness;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const DueMessage &x = due[a], &y = due[b];
    if (by_staleness && x.staleness != y.staleness) return x.staleness > y.staleness;
    if (x.sender != y.sender) return x.sender < y.sender;
    return x.receiver < y.receiver;
  });
  std::vector<int> served;  // per receiver (or one counter for the network)
  for (const DueMessage& m : due)
    served.resize(std::max<std::size_t>(served.size(), m.receiver + 1));
  if (served.empty()) served.resize(1);
  const bool per_receiver = model.bandwidth_scope == problems::BandwidthScope::kReceiver;
  for (std::size_t k : order) {
    int& count = served[per_receiver ? due[k].receiver : 0];
    in[k] = count < model.bandwidth;
    count += in[k];
  }
  return in;
}

std::int64_t message_bytes(int entries, int intervals) {
  return static_cast<std::int64_t>(entries) *
         (4 + 8 * (1 + 4 + 2 * static_cast<std::int64_t>(intervals)));
}

}  // namespace etdmpc::mpc
