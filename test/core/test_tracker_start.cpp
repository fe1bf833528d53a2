// pantilt::judgeStart: a pan-tilt tracker keeps the arc that flew through a bounce while the
// filter's post-bounce velocity is uncertain (same flight), drops it when the filter restarts
// on a new ball (a new trajectory id: an old arc must not lead the head after a new throw),
// and ignores a start of the same flight below the contact height still descending.
#include <gtest/gtest.h>

#include <cmath>

#include "topspin/physics/model.h"
#include "topspin/pantilt/tracker_start.h"

using namespace topspin;
using namespace topspin::pantilt;

namespace {

TrackerStart start(double t, double z, double vz, double sigma, int id) {
  TrackerStart s;
  s.state.t = t;
  s.state.p = Eigen::Vector3d(-0.6, 0.1, z);
  s.state.v = Eigen::Vector3d(-3.0, 0.0, vz);
  s.velocity_sigma = sigma;
  s.trajectory_id = id;
  return s;
}

}  // namespace

TEST(TrackerStart, KeepsTheArcThroughABounceAndDropsItOnANewFlight) {
  const physics::Model model = physics::loadModel("topspin");
  const double max_sigma = 0.3;
  const TrackerStart current = start(1.000, 0.10, -2.5, 0.08, 3);
  // An ordinary newer state of the same flight replaces it.
  EXPECT_EQ(judgeStart(start(1.008, 0.08, -2.6, 0.08, 3), &current, max_sigma, model), StartUse::kUse);
  // Older than the one in use: kept.
  EXPECT_EQ(judgeStart(start(0.992, 0.12, -2.4, 0.08, 3), &current, max_sigma, model),
            StartUse::kKeepCurrent);
  // Just after a bounce the filter's velocity σ is 0.3-0.6 m/s: the arc in use stays.
  EXPECT_EQ(judgeStart(start(1.016, 0.03, 2.5, 0.54, 3), &current, max_sigma, model),
            StartUse::kKeepCurrent);
  // A new flight (the filter restarted on a new ball), its velocity not known yet: nothing.
  EXPECT_EQ(judgeStart(start(1.016, 0.30, 1.0, 5.0, 4), &current, max_sigma, model), StartUse::kDrop);
  EXPECT_EQ(judgeStart(start(1.016, 0.30, 1.0, 5.0, 4), nullptr, max_sigma, model), StartUse::kDrop);
  // A new flight whose velocity is known: used at once, the old arc replaced.
  EXPECT_EQ(judgeStart(start(1.016, 0.30, 1.0, 0.2, 4), &current, max_sigma, model), StartUse::kUse);
  // Same flight, below the contact height (r = 0.02 m) and still descending over the table:
  // flown on it would pass through the table; the arc in use stays.
  EXPECT_EQ(judgeStart(start(1.016, 0.018, -2.9, 0.08, 3), &current, max_sigma, model),
            StartUse::kKeepCurrent);
  // The same below the contact height but rising (after the bounce), or off the table: used.
  EXPECT_EQ(judgeStart(start(1.016, 0.018, 2.7, 0.08, 3), &current, max_sigma, model), StartUse::kUse);
  TrackerStart off = start(1.016, 0.018, -2.9, 0.08, 3);
  off.state.p.x() = -1.6;
  EXPECT_EQ(judgeStart(off, &current, max_sigma, model), StartUse::kUse);
  // A non-finite σ is not usable.
  EXPECT_EQ(judgeStart(start(1.016, 0.08, -2.6, std::nan(""), 4), &current, max_sigma, model),
            StartUse::kDrop);
  EXPECT_STREQ(toString(StartUse::kKeepCurrent), "keep the arc in use");
}
