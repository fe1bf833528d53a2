// Gated online rebound learning (issue 20 item 6): implausible bounces are refused or left out,
// e and μ are learnt only strictly inside their physical bounds, a stream of implausible
// bounces never publishes learnt values. Seeded streams; which bounce is implausible, and how,
// is drawn.
#include <random>

#include <gtest/gtest.h>

#include "topspin/estimation/rebound_learner.h"

using namespace topspin;

namespace {

struct Stream {
  std::mt19937_64 rng;
  explicit Stream(uint64_t seed) : rng(seed) {}
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  double N() { return std::normal_distribution<double>(0.0, 1.0)(rng); }

  rebound::BounceSample incident() {
    rebound::BounceSample s;
    s.v_in = Eigen::Vector3d(U(-7.5, -2.5), U(-1.0, 1.0), U(-3.5, -1.5));
    s.w_in = Eigen::Vector3d(U(-60, 60), U(-200, 200), U(-60, 60));
    return s;
  }
  rebound::BounceSample good(const rebound::ReboundParams& truth, double noise) {
    rebound::BounceSample s = incident();
    const rebound::ReboundResult r = rebound::applyRebound(truth, s.v_in, s.w_in);
    s.v_out = r.v + noise * Eigen::Vector3d(N(), N(), N());
    s.w_out = r.w;
    return s;
  }
  /// An implausible bounce of a drawn kind: energy gained in z (impossible restitution),
  /// a tangential kick (the ball sped up along the table or jumped sideways), or absurd speed.
  rebound::BounceSample implausible(const rebound::ReboundParams& truth, int* kind) {
    rebound::BounceSample s = good(truth, 0.0);
    *kind = std::uniform_int_distribution<int>(0, 2)(rng);
    if (*kind == 0) {
      s.v_out.z() = -s.v_in.z() * U(1.1, 1.6);
    } else if (*kind == 1) {
      s.v_out.x() = -s.v_in.x() * U(0.3, 1.2);  // bounced back toward the server
      s.v_out.y() += U(-3.0, 3.0);
    } else {
      s.v_in *= U(9.0, 20.0);  // 45-150 m/s: units, or a glitch
      s.v_out *= 10.0;
    }
    return s;
  }
};

rebound::ReboundParams drawTruth(Stream* st) {
  rebound::ReboundParams t;
  t.kind = rebound::ReboundKind::kSlidingRolling;
  t.restitution = st->U(0.75, 0.95);
  t.friction = st->U(0.10, 0.30);
  return t;
}

}  // namespace

TEST(ReboundGate, HalfImplausibleStreamsStillRecoverEAndMu) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    Stream st(1000 + seed);
    const rebound::ReboundParams truth = drawTruth(&st);
    rebound::ReboundLearner learner(rebound::ReboundParams{}, rebound::LearnerConfig{});
    int bad = 0, kinds[3] = {0, 0, 0};
    for (int i = 0; i < 80; ++i) {
      if (st.U(0, 1) < 0.5) {
        int kind = 0;
        learner.add(st.implausible(truth, &kind));
        ++bad;
        ++kinds[kind];
      } else {
        ASSERT_TRUE(learner.add(st.good(truth, 0.03)));
      }
    }
    const rebound::ReboundFit fit = learner.fit();
    ASSERT_TRUE(fit.learnt) << "seed " << seed << ": " << fit.note;
    EXPECT_NEAR(fit.params.restitution, truth.restitution, 0.02) << "seed " << seed;
    EXPECT_NEAR(fit.params.friction, truth.friction, 0.03) << "seed " << seed;
    EXPECT_EQ(fit.rejected, bad) << "seed " << seed << ": " << fit.note;
    EXPECT_EQ(fit.samples, 80 - bad);
    if (kinds[0] > 0) {
      EXPECT_NE(fit.note.find("impossible restitution"), std::string::npos) << fit.note;
    }
    if (kinds[1] > 0) {
      EXPECT_NE(fit.note.find("residual test"), std::string::npos) << fit.note;
    }
    if (kinds[2] > 0) {
      EXPECT_NE(fit.note.find("too fast"), std::string::npos) << fit.note;
    }
  }
}

TEST(ReboundGate, AllImplausibleStreamNeverPublishesLearntValues) {
  Stream st(77);
  const rebound::ReboundParams truth = drawTruth(&st);
  const rebound::ReboundParams prior;
  rebound::ReboundLearner learner(prior, rebound::LearnerConfig{});
  for (int i = 0; i < 300; ++i) {
    int kind = 0;
    learner.add(st.implausible(truth, &kind));
    if (i % 10 == 9) {
      const rebound::ReboundFit fit = learner.fit();
      ASSERT_FALSE(fit.learnt) << "after " << i + 1 << ": e " << fit.params.restitution
                               << " mu " << fit.params.friction;
      EXPECT_DOUBLE_EQ(fit.params.restitution, prior.restitution);
      EXPECT_DOUBLE_EQ(fit.params.friction, prior.friction);
      EXPECT_FALSE(fit.note.empty());
    }
  }
}

TEST(ReboundGate, ConsistentButUnphysicalStreamIsNeverLearnt) {
  // Every bounce agrees with the others but implies e = 1.03 (inside the per-bounce tolerance
  // for noise, above the physical bound) or μ ~ 0: the fit goes to its bound and is refused.
  for (const auto& [e, mu] : {std::pair<double, double>{1.03, 0.2}, {0.85, 0.005}}) {
    Stream st(5);
    rebound::ReboundParams unphysical;
    unphysical.kind = rebound::ReboundKind::kSlidingRolling;
    unphysical.restitution = e;
    unphysical.friction = mu;
    rebound::ReboundLearner learner(rebound::ReboundParams{}, rebound::LearnerConfig{});
    for (int i = 0; i < 60; ++i) learner.add(st.good(unphysical, 0.01));
    const rebound::ReboundFit fit = learner.fit();
    EXPECT_FALSE(fit.learnt) << "e " << e << " mu " << mu;
    EXPECT_NE(fit.note.find("not strictly inside"), std::string::npos) << fit.note;
    EXPECT_DOUBLE_EQ(fit.params.restitution, rebound::ReboundParams{}.restitution);
  }
}

TEST(ReboundGate, TooFewConsistentBouncesKeepThePrior) {
  Stream st(9);
  const rebound::ReboundParams truth = drawTruth(&st);
  rebound::LearnerConfig cfg;
  cfg.min_samples = 5;
  rebound::ReboundLearner learner(rebound::ReboundParams{}, cfg);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(learner.add(st.good(truth, 0.02)));
  int kind = 0;
  for (int i = 0; i < 10; ++i) learner.add(st.implausible(truth, &kind));
  rebound::ReboundFit fit = learner.fit();
  EXPECT_FALSE(fit.learnt) << fit.note;
  EXPECT_NE(fit.note.find("consistent bounces"), std::string::npos) << fit.note;
  ASSERT_TRUE(learner.add(st.good(truth, 0.02)));
  fit = learner.fit();
  EXPECT_TRUE(fit.learnt) << fit.note;
}
