// io::WakeProbe: each ping wakes the probe thread and returns the notify -> run delay, which
// lies within the ping itself; the probe ends promptly.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "topspin/io/wake_probe.h"

using topspin::io::WakeProbe;

TEST(WakeProbe, EveryPingIsAnsweredWithAFiniteDelay) {
  WakeProbe probe;
  std::vector<double> d;
  for (int i = 0; i < 50; ++i) {
    const double w = probe.ping(5.0);
    ASSERT_TRUE(std::isfinite(w));
    ASSERT_GE(w, 0.0) << "ping " << i << " timed out";
    d.push_back(w);
    // Let the probe thread fall asleep again, as between two frames.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::sort(d.begin(), d.end());
  // A wake-up, not the 5 s timeout nor a stale time: the median is below 50 ms even on a
  // loaded 2-core machine.
  EXPECT_LT(d[d.size() / 2], 0.05);
}

TEST(WakeProbe, TheDelayLiesWithinThePing) {
  // The measured wake-up is this ping's: never more than the ping took as seen from outside
  // (a stale or unset wake time would not be), never negative.
  WakeProbe probe;
  for (int i = 0; i < 30; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double w = probe.ping(5.0);
    const double outside = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_GE(w, 0.0);
    EXPECT_LE(w, outside) << "ping " << i;
    std::this_thread::sleep_for(std::chrono::microseconds(300 * (i % 4)));
  }
}

TEST(WakeProbe, EndsPromptlyWhileIdle) {
  const auto t0 = std::chrono::steady_clock::now();
  { WakeProbe probe; }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}
