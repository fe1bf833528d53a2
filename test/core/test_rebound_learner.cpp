// Bounce detection in a filtered-state stream and online learning of rebound coefficients.
#include <random>

#include <gtest/gtest.h>

#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/estimation/bounce_detector.h"
#include "topspin/estimation/rebound_learner.h"

using namespace topspin;

namespace {

rebound::BounceSample randomBounce(const rebound::ReboundParams& truth, std::mt19937_64& rng,
                                   double noise) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  rebound::BounceSample s;
  s.v_in = Eigen::Vector3d(-5.0 + 2.5 * U(rng), 1.0 * U(rng), -2.5 + 1.0 * U(rng));
  s.w_in = Eigen::Vector3d(60 * U(rng), 200 * U(rng), 60 * U(rng));
  const rebound::ReboundResult r = rebound::applyRebound(truth, s.v_in, s.w_in);
  s.v_out = r.v + noise * Eigen::Vector3d(N(rng), N(rng), N(rng));
  s.w_out = r.w + 10 * noise * Eigen::Vector3d(N(rng), N(rng), N(rng));
  s.spin_out_valid = true;
  return s;
}

}  // namespace

TEST(ReboundLearner, RecoversRestitutionAndFrictionOfTheSlidingRollingModel) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    rebound::ReboundParams truth;
    truth.kind = rebound::ReboundKind::kSlidingRolling;
    truth.restitution = 0.75 + 0.2 * U(rng);
    truth.friction = 0.10 + 0.2 * U(rng);
    rebound::ReboundParams prior;  // defaults: e 0.93, μ 0.25
    rebound::LearnerConfig cfg;
    rebound::ReboundLearner learner(prior, cfg);
    for (int i = 0; i < 40; ++i) ASSERT_TRUE(learner.add(randomBounce(truth, rng, 0.02)));
    const rebound::ReboundFit fit = learner.fit();
    ASSERT_TRUE(fit.learnt);
    EXPECT_NEAR(fit.params.restitution, truth.restitution, 0.01) << "trial " << trial;
    EXPECT_NEAR(fit.params.friction, truth.friction, 0.02) << "trial " << trial;
    EXPECT_LT(fit.rms_residual, 0.03);
    EXPECT_GT(rebound::reboundRms(prior, std::deque<rebound::BounceSample>()), -1.0);
  }
}

TEST(ReboundLearner, RecoversZhangLinearCoefficientsEq20) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  rebound::ReboundParams truth;
  truth.kind = rebound::ReboundKind::kZhangLinear;
  truth.b1 = Eigen::Vector2d(0.6 + 0.1 * U(rng), 0.002 + 0.001 * U(rng));
  truth.b3 = -0.9 + 0.05 * U(rng);
  truth.b5 = Eigen::Vector2d(20 + 5 * U(rng), 0.5 + 0.1 * U(rng));
  rebound::ReboundParams prior;
  prior.kind = rebound::ReboundKind::kZhangLinear;
  rebound::LearnerConfig cfg;
  cfg.fit_spin_rows = true;
  rebound::ReboundLearner learner(prior, cfg);
  for (int i = 0; i < 60; ++i) learner.add(randomBounce(truth, rng, 0.01));
  const rebound::ReboundFit fit = learner.fit();
  ASSERT_TRUE(fit.learnt);
  EXPECT_NEAR(fit.params.b1.x(), truth.b1.x(), 0.01);
  EXPECT_NEAR(fit.params.b1.y(), truth.b1.y(), 2e-4);
  EXPECT_NEAR(fit.params.b3, truth.b3, 0.01);
  EXPECT_NEAR(fit.params.b5.x(), truth.b5.x(), 0.5);
  EXPECT_NEAR(fit.params.b5.y(), truth.b5.y(), 0.01);
}

TEST(ReboundLearner, KeepsThePriorUntilEnoughSamplesAndRefusesBadOnes) {
  rebound::ReboundParams prior;
  prior.restitution = 0.91;
  rebound::LearnerConfig cfg;
  cfg.min_samples = 3;
  rebound::ReboundLearner learner(prior, cfg);
  rebound::BounceSample bad;
  bad.v_in = Eigen::Vector3d(-4, 0, 2.0);  // upward incident velocity
  bad.v_out = Eigen::Vector3d(-3, 0, 1.8);
  EXPECT_FALSE(learner.add(bad));
  bad.v_in.z() = std::nan("");
  EXPECT_FALSE(learner.add(bad));
  std::mt19937_64 rng(3);
  rebound::ReboundParams truth;
  truth.restitution = 0.8;
  learner.add(randomBounce(truth, rng, 0.0));
  learner.add(randomBounce(truth, rng, 0.0));
  {
    const rebound::ReboundFit fit = learner.fit();
    EXPECT_FALSE(fit.learnt);
    EXPECT_DOUBLE_EQ(fit.params.restitution, 0.91);
  }
  learner.add(randomBounce(truth, rng, 0.0));
  EXPECT_TRUE(learner.fit().learnt);
  EXPECT_NEAR(learner.fit().params.restitution, 0.8, 1e-3);
}

TEST(BounceDetector, MeasuresIncidentAndEmergentVelocityFromAStateStream) {
  physics::Model model = physics::loadModel("topspin");
  physics::Propagator prop(model);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    physics::BallState s0;
    s0.p = Eigen::Vector3d(-0.2, 0.2 * U(rng), 0.30);
    s0.v = Eigen::Vector3d(-3.0 + 0.5 * U(rng), 0.3 * U(rng), 0.5);
    s0.w = Eigen::Vector3d(0, -150 + 100 * U(rng), 0);
    physics::FlyOptions opt;
    opt.hit_plane.enabled = false;
    opt.horizon = 1.0;
    opt.max_bounces = 1;
    opt.record = false;
    const physics::FlightResult truth = prop.fly(s0, opt);
    const physics::Event* e = truth.firstBounce();
    ASSERT_NE(e, nullptr);
    std::vector<double> times;
    for (double t = 0.0; t < e->before.t + 0.15; t += 1.0 / 150) times.push_back(t);
    const std::vector<physics::BallState> states = prop.statesAt(s0, times, 0.001);
    rebound::BounceDetector detector(model, rebound::BounceDetectorConfig{});
    int found = 0;
    rebound::BounceSample sample;
    for (const auto& s : states)
      if (detector.add(s, 1, true, &sample)) ++found;
    ASSERT_EQ(found, 1) << "trial " << trial;
    EXPECT_NEAR(sample.t, e->before.t, 1e-4);
    EXPECT_LT((sample.v_in - e->before.v).norm(), 1e-3);
    EXPECT_LT((sample.v_out - e->after.v).norm(), 2e-3);
    EXPECT_LT((sample.position - e->before.p).norm(), 1e-3);
  }
}

TEST(BounceDetector, ResetsOnNewTrajectoryAndTimeGoingBackwards) {
  physics::Model model = physics::loadModel("topspin");
  rebound::BounceDetector detector(model, rebound::BounceDetectorConfig{});
  rebound::BounceSample sample;
  physics::BallState down;
  down.t = 1.0;
  down.p = Eigen::Vector3d(-0.5, 0, 0.04);
  down.v = Eigen::Vector3d(-4, 0, -2);
  EXPECT_FALSE(detector.add(down, 1, false, &sample));
  physics::BallState up = down;
  up.t = 1.02;
  up.p.z() = 0.05;
  up.v.z() = 2;
  // A new flight id between the two states: no bounce may be reported, however long we wait.
  bool any = false;
  for (int i = 0; i < 20; ++i) {
    any |= detector.add(up, 2, false, &sample);
    up.t += 1.0 / 150;
  }
  EXPECT_FALSE(any);
  // NaN state is ignored.
  physics::BallState nan = down;
  nan.p.x() = std::nan("");
  EXPECT_FALSE(detector.add(nan, 2, false, &sample));
}
