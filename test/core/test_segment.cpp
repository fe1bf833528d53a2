// Segmentation of recordings into flights (issue 8 vocabulary): a table bounce stays inside a
// flight; a racket hit, a net hit, a ball leaving the table for the floor and a gap each end
// one. Every sequence is flown by the propagator (seeded random launch), 180 Hz, 1 mm noise.
#include <random>

#include <gtest/gtest.h>

#include "topspin/physics/propagator.h"
#include "topspin/tune/segment.h"

using namespace topspin;

namespace {

constexpr double kRate = 180.0;

struct Recorder {
  const physics::Model& model;
  std::mt19937 rng;
  io::Trajectory tr;
  Recorder(const physics::Model& m, unsigned seed) : model(m), rng(seed) { tr.id = "rec"; }

  double u(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

  /// Appends the flight from s0 for `duration` [s] (stops where the propagator reaches a
  /// terminal event: the states repeat); returns the last state appended.
  physics::BallState fly(const physics::BallState& s0, double duration) {
    physics::Propagator prop(model);
    const double t0 = tr.t.empty() ? 0.0 : tr.t.back() + 1.0 / kRate;
    std::vector<double> ts;
    for (double t = 0; t <= duration; t += 1.0 / kRate) ts.push_back(t);
    physics::BallState start = s0;
    start.t = 0.0;  // statesAt takes times relative to the start state's own
    const auto st = prop.statesAt(start, ts, 0.002);
    std::normal_distribution<double> n(0.0, 0.001);
    physics::BallState last = s0;
    for (size_t k = 0; k < st.size(); ++k) {
      if (k > 0 && st[k].p == st[k - 1].p) break;  // terminal event
      tr.t.push_back(t0 + ts[k]);
      tr.p.push_back(st[k].p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
      last = st[k];
    }
    return last;
  }

  /// A served ball from the far side toward -x that bounces once on the robot's half.
  physics::BallState serve() {
    physics::BallState s;
    s.p = Eigen::Vector3d(u(1.3, 1.6), u(-0.3, 0.3), u(0.28, 0.36));
    s.v = Eigen::Vector3d(u(-5.4, -4.6), u(-0.3, 0.3), u(1.6, 2.0));
    s.w = Eigen::Vector3d(0, u(-100, 100), 0);
    return s;
  }
};

std::vector<tune::Flight> cut(const io::Trajectory& tr, const physics::Model& m) {
  return tune::segmentFlights({tr}, m);
}

}  // namespace

TEST(Segment, ABounceOnTheTableStaysInsideOneFlight) {
  const physics::Model m = physics::preset("topspin");
  Recorder rec(m, 101);
  rec.fly(rec.serve(), 0.62);
  const auto f = cut(rec.tr, m);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].bounces, 1);
  EXPECT_EQ(f[0].end, tune::SplitReason::kEnd);
  EXPECT_EQ(f[0].data.size(), rec.tr.size());
}

TEST(Segment, ARacketHitStartsANewFlight) {
  const physics::Model m = physics::preset("topspin");
  Recorder rec(m, 202);
  physics::BallState s = rec.fly(rec.serve(), 0.6);  // after the bounce, near the end line
  const size_t before = rec.tr.size();
  // The racket sends it back toward +x, upward.
  s.v = Eigen::Vector3d(rec.u(4.0, 6.0), rec.u(-0.5, 0.5), rec.u(1.0, 2.0));
  s.w = Eigen::Vector3d(0, rec.u(50, 150), 0);
  rec.fly(s, 0.3);
  const auto f = cut(rec.tr, m);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].end, tune::SplitReason::kRacketHit);
  EXPECT_EQ(f[0].bounces, 1);
  // The cut is within a sample or two of the hit, and the second flight flies toward +x.
  EXPECT_NEAR(static_cast<double>(f[0].data.size()), static_cast<double>(before), 2.0);
  EXPECT_GT(f[1].data.p.back().x(), f[1].data.p.front().x());
}

TEST(Segment, ANetHitEndsTheFlightAndWhatDropsFromTheNetIsNoFlight) {
  const physics::Model m = physics::preset("topspin");
  Recorder rec(m, 303);
  // A low ball from the far side that flies into the net.
  physics::BallState s;
  s.p = Eigen::Vector3d(rec.u(0.5, 0.7), rec.u(-0.3, 0.3), rec.u(0.10, 0.14));
  s.v = Eigen::Vector3d(rec.u(-4.5, -3.5), rec.u(-0.2, 0.2), rec.u(0.1, 0.4));
  physics::BallState at_net = rec.fly(s, 0.6);
  ASSERT_LT(at_net.p.x(), m.rebound.radius + 0.03) << "the ball did not reach the net";
  ASSERT_LT(at_net.p.z(), m.table.net_height + m.rebound.radius);
  const size_t before = rec.tr.size();
  // It drops from the net, slightly back toward +x, onto the table, and rolls away slowly.
  at_net.p.x() = m.rebound.radius + 0.002;
  at_net.v = Eigen::Vector3d(rec.u(0.1, 0.4), rec.u(-0.1, 0.1), rec.u(-0.5, 0.0));
  at_net.w.setZero();
  rec.fly(at_net, 0.15);
  const auto f = cut(rec.tr, m);
  ASSERT_GE(f.size(), 1u);
  EXPECT_EQ(f[0].end, tune::SplitReason::kNetHit);
  EXPECT_NEAR(static_cast<double>(f[0].data.size()), static_cast<double>(before), 3.0);
  EXPECT_EQ(f.size(), 1u) << "the drop from the net was kept as a flight";
}

TEST(Segment, ABallLeavingTheTableForTheFloorEndsTheFlightBeforeItFalls) {
  const physics::Model m = physics::preset("topspin");
  Recorder rec(m, 404);
  physics::BallState s = rec.serve();
  rec.fly(s, 1.2);  // past the end line, down to the floor
  ASSERT_LT(rec.tr.p.back().z(), -0.3) << "the ball did not fall below the table";
  const auto f = cut(rec.tr, m);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].end, tune::SplitReason::kLeftTable);
  EXPECT_EQ(f[0].bounces, 1);
  for (const auto& p : f[0].data.p) EXPECT_GT(p.z(), m.table.surface_z);
}

TEST(Segment, AGapSplitsAndShortPiecesAreDropped) {
  const physics::Model m = physics::preset("topspin");
  Recorder rec(m, 505);
  rec.fly(rec.serve(), 0.5);
  io::Trajectory tr = rec.tr;
  std::mt19937 rng(505);
  const size_t at = std::uniform_int_distribution<size_t>(30, tr.size() - 30)(rng);
  for (size_t k = at; k < tr.size(); ++k) tr.t[k] += 0.2;
  auto f = cut(tr, m);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].end, tune::SplitReason::kGap);
  EXPECT_EQ(f[0].data.size(), at);
  EXPECT_EQ(f[1].data.size(), tr.size() - at);
  // A piece shorter than min_samples after the gap is dropped.
  tr.t.resize(at + 5);
  tr.p.resize(at + 5);
  f = cut(tr, m);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].end, tune::SplitReason::kGap);
}
