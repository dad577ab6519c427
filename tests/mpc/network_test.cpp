#include "mpc/network.hpp"

#include <set>

#include <gtest/gtest.h>

namespace etdmpc::mpc {
namespace {

// Three agents on a line 0 - 1 - 2: links 0->1, 1->0, 1->2, 2->1.
const std::vector<std::vector<int>> kLine = {{1}, {0, 2}, {1}};

TEST(LinkModel, NumbersTheDirectedLinksBySenderAndSlot) {
  const LinkModel links({}, 1, kLine, 0.5);
  ASSERT_EQ(links.links(), 4);
  EXPECT_EQ(links.link(1, 1), 2);
  EXPECT_EQ(links.sender(2), 1);
  EXPECT_EQ(links.receiver(2), 2);
  EXPECT_EQ(links.receiver(0), 1);
}

TEST(LinkModel, LossZeroDeliversEverythingAndLossOneNothing) {
  problems::NetworkModel none, all;
  all.loss = 1.0;
  LinkModel keeps(none, 7, kLine, 0.5), drops(all, 7, kLine, 0.5);
  for (int c = 0; c < 50; ++c) {
    keeps.advance(c);
    drops.advance(c);
    for (int l = 0; l < 4; ++l) {
      EXPECT_FALSE(keeps.fate(l, c).lost);
      EXPECT_TRUE(drops.fate(l, c).lost);
      EXPECT_EQ(keeps.fate(l, c).delay_periods, 0);
    }
  }
}

// Bernoulli loss: over 4 links x 5000 instants the share lost is p within 5 standard deviations
// (sd = sqrt(p (1 - p) / 20000) = 0.0032), and a fate depends only on (seed, link, instant).
TEST(LinkModel, BernoulliLossLosesTheStatedShareReproducibly) {
  problems::NetworkModel model;
  model.loss = 0.3;
  LinkModel a(model, 11, kLine, 0.5), b(model, 11, kLine, 0.5), other(model, 12, kLine, 0.5);
  int lost = 0, differ = 0;
  for (int c = 0; c < 5000; ++c) {
    a.advance(c);
    b.advance(c);
    other.advance(c);
    for (int l = 3; l >= 0; --l) {  // any order of asking gives the same fates
      lost += a.fate(l, c).lost;
      EXPECT_EQ(a.fate(l, c).lost, b.fate(l, c).lost);
      differ += a.fate(l, c).lost != other.fate(l, c).lost;
    }
  }
  EXPECT_NEAR(lost / 20000.0, 0.3, 5 * 0.0032);
  EXPECT_GT(differ, 1000);  // another seed, another pattern
}

// An outage of link 1 -> 2 over [2 s, 3 s) at delta = 0.5 s loses exactly what is sent at
// instants 4 and 5 on that link.
TEST(LinkModel, AnOutageLosesExactlyItsLinkAndItsInstants) {
  problems::NetworkModel model;
  model.outages.push_back({1, 2, 2.0, 3.0});
  LinkModel links(model, 1, kLine, 0.5);
  for (int c = 0; c < 10; ++c) {
    links.advance(c);
    for (int l = 0; l < 4; ++l) {
      EXPECT_EQ(links.fate(l, c).lost, l == 2 && (c == 4 || c == 5)) << l << " " << c;
    }
  }
}

// Gilbert-Elliott with enter = leave = 1: the chain flips at every instant from the good state at
// t_0, so with loss 0 in the good state and loss_bad = 1 exactly the odd instants are lost.
TEST(LinkModel, BurstLossFollowsTheTwoStateChain) {
  problems::NetworkModel model;
  model.burst = {1.0, 1.0, 1.0};
  LinkModel links(model, 3, kLine, 0.5);
  for (int c = 0; c < 12; ++c) {
    links.advance(c);
    for (int l = 0; l < 4; ++l) {
      EXPECT_EQ(links.in_burst(l), c % 2 == 1);
      EXPECT_EQ(links.fate(l, c).lost, c % 2 == 1) << l << " " << c;
    }
  }
}

TEST(LinkModel, DelayIsFixedPlusAUniformJitter) {
  problems::NetworkModel model;
  model.delay_periods = 2;
  model.delay_jitter_periods = 3;
  LinkModel links(model, 5, kLine, 0.5);
  std::set<int> seen;
  for (int c = 0; c < 400; ++c) {
    links.advance(c);
    for (int l = 0; l < 4; ++l) {
      const int d = links.fate(l, c).delay_periods;
      EXPECT_GE(d, 2);
      EXPECT_LE(d, 5);
      seen.insert(d);
    }
  }
  EXPECT_EQ(seen, (std::set<int>{2, 3, 4, 5}));
}

TEST(LinkModel, InstantsMustBeAdvancedInOrder) {
  LinkModel links({}, 1, kLine, 0.5);
  EXPECT_THROW(links.advance(1), std::logic_error);
  links.advance(0);
  EXPECT_THROW(links.fate(0, 1), std::logic_error);
}

// The priority orders worked by hand. Due: 0->1 (staleness 2), 2->1 (5), 3->1 (5), 0->2 (1).
const std::vector<DueMessage> kDue = {{0, 1, 2}, {2, 1, 5}, {3, 1, 5}, {0, 2, 1}};

TEST(Bandwidth, NoLimitAdmitsEverything) {
  EXPECT_EQ(admitted({}, kDue), (std::vector<char>{1, 1, 1, 1}));
}

TEST(Bandwidth, PerReceiverServesTheStalestSenderFirstThenTheLowestIndex) {
  problems::NetworkModel model;
  model.bandwidth = 1;
  // Receiver 1: 2 and 3 tie on staleness 5; the lower sender, 2, wins. Receiver 2: its only one.
  EXPECT_EQ(admitted(model, kDue), (std::vector<char>{0, 1, 0, 1}));
  model.bandwidth = 2;
  EXPECT_EQ(admitted(model, kDue), (std::vector<char>{0, 1, 1, 1}));
}

TEST(Bandwidth, NetworkWideCountsEveryReceiverTogether) {
  problems::NetworkModel model;
  model.bandwidth = 2;
  model.bandwidth_scope = problems::BandwidthScope::kNetwork;
  EXPECT_EQ(admitted(model, kDue), (std::vector<char>{0, 1, 1, 0}));
  model.bandwidth = 3;
  EXPECT_EQ(admitted(model, kDue), (std::vector<char>{1, 1, 1, 0}));
}

TEST(Bandwidth, IndexPriorityIsAFixedSlotOrder) {
  problems::NetworkModel model;
  model.bandwidth = 1;
  model.priority = problems::BandwidthPriority::kIndex;
  EXPECT_EQ(admitted(model, kDue), (std::vector<char>{1, 0, 0, 1}));
  model.bandwidth_scope = problems::BandwidthScope::kNetwork;
  model.bandwidth = 2;
  EXPECT_EQ(admitted(model, kDue), (std::vector<char>{1, 0, 0, 1}));  // 0->1, then 0->2
}

TEST(Network, AMessageCostsItsEntries) {
  // Per entry: id 4 bytes + (time, 4 state numbers, 2K = 16 controls) * 8 bytes = 172 bytes.
  EXPECT_EQ(message_bytes(1, 8), 172);
  EXPECT_EQ(message_bytes(3, 8), 516);
}

}  // namespace
}  // namespace etdmpc::mpc
