// io::StampGate (issue 20 item 1): a future stamp never becomes "last", a jump or a clock going
// back restarts the order check, lag is flagged. Stamps of a stream at 150 Hz on a clock whose
// start is drawn (seeded), so the rules cannot depend on one particular epoch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "topspin/io/stamp_gate.h"

using topspin::io::StampGate;
using topspin::io::StampGateConfig;
using Verdict = StampGate::Verdict;

namespace {
constexpr double kDay = 86400.0;
constexpr double kYear2100 = 4102444800.0;  // 2100-01-01T00:00:00Z

double drawEpoch(unsigned seed) {
  std::mt19937 rng(seed);
  return std::uniform_real_distribution<double>(1.6e9, 1.9e9)(rng);
}
}  // namespace

TEST(StampGate, FutureStampsAreRefusedAndNeverBecomeLast) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const double t0 = drawEpoch(seed);
    for (double ahead : {0.6, 60.0, kDay}) {
      StampGate g;
      ASSERT_TRUE(g.check(t0, t0 + 0.001).accepted());
      const StampGate::Result bad = g.check(t0 + ahead, t0 + 0.002);
      EXPECT_EQ(bad.verdict, Verdict::kFuture) << ahead;
      EXPECT_NE(g.describe(bad, t0 + ahead, t0 + 0.002).find("ahead of the clock"),
                std::string::npos);
      EXPECT_DOUBLE_EQ(g.last(), t0);
      // Every later in-order stamp is still accepted (the freeze of issue 20).
      for (int k = 1; k <= 150; ++k) {
        const double t = t0 + k / 150.0;
        EXPECT_TRUE(g.check(t, t + 0.003).accepted()) << "ahead " << ahead << " k " << k;
      }
      EXPECT_EQ(g.refusedFuture(), 1);
      EXPECT_EQ(g.accepted(), 151);
    }
  }
}

TEST(StampGate, Year2100StampFirstIsRefused) {
  const double t0 = drawEpoch(7);
  StampGate g;
  EXPECT_EQ(g.check(kYear2100, t0).verdict, Verdict::kFuture);
  EXPECT_FALSE(g.haveLast());
  EXPECT_TRUE(g.check(t0, t0 + 0.01).accepted());
}

TEST(StampGate, SlightlyEarlyStampIsAcceptedWithinTheBound) {
  const double t0 = drawEpoch(8);
  StampGate g;
  EXPECT_TRUE(g.check(t0 + 0.4, t0).accepted());  // within max_future_s = 0.5
  EXPECT_EQ(g.check(t0 + 0.1, t0 + 0.1).verdict, Verdict::kNotAfter);
  EXPECT_TRUE(g.check(t0 + 0.41, t0 + 0.41).accepted());
}

TEST(StampGate, OutOfOrderAndDuplicatesAreRefused) {
  const double t0 = drawEpoch(9);
  StampGate g;
  ASSERT_TRUE(g.check(t0, t0).accepted());
  EXPECT_EQ(g.check(t0, t0 + 0.01).verdict, Verdict::kNotAfter);
  EXPECT_EQ(g.check(t0 - 0.1, t0 + 0.01).verdict, Verdict::kNotAfter);
  EXPECT_TRUE(g.check(t0 + 0.01, t0 + 0.02).accepted());
  EXPECT_EQ(g.refusedOrder(), 2);
  EXPECT_EQ(g.resets(), 0);
}

TEST(StampGate, ReplayFarBackRestartsTheOrder) {
  const double t0 = drawEpoch(10);
  StampGate g;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(g.check(t0 + k * 0.01, t0 + k * 0.01).accepted());
  // A replay stamped 100 s back on the live clock: a new stream, lagging.
  const StampGate::Result r = g.check(t0 - 100.0, t0 + 0.1);
  EXPECT_TRUE(r.accepted());
  EXPECT_TRUE(r.reset);
  EXPECT_TRUE(r.lagging);
  EXPECT_NEAR(r.lag, 100.1, 1e-6);
  EXPECT_NE(g.describe(r, t0 - 100.0, t0 + 0.1).find("behind the clock"), std::string::npos);
  EXPECT_TRUE(g.check(t0 - 99.99, t0 + 0.11).accepted());
  EXPECT_EQ(g.resets(), 1);
  EXPECT_GE(g.maxLag(), 100.0);
}

TEST(StampGate, ClockGoingBackRestartsTheOrder) {
  // A bag replayed with --clock: the receiver's sim clock and the stamps go back together,
  // by less than order_reset_s (so only the clock tells).
  const double t0 = drawEpoch(11);
  StampGate g;
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(g.check(t0 + k * 0.01, t0 + k * 0.01).accepted());
  const StampGate::Result r = g.check(t0 + 0.5, t0 + 0.5);
  EXPECT_TRUE(r.accepted());
  EXPECT_TRUE(r.reset);
  // The same stamp without the clock going back is out of order.
  StampGate h;
  ASSERT_TRUE(h.check(t0 + 0.99, t0 + 0.99).accepted());
  EXPECT_EQ(h.check(t0 + 0.5, t0 + 1.0).verdict, Verdict::kNotAfter);
}

TEST(StampGate, LongSilenceForwardRestartsWithoutRefusing) {
  const double t0 = drawEpoch(12);
  StampGate g;
  ASSERT_TRUE(g.check(t0, t0).accepted());
  const StampGate::Result r = g.check(t0 + 30.0, t0 + 30.0);
  EXPECT_TRUE(r.accepted());
  EXPECT_TRUE(r.reset);
  EXPECT_FALSE(r.lagging);
}

TEST(StampGate, NonFiniteAndZeroStampsAreRefused) {
  StampGate g;
  const double t0 = drawEpoch(13);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(), 0.0, -1.0}) {
    EXPECT_EQ(g.check(bad, t0).verdict, Verdict::kNonFinite) << bad;
  }
  EXPECT_FALSE(g.haveLast());
  EXPECT_EQ(g.refusedNonFinite(), 4);
}

TEST(StampGate, NoClockYetSkipsTheClockChecks) {
  // Sim time before the first /clock: ros::Time::now() is 0.
  StampGate g;
  EXPECT_TRUE(g.check(1000.0, 0.0).accepted());
  EXPECT_TRUE(g.check(1000.01, 0.0).accepted());
  EXPECT_EQ(g.check(1000.0, 0.0).verdict, Verdict::kNotAfter);
}

TEST(StampGateConfig, BadValuesAreNamed) {
  StampGateConfig c;
  EXPECT_EQ(c.check(), "");
  c.max_future_s = std::nan("");
  EXPECT_NE(c.check().find("max_future_s"), std::string::npos);
  c = StampGateConfig{};
  c.order_reset_s = 0.4;
  EXPECT_NE(c.check().find("order_reset_s"), std::string::npos);
  c = StampGateConfig{};
  c.max_lag_s = -1.0;
  EXPECT_NE(c.check().find("max_lag_s"), std::string::npos);
}

// io::FreshnessGate (issue 19): after a link outage the held-up backlog arrives at once; no
// result built on input more than the bound later than the stream's usual lag gets through,
// the input after the backlog does. A 150 Hz stream, 1 ms transport plus drawn jitter, a clock
// offset drawn in [-0.5, 0.5] s (the usual lag includes it), an outage of drawn length at a
// drawn time (seeded), the backlog delivered when the link comes back and processed at 0.2 ms a
// message.
TEST(FreshnessGate, TheBacklogOfAnOutageIsHeldBackAndTheStreamAfterItIsNot) {
  using topspin::io::FreshnessGate;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(seed);
    const double t0 = drawEpoch(seed);
    const double bound = 0.1;
    const double down = t0 + std::uniform_real_distribution<double>(0.5, 2.0)(rng);
    const double outage = std::uniform_real_distribution<double>(0.3, 1.5)(rng);
    const double offset = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
    std::uniform_real_distribution<double> jitter(0.0, 0.002);
    FreshnessGate g(bound);
    double busy_until = 0.0;  // the receiver processes one message at a time
    long backlog_late = 0, passed_after = 0;
    bool caught_up = false;
    for (int k = 0; k < 150 * 5; ++k) {
      const double stamp = t0 + k / 150.0;
      double arrive = stamp + 0.001 + jitter(rng);
      const bool in_outage = arrive >= down && arrive < down + outage;
      if (in_outage) arrive = down + outage;  // delivered when the link is back
      const double now = std::max(arrive, busy_until) + 0.0002 + offset;
      busy_until = now - offset;
      g.observe(stamp, now, k == 0);
      const bool ok = g.fresh(stamp, now);
      EXPECT_NEAR(g.lastLag(), now - stamp, 1e-6);
      // The usual lag is the offset plus the fastest transport (1.2-1.4 ms).
      const double late = now - stamp - offset - 0.0012;
      // What gets through is never later than the bound (give or take the jitter), and
      // everything on time gets through.
      if (late > bound + 0.003) {
        EXPECT_FALSE(ok) << "seed " << seed << " k " << k;
      }
      if (late < bound - 0.003) {
        EXPECT_TRUE(ok) << "seed " << seed << " k " << k;
      }
      if (in_outage && !ok) ++backlog_late;
      if (!in_outage && arrive > down + outage) {
        EXPECT_TRUE(ok) << "after the backlog, seed " << seed << " k " << k;
        caught_up = true;
        ++passed_after;
      }
    }
    EXPECT_TRUE(caught_up);
    EXPECT_GT(passed_after, 0);
    // Outside the outage the lateness is at most ~3 ms: only the backlog was held back.
    EXPECT_EQ(g.held(), backlog_late) << "seed " << seed;
    EXPECT_GT(g.held(), 150 * (outage - bound) - 3) << "seed " << seed;
    EXPECT_GT(g.maxHeldExcess(), outage - 0.05) << "seed " << seed;
    EXPECT_LE(g.maxHeldExcess(), outage + 0.2) << "seed " << seed;
    EXPECT_EQ(g.held() + g.passed(), 150 * 5);
    EXPECT_EQ(g.takeWindow(), g.held());
    EXPECT_EQ(g.takeWindow(), 0);
  }
}

TEST(FreshnessGate, AReplayOrAnOffsetClockIsNotLateAStepIsForgotten) {
  using topspin::io::FreshnessGate;
  const double t0 = drawEpoch(22);
  FreshnessGate g(0.1);
  // A stream lagging 100 s from its start (a replay, a sender's clock 100 s behind): on time.
  for (int k = 0; k < 300; ++k) {
    const double stamp = t0 - 100.0 + k / 150.0;
    g.observe(stamp, stamp + 100.001, k == 0);
    EXPECT_TRUE(g.fresh(stamp, stamp + 100.001)) << k;
  }
  EXPECT_NEAR(g.baseline(), 100.001, 1e-6);
  // Live again (the stamp-order check restarted: reset): the usual lag is learnt again.
  for (int k = 0; k < 300; ++k) {
    const double stamp = t0 + 10.0 + k / 150.0;
    g.observe(stamp, stamp + 0.001, k == 0);
    EXPECT_TRUE(g.fresh(stamp, stamp + 0.001)) << k;
  }
  EXPECT_NEAR(g.baseline(), 0.001, 1e-6);
  // The lag steps up by 0.5 s with no restart (a clock stepped): held back, then within the
  // window the step is the usual lag and the stream goes through again.
  long held = 0, first_ok = -1;
  for (int k = 0; k < 150 * 15; ++k) {
    const double stamp = t0 + 12.0 + k / 150.0;
    g.observe(stamp, stamp + 0.501, false);
    const bool ok = g.fresh(stamp, stamp + 0.501);
    if (!ok) ++held;
    if (ok && first_ok < 0) first_ok = k;
    if (first_ok >= 0) {
      EXPECT_TRUE(ok) << k;
    }
  }
  EXPECT_GT(held, 0);
  EXPECT_GT(first_ok, 0);
  EXPECT_LE(first_ok / 150.0, FreshnessGate::kBaselineWindowS + 0.1);
}

TEST(FreshnessGate, NoClockNonFiniteAndTheClockGoingBack) {
  using topspin::io::FreshnessGate;
  const double t0 = drawEpoch(21);
  FreshnessGate g(0.05);
  g.observe(t0, t0 + 0.002, true);
  EXPECT_TRUE(g.fresh(t0, t0 + 0.002));
  EXPECT_TRUE(g.fresh(t0, t0 + 0.0499));   // 47.9 ms late: within the bound
  EXPECT_FALSE(g.fresh(t0, t0 + 0.0531));  // 51.1 ms late
  EXPECT_NEAR(g.maxHeldExcess(), 0.0511, 1e-6);  // an epoch near 1.7e9 s: 1e-7 s resolution
  EXPECT_TRUE(g.fresh(t0, 0.0));            // no clock yet (sim time before /clock)
  EXPECT_FALSE(g.fresh(std::numeric_limits<double>::quiet_NaN(), t0));
  EXPECT_FALSE(g.fresh(std::numeric_limits<double>::infinity(), 0.0));
  EXPECT_EQ(g.held(), 3);
  EXPECT_EQ(g.passed(), 3);
  // The clock goes back (a bag replayed with --clock): the usual lag is learnt again.
  g.observe(1000.0, 1000.5, false);
  EXPECT_NEAR(g.baseline(), 0.5, 1e-9);
  EXPECT_TRUE(g.fresh(1000.0, 1000.5));
  g.setMaxLag(std::nan(""));  // a non-finite bound lets nothing through
  EXPECT_FALSE(g.fresh(1000.0, 1000.5));
}
