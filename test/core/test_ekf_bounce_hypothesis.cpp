// BallEkf bounce hypotheses (estimation/bounce_hypothesis.h): in a world whose rebound and table
// differ from the filter's model (drawn at random, fixed seed), the filter keeps the flight
// through the bounce instead of restarting and its state 5 frames after the contact is close to
// the truth; an outlier far from any hypothesis is still gated; a new throw still restarts; with
// the hypotheses off the same world makes the filter restart (the effect is real).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "topspin/estimation/ekf.h"
#include "topspin/physics/propagator.h"
#include "topspin/eval/filter_bounce_score.h"
#include "topspin/eval/prediction_score.h"

using namespace topspin;
using estimation::BallEkf;
using estimation::EkfConfig;
using estimation::UpdateResult;

namespace {

/// The filter's model and a world whose rebound (restitution, friction) and table height differ
/// from it by amounts drawn from `rng`.
struct Worlds {
  physics::Model filter = physics::preset("topspin");
  physics::Model world = physics::preset("topspin");
  explicit Worlds(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> U(0.0, 1.0);
    world.rebound.restitution = 0.78 + 0.06 * U(rng);          // filter 0.93
    world.rebound.friction = 0.12 + 0.2 * U(rng);              // filter 0.25
    world.table.surface_z = (U(rng) < 0.5 ? -1 : 1) * (0.006 + 0.006 * U(rng));  // filter 0
  }
};

std::vector<sim::SimulatedShot> demoShots(const physics::Model& world, int n, std::uint64_t seed) {
  sim::ShotConfig shots;  // the demo scene (config/simulator.yaml)
  shots.shots = n;
  shots.seed = seed;
  shots.speed_min = 4.0;
  shots.speed_max = 9.0;
  shots.spin_max = 300.0;
  shots.serve_fraction = 0.0;
  return sim::simulate(shots, sim::MeasurementConfig{}, world);
}

eval::FilterBounceConfig filterConfig(bool hypotheses) {
  eval::FilterBounceConfig c;
  c.ekf.spin_as_state = true;  // TrajectoryPrediction's default
  c.ekf.bounce_hypotheses = hypotheses;
  return c;
}

const Eigen::Matrix3d kR = Eigen::Matrix3d::Identity() * 0.002 * 0.002;

}  // namespace

TEST(EkfBounceHypothesis, KeepsTheFlightThroughAMismatchedBounce) {
  std::mt19937_64 rng(20261215);
  const Worlds w(rng);
  const auto shots = demoShots(w.world, 24, 7);
  const eval::FilterBounceSummary off =
      eval::scoreFilterBounces(shots, w.world, w.filter, filterConfig(false));
  const eval::FilterBounceSummary on =
      eval::scoreFilterBounces(shots, w.world, w.filter, filterConfig(true));
  ASSERT_GE(on.bounces.size(), 20u);
  // Without hypotheses this world makes the filter gate observations after most bounces.
  EXPECT_GE(off.bouncesWithGating(), 12) << off.table();
  // With them: no restart after any bounce, each kept flight counted.
  EXPECT_EQ(on.bouncesRestarted(), 0) << on.table();
  EXPECT_EQ(on.restarts, 0) << on.table();
  EXPECT_GE(on.bouncesByHypothesis(), off.bouncesRestarted()) << on.table();
  EXPECT_GE(on.bouncesByHypothesis(), off.bouncesWithGating() / 2) << on.table();
  EXPECT_GE(on.hypotheses, on.bouncesByHypothesis());
  // The state 5 frames after the contact is close to the truth.
  const auto p5 = on.positionErrorsAt(5), v5 = on.velocityErrorsAt(5);
  EXPECT_LT(eval::quantile(p5, 0.5), 0.006) << on.table();
  EXPECT_LT(eval::quantile(p5, 1.0), 0.025) << on.table();
  EXPECT_LT(eval::quantile(v5, 0.5), 0.4) << on.table();
  EXPECT_LT(eval::quantile(p5, 0.9), 0.5 * eval::quantile(off.positionErrorsAt(5), 0.9))
      << off.table() << on.table();
}

TEST(EkfBounceHypothesis, SameWorldIsUnchanged) {
  // The filter's own world: bounces are predicted; hypotheses change (almost) nothing.
  const physics::Model m = physics::preset("topspin");
  const auto shots = demoShots(m, 12, 3);
  const auto off = eval::scoreFilterBounces(shots, m, m, filterConfig(false));
  const auto on = eval::scoreFilterBounces(shots, m, m, filterConfig(true));
  EXPECT_EQ(on.restarts, 0);
  EXPECT_LE(on.gated, off.gated);
  EXPECT_LT(eval::quantile(on.positionErrorsAt(5), 0.5), 0.004) << on.table();
}

TEST(EkfBounceHypothesis, AnOutlierFarFromAnyHypothesisIsStillGated) {
  std::mt19937_64 rng(99);
  const Worlds w(rng);
  const auto shots = demoShots(w.world, 8, 11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int tested = 0;
  for (const auto& shot : shots) {
    const auto& m = shot.measured;
    const double tc = shot.truth.bounce.before.t;
    size_t first = 0;
    while (first < m.size() && m.t[first] <= tc) ++first;
    if (first + 8 >= m.size()) continue;
    // Two outliers in a row, 1-3 frames after the contact, 15-40 cm away in a random direction.
    const size_t k = first + 1 + static_cast<size_t>(2.0 * (0.5 + 0.5 * U(rng)));
    Eigen::Vector3d d(U(rng), U(rng), U(rng));
    d = d.normalized() * (0.15 + 0.25 * (0.5 + 0.5 * U(rng)));
    BallEkf ekf(w.filter, filterConfig(true).ekf);
    for (size_t i = 0; i < m.size(); ++i) {
      const bool outlier = i == k || i == k + 1;
      const Eigen::Vector3d z = outlier ? Eigen::Vector3d(m.p[i] + d) : m.p[i];
      const UpdateResult r = ekf.addObservation(m.t[i], z, kR);
      if (outlier) {
        EXPECT_EQ(r, UpdateResult::kGated) << shot.truth.id << " frame " << i;
      }
    }
    EXPECT_EQ(ekf.trajectoryId(), 0) << shot.truth.id;
    // The filter ends on the true flight.
    const physics::Propagator prop(w.world);
    const auto truth = prop.statesAt(shot.truth.initial, {ekf.state().t}, 0.001);
    EXPECT_LT((ekf.state().p - truth[0].p).norm(), 0.01) << shot.truth.id;
    ++tested;
  }
  EXPECT_GE(tested, 6);
}

TEST(EkfBounceHypothesis, ANewThrowStillRestarts) {
  std::mt19937_64 rng(5);
  const Worlds w(rng);
  const auto shots = demoShots(w.world, 6, 21);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const EkfConfig cfg = filterConfig(true).ekf;
  for (size_t s = 0; s + 1 < shots.size(); ++s) {
    // The first shot until 1-3 frames before its contact (the ball low and falling: a bounce is
    // near), then, one frame later, the next shot from its launch: a ball thrown again.
    const auto& a = shots[s].measured;
    const auto& b = shots[s + 1].measured;
    const double tc = shots[s].truth.bounce.before.t;
    size_t end = 0;
    while (end < a.size() && a.t[end] <= tc) ++end;
    end -= 1 + static_cast<size_t>(3 * U(rng) * 0.999);
    BallEkf ekf(w.filter, cfg);
    for (size_t i = 0; i < end; ++i) ekf.addObservation(a.t[i], a.p[i], kR);
    const double dt = a.t[1] - a.t[0], t0 = a.t[end];
    const int id = ekf.trajectoryId();
    UpdateResult last = UpdateResult::kInvalid;
    int k = 0;
    while (k < 8 && last != UpdateResult::kRestarted) {
      last = ekf.addObservation(t0 + k * dt, b.p[k], kR);
      ++k;
    }
    EXPECT_EQ(last, UpdateResult::kRestarted) << shots[s].truth.id;
    EXPECT_EQ(k, cfg.max_consecutive_rejections) << shots[s].truth.id;
    EXPECT_EQ(ekf.trajectoryId(), id + 1);
    EXPECT_EQ(ekf.counters().restarts_rejected, 1);
    // The hypotheses were tried (a bounce was near) and none explained the new throw.
    EXPECT_GE(ekf.counters().hypothesis_searches, 1) << shots[s].truth.id;
    EXPECT_EQ(ekf.counters().bounces_by_hypothesis, 0) << shots[s].truth.id;
  }
}

TEST(EkfBounceHypothesis, ReFilteringOnASpinChangeReplaysTheHypotheses) {
  // Spin as input (001): setSpin re-filters the flight; the replay finds the same hypotheses.
  std::mt19937_64 rng(77);
  const Worlds w(rng);
  const auto shots = demoShots(w.world, 6, 13);
  EkfConfig cfg;
  cfg.spin_as_state = false;
  int kept = 0;
  for (const auto& shot : shots) {
    BallEkf ekf(w.filter, cfg);
    ekf.setSpin(shot.truth.initial.w, Eigen::Matrix3d::Identity());
    const auto& m = shot.measured;
    for (size_t i = 0; i < m.size(); ++i) ekf.addObservation(m.t[i], m.p[i], kR);
    kept += ekf.counters().bounces_by_hypothesis;
    const physics::BallState before = ekf.state();
    const int id = ekf.trajectoryId(), bounces = ekf.bounces();
    ekf.setSpin(shot.truth.initial.w, Eigen::Matrix3d::Identity());
    EXPECT_EQ(ekf.trajectoryId(), id) << shot.truth.id;
    EXPECT_EQ(ekf.bounces(), bounces) << shot.truth.id;
    EXPECT_LT((ekf.state().p - before.p).norm(), 1e-9) << shot.truth.id;
    EXPECT_LT((ekf.state().v - before.v).norm(), 1e-9) << shot.truth.id;
  }
  EXPECT_GE(kept, 3);
}
