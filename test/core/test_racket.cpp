// Racket rebound laws (physics/racket.h): the table's laws in the moving, tilted racket frame
// (invariants), and their fits to measured racket bounces (gossardt/tt_rackets, MIT, a subset in
// test/data/tt_rackets/: every law must beat the constant-coefficient baseline on the test split).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <Eigen/Geometry>

#include "topspin/physics/racket.h"

using namespace topspin::rebound;

namespace {

Eigen::Matrix3d randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

RacketParams withLaw(RacketLaw law) {
  RacketParams p;
  p.law = law;
  p.restitution_slope = -0.02;
  return p;
}

}  // namespace

TEST(Racket, AtRestFacingUpIsTheTableLaw) {
  // 000: the bounce model "is also applicable for collision between the ball and the racket".
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d v(4 * U(rng), 4 * U(rng), -1 - 6 * std::abs(U(rng)));
    const Eigen::Vector3d w(300 * U(rng), 300 * U(rng), 100 * U(rng));
    RacketParams p = withLaw(RacketLaw::kFriction);
    ReboundParams table;
    table.kind = ReboundKind::kSlidingRolling;
    table.restitution = p.restitution;
    table.friction = p.friction;
    const ReboundResult a = racketRebound(p, v, w, RacketPose{});
    const ReboundResult b = applyRebound(table, v, w);
    EXPECT_LT((a.v - b.v).norm(), 1e-12);
    EXPECT_LT((a.w - b.w).norm(), 1e-12);
    EXPECT_EQ(a.rolling, b.rolling);
  }
}

TEST(Racket, GalileanAndRotationInvariantForEveryLaw) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> U(-1, 1);
  for (RacketLaw law : racketLaws()) {
    const RacketParams p = withLaw(law);
    for (int i = 0; i < 40; ++i) {
      const Eigen::Matrix3d Q = randomRotation(rng);
      const Eigen::Vector3d n = Q * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d V(3 * U(rng), 3 * U(rng), 3 * U(rng));
      // Incoming in the face frame: toward the face.
      const Eigen::Vector3d u(3 * U(rng), 3 * U(rng), -1 - 5 * std::abs(U(rng)));
      const Eigen::Vector3d w(300 * U(rng), 300 * U(rng), 100 * U(rng));
      const ReboundResult local = applyRacketLaw(p, u, w);
      // The same impact seen from the table: rotated by Q (about any axis, also about the
      // normal: every law is isotropic) and moving with the face velocity V.
      const Eigen::Matrix3d spin_about_n =
          Eigen::AngleAxisd(3 * U(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Matrix3d M = Q * spin_about_n;
      const ReboundResult world = racketRebound(p, M * u + V, M * w, RacketPose{n, V});
      EXPECT_LT((world.v - (M * local.v + V)).norm(), 1e-9) << toString(law);
      EXPECT_LT((world.w - M * local.w).norm(), 1e-7) << toString(law);
    }
  }
}

TEST(Racket, FrictionLawNeverGainsEnergyInTheFaceFrame) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> U(-1, 1);
  const RacketParams p = withLaw(RacketLaw::kFriction);
  const double I = 2.0 / 3.0 * p.radius * p.radius;  // per unit mass, thin shell
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d u(5 * U(rng), 5 * U(rng), -0.5 - 8 * std::abs(U(rng)));
    const Eigen::Vector3d w(600 * U(rng), 600 * U(rng), 200 * U(rng));
    const ReboundResult r = applyRacketLaw(p, u, w);
    const double before = u.squaredNorm() + I * w.squaredNorm();
    const double after = r.v.squaredNorm() + I * r.w.squaredNorm();
    EXPECT_LE(after, before * (1 + 1e-12));
    EXPECT_NEAR(r.v.z(), -p.restitution * u.z(), 1e-12);  // 000 eq (13) on the face normal
  }
}

TEST(Racket, SpeedRestitutionFallsWithImpactSpeed) {
  RacketParams p = withLaw(RacketLaw::kSpeedRestitution);
  p.restitution = 0.85;
  p.restitution_slope = -0.03;
  const Eigen::Vector3d w = Eigen::Vector3d::Zero();
  const ReboundResult slow = applyRacketLaw(p, Eigen::Vector3d(0, 0, -3), w);
  const ReboundResult fast = applyRacketLaw(p, Eigen::Vector3d(0, 0, -9), w);
  EXPECT_NEAR(slow.v.z() / 3, 0.85 + 0.03 * 3, 1e-12);
  EXPECT_NEAR(fast.v.z() / 9, 0.85 - 0.03 * 3, 1e-12);
}

TEST(Racket, RefusesWhatIsNotAHit) {
  const RacketParams p;
  EXPECT_THROW(racketRebound(p, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), RacketPose{}),
               std::invalid_argument);
  RacketPose bad;
  bad.normal = Eigen::Vector3d::Zero();
  EXPECT_THROW(racketRebound(p, Eigen::Vector3d(0, 0, -1), Eigen::Vector3d::Zero(), bad),
               std::invalid_argument);
  bad.normal = Eigen::Vector3d(0, NAN, 1);
  EXPECT_THROW(racketRebound(p, Eigen::Vector3d(0, 0, -1), Eigen::Vector3d::Zero(), bad),
               std::invalid_argument);
  // A face chasing the ball faster than it arrives is not a hit either.
  RacketPose chasing;
  chasing.velocity = Eigen::Vector3d(0, 0, -5);
  EXPECT_THROW(racketRebound(p, Eigen::Vector3d(0, 0, -3), Eigen::Vector3d::Zero(), chasing),
               std::invalid_argument);
  RacketParams nan_params;
  nan_params.friction = NAN;
  EXPECT_FALSE(validate(nan_params).empty());
}

TEST(Racket, FitRecoversTheLawThatMadeTheData) {
  // Seeded random coefficients of each law: bounces made by the law (with measurement noise)
  // are fitted back within a few percent.
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> noise(0, 1);
  for (RacketLaw law : racketLaws()) {
    RacketParams truth = withLaw(law);
    std::vector<double> x = params(truth);
    for (double& xi : x) xi *= 1 + 0.15 * U(rng);
    setParams(x, &truth);
    std::vector<RacketBounce> data;
    for (int i = 0; i < 60; ++i) {
      RacketBounce b;
      b.v_in = Eigen::Vector3d(1.5 * U(rng), 0.5 * U(rng), -3 - 6 * std::abs(U(rng)));
      b.w_in = Eigen::Vector3d(40 * U(rng), 500 * U(rng), 40 * U(rng));
      const ReboundResult r = applyRacketLaw(truth, b.v_in, b.w_in);
      b.v_out = r.v + 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      b.w_out = r.w + 1.0 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      data.push_back(b);
    }
    const RacketFit fit = fitRacketLaw(law, data);
    EXPECT_LT(fit.train.velocity_rms, 0.03) << toString(law);
    const std::vector<double> got = params(fit.params);
    for (size_t k = 0; k < x.size(); ++k)
      EXPECT_NEAR(got[k], x[k], 0.05 * std::abs(x[k]) + 2e-3)
          << toString(law) << " " << parameterNames(law)[k];
  }
}

TEST(Racket, MeasuredRubbersEveryLawBeatsTheConstantBaseline) {
  // Real bounces of 10 rubbers (test/data/tt_rackets: the first rows of each rubber's fixed
  // train / test split). Fit on train, score on test.
  const std::filesystem::path dir = std::filesystem::path(TOPSPIN_SOURCE_DIR) / "test" / "data" /
                                    "tt_rackets";
  int rubbers = 0;
  for (int id = 1; id <= 10; ++id) {
    char name[32];
    std::snprintf(name, sizeof(name), "racket_%02d", id);
    const auto train_path = dir / (std::string(name) + "_train.csv");
    const auto test_path = dir / (std::string(name) + "_test.csv");
    ASSERT_TRUE(std::filesystem::exists(train_path)) << train_path;
    ASSERT_TRUE(std::filesystem::exists(test_path)) << test_path;
    const auto train = readRacketBounces(train_path.string());
    const auto test = readRacketBounces(test_path.string());
    const RacketScore base = scoreRacket(fitRacketLaw(RacketLaw::kConstant, train).params, test);
    for (RacketLaw law : {RacketLaw::kFriction, RacketLaw::kSpeedRestitution, RacketLaw::kLinear}) {
      const RacketScore s = scoreRacket(fitRacketLaw(law, train).params, test);
      EXPECT_LT(s.velocity_rms, base.velocity_rms)
          << name << " " << toString(law) << ": " << s.velocity_rms << " vs baseline "
          << base.velocity_rms << " m/s";
    }
    ++rubbers;
  }
  EXPECT_EQ(rubbers, 10);
}
