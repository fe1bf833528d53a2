// Scoring recorded predictions against the later observations (issue 8, bench playback): the
// measured bounce, arc interpolation across the bounce, and the score of predictions from the
// world's own model against those from a model with a seeded random drag and restitution
// error.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "topspin/physics/propagator.h"
#include "topspin/eval/playback_score.h"

using namespace topspin;

namespace {

constexpr double kRate = 150.0;

struct Recording {
  io::Trajectory obs;
  std::vector<physics::BallState> truth;  ///< the true state at each observation
  std::vector<double> true_bounce_t;
  std::vector<Eigen::Vector3d> true_bounce_p;
};

/// `shots` served balls, each bouncing once, separated by 0.4 s pauses, 1 mm noise.
Recording record(const physics::Model& world, int shots, unsigned seed) {
  std::mt19937 rng(seed);
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  std::normal_distribution<double> n(0.0, 0.001);
  physics::Propagator prop(world);
  Recording r;
  r.obs.id = "bag";
  double t0 = 10.0;
  for (int i = 0; i < shots; ++i) {
    physics::BallState s;
    s.t = t0;
    s.p = Eigen::Vector3d(u(1.3, 1.6), u(-0.3, 0.3), u(0.28, 0.36));
    s.v = Eigen::Vector3d(u(-5.4, -4.6), u(-0.3, 0.3), u(1.6, 2.0));
    s.w = Eigen::Vector3d(0, u(-120, 120), u(-30, 30));
    physics::FlyOptions fo;
    fo.hit_plane.enabled = false;
    fo.max_bounces = 1;
    fo.horizon = 0.75;
    const physics::FlightResult fr = prop.fly(s, fo);
    const physics::Event* b = fr.firstBounce();
    EXPECT_NE(b, nullptr);
    if (b) {
      r.true_bounce_t.push_back(b->before.t);
      r.true_bounce_p.push_back(b->before.p);
    }
    std::vector<double> ts;
    for (double t = 0; t < 0.75; t += 1.0 / kRate) ts.push_back(t);
    physics::BallState local = s;
    local.t = 0;
    const auto st = prop.statesAt(local, ts, 0.002);
    for (size_t k = 0; k < st.size(); ++k) {
      if (st[k].p.x() < -1.6) break;
      physics::BallState tr = st[k];
      tr.t = t0 + ts[k];
      r.truth.push_back(tr);
      r.obs.t.push_back(tr.t);
      r.obs.p.push_back(tr.p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    }
    t0 = r.obs.t.back() + 0.4;
  }
  return r;
}

/// Predictions by `model` from the true state at every 4th observation, arc at 10 ms.
std::vector<eval::RecordedPrediction> predictions(const Recording& r, const physics::Model& model) {
  physics::Propagator prop(model);
  std::vector<eval::RecordedPrediction> out;
  for (size_t k = 0; k < r.truth.size(); k += 4) {
    physics::FlyOptions fo;
    fo.hit_plane.enabled = false;
    fo.horizon = 0.6;
    fo.max_bounces = 1;
    const physics::FlightResult fr = prop.fly(r.truth[k], fo);
    eval::RecordedPrediction p;
    p.t_start = r.truth[k].t;
    for (const auto& s : fr.samples) {
      if (!p.times.empty() && s.t <= p.times.back()) continue;
      p.times.push_back(s.t);
      p.positions.push_back(s.p);
    }
    if (const physics::Event* b = fr.firstBounce()) {
      p.has_bounce = true;
      p.t_bounce = b->before.t;
      p.bounce_p = b->before.p;
    }
    out.push_back(p);
  }
  return out;
}

double median(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s.empty() ? NAN : s[s.size() / 2];
}

}  // namespace

TEST(PlaybackScore, TheMeasuredBounceIsWhereTheTwoParabolasMeet) {
  const physics::Model m = physics::preset("topspin");
  const Recording r = record(m, 3, 31);
  const auto flights = tune::segmentFlights({r.obs}, m);
  ASSERT_EQ(flights.size(), 3u);
  for (size_t i = 0; i < flights.size(); ++i) {
    double t = 0;
    Eigen::Vector3d p;
    ASSERT_TRUE(eval::measuredBounce(flights[i].data.t, flights[i].data.p, m.rebound.radius, &t, &p));
    EXPECT_NEAR(t, r.true_bounce_t[i], 0.002);
    EXPECT_LT((p - r.true_bounce_p[i]).head<2>().norm(), 0.004);
  }
}

TEST(PlaybackScore, ArcInterpolationKeepsTheBounceKink) {
  eval::RecordedPrediction p;
  p.times = {0.0, 0.01, 0.02};
  p.positions = {Eigen::Vector3d(0, 0, 0.06), Eigen::Vector3d(0.05, 0, 0.05),
                 Eigen::Vector3d(0.1, 0, 0.06)};
  p.has_bounce = true;
  p.t_bounce = 0.015;
  p.bounce_p = Eigen::Vector3d(0.075, 0, 0.02);
  Eigen::Vector3d q;
  ASSERT_TRUE(eval::arcPosition(p, 0.015, &q));
  EXPECT_NEAR(q.z(), 0.02, 1e-12);
  ASSERT_TRUE(eval::arcPosition(p, 0.005, &q));
  EXPECT_NEAR(q.z(), 0.055, 1e-12);
  EXPECT_FALSE(eval::arcPosition(p, 0.03, &q));
  EXPECT_FALSE(eval::arcPosition(p, -0.001, &q));
}

TEST(PlaybackScore, TheWorldsOwnModelScoresBetterThanAWrongOne) {
  const physics::Model world = physics::preset("topspin");
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  physics::Model wrong = world;
  const double drag = 1.25 + 0.25 * u(rng);  // whichever drag form the preset uses
  wrong.flight.k_d *= drag;
  wrong.flight.a_D *= drag;
  wrong.rebound.restitution -= 0.04 + 0.04 * u(rng);
  const Recording r = record(world, 4, 42);
  const eval::PlaybackScore good = eval::scorePlayback(r.obs, predictions(r, world), world);
  const eval::PlaybackScore bad = eval::scorePlayback(r.obs, predictions(r, wrong), world);
  EXPECT_EQ(good.flights, 4);
  EXPECT_EQ(good.measured_bounces, 4);
  EXPECT_GT(good.scored, good.predictions * 9 / 10);
  ASSERT_EQ(good.bins.size(), 6u);
  for (const auto& b : good.bins) {
    ASSERT_GT(b.position_errors.size(), 20u);
    EXPECT_LT(median(b.position_errors), 0.003) << "bin " << b.lo << "-" << b.hi;
  }
  ASSERT_GT(good.bounce_errors.size(), 20u);
  EXPECT_LT(median(good.bounce_errors), 0.004);
  // The wrong model is worse at every horizon beyond 0.1 s and on the bounce.
  for (size_t i = 2; i < bad.bins.size(); ++i)
    EXPECT_GT(median(bad.bins[i].position_errors), 2 * median(good.bins[i].position_errors))
        << "bin " << bad.bins[i].lo << "-" << bad.bins[i].hi;
  EXPECT_GT(median(bad.bounce_errors), 2 * median(good.bounce_errors));
  // The report carries every bin.
  EXPECT_NE(good.table().find("0.30 - 0.40"), std::string::npos);
  EXPECT_NE(good.toJson().find("\"bins\": [{\"lo_s\": 0"), std::string::npos);
}

TEST(PlaybackScore, NoObservationsOrPredictionsScoreNothing) {
  const physics::Model m = physics::preset("topspin");
  const eval::PlaybackScore s = eval::scorePlayback(io::Trajectory{}, {}, m);
  EXPECT_EQ(s.scored, 0);
  EXPECT_EQ(s.toJson().find("nan"), std::string::npos);
  EXPECT_NE(s.toJson().find("\"median\": null"), std::string::npos);
}
