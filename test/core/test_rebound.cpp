// Rebound models: Chen's friction model (000 eq 22-28), Zhang's linear model (001 eq 20),
// Chen's linear baseline (000 eq 36-37), the general sliding/rolling model.
#include <gtest/gtest.h>

#include <random>

#include "topspin/physics/model.h"
#include "topspin/physics/rebound_law.h"

using namespace topspin::rebound;

namespace {
ReboundParams chen() { return topspin::physics::preset("chen2010").rebound; }
}  // namespace

TEST(ChenFriction, SlidingBranchForFastContactPoint) {
  const ReboundParams p = chen();
  const Eigen::Vector3d v(-6, 0.5, -3), w(0, 150, 0);  // backspin-ish: large contact velocity
  ASSERT_LE(slidingRatio(p, v, w), 0.4);
  const ReboundResult r = applyRebound(p, v, w);
  EXPECT_FALSE(r.rolling);
  EXPECT_NEAR(r.v.z(), 0.97 * 3, 1e-12);  // eq (13)
  EXPECT_EQ(r.w.z(), w.z());              // eq (14)
  // The contact point keeps its direction (assumption 3), only slows down (eq 24).
  const Eigen::Vector3d vb_in = contactVelocity(v, w, p.radius);
  const Eigen::Vector3d vb_out = contactVelocity(r.v, r.w, p.radius);
  const double s = slidingRatio(p, v, w);
  EXPECT_NEAR(vb_out.x(), vb_in.x() * (1 - 2.5 * s), 1e-9);  // eq (24)
  EXPECT_NEAR(vb_out.y(), vb_in.y() * (1 - 2.5 * s), 1e-9);
}

TEST(ChenFriction, RollingBranchEndsWithContactPointAtRest) {
  const ReboundParams p = chen();
  const Eigen::Vector3d v(-2, 0.3, -4), w(10, -90, 30);  // topspin, contact nearly rolling
  ASSERT_GT(slidingRatio(p, v, w), 0.4);
  const ReboundResult r = applyRebound(p, v, w);
  EXPECT_TRUE(r.rolling);
  const Eigen::Vector3d vb_out = contactVelocity(r.v, r.w, p.radius);
  EXPECT_NEAR(vb_out.x(), 0.0, 1e-12);
  EXPECT_NEAR(vb_out.y(), 0.0, 1e-12);
  EXPECT_EQ(r.w.z(), w.z());
  // eq (26)-(27) term by term
  EXPECT_NEAR(r.v.x(), 0.4 * w.y() * 0.02 + 0.6 * v.x(), 1e-12);
  EXPECT_NEAR(r.w.y(), 0.4 * w.y() + 0.6 * v.x() / 0.02, 1e-9);
}

TEST(ChenFriction, ContinuousAtTheBoundary) {
  ReboundParams p = chen();
  const Eigen::Vector3d v(-4, 0.7, -2.5), w(20, 60, 10);
  // Choose μ so that the ratio of eq (25) is exactly 0.4, then step either side.
  const double ratio_per_mu = slidingRatio(p, v, w) / p.friction;
  for (double eps : {1e-7, -1e-7}) {
    p.friction = (0.4 + eps) / ratio_per_mu;
    const ReboundResult a = applyRebound(p, v, w);
    p.friction = (0.4 - eps) / ratio_per_mu;
    const ReboundResult b = applyRebound(p, v, w);
    EXPECT_NE(a.rolling, b.rolling);
    EXPECT_LT((a.v - b.v).norm(), 1e-5);
    EXPECT_LT((a.w - b.w).norm(), 1e-3);
  }
}

TEST(SlidingRolling, EqualsChenForAThinShell) {
  ReboundParams c = chen();
  ReboundParams s = c;
  s.kind = ReboundKind::kSlidingRolling;
  s.inertia_factor = 2.0 / 3.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d v(8 * U(rng), 3 * U(rng), -0.5 - 4 * std::abs(U(rng)));
    const Eigen::Vector3d w(400 * U(rng), 400 * U(rng), 400 * U(rng));
    const ReboundResult a = applyRebound(c, v, w), b = applyRebound(s, v, w);
    ASSERT_LT((a.v - b.v).norm(), 1e-9);
    ASSERT_LT((a.w - b.w).norm(), 1e-6);
  }
}

TEST(SlidingRolling, ConservesAngularMomentumAboutContactPoint) {
  // The friction impulse acts at the contact point: L = I ω + m (r_c × v) about it is conserved
  // in its horizontal components (restitution only changes v_z, whose moment arm is zero).
  ReboundParams p;
  p.kind = ReboundKind::kSlidingRolling;
  p.inertia_factor = 0.4;  // solid sphere
  const Eigen::Vector3d v(-5, 1, -3), w(30, 200, -50);
  const ReboundResult r = applyRebound(p, v, w);
  const double I = p.inertia_factor * p.radius * p.radius;  // per unit mass
  const Eigen::Vector3d arm(0, 0, p.radius);  // centre relative to the contact point
  const Eigen::Vector3d L0 = I * w + arm.cross(v), L1 = I * r.w + arm.cross(r.v);
  EXPECT_NEAR(L0.x(), L1.x(), 1e-9);
  EXPECT_NEAR(L0.y(), L1.y(), 1e-9);
}

TEST(SlidingRolling, RestitutionSpeedDependence) {
  ReboundParams p;
  p.restitution_slope = -0.02;
  const Eigen::Vector3d w = Eigen::Vector3d::Zero();
  EXPECT_NEAR(applyRebound(p, Eigen::Vector3d(0, 0, -3), w).v.z(), 0.93 * 3, 1e-12);
  EXPECT_NEAR(applyRebound(p, Eigen::Vector3d(0, 0, -5), w).v.z(), (0.93 - 0.04) * 5, 1e-12);
}

// 001 eq (20) with its b1..b6 (section VI).
TEST(ZhangLinear, ReproducesPaperCoefficients) {
  const ReboundParams p = topspin::physics::preset("zhang2014").rebound;
  ASSERT_EQ(p.kind, ReboundKind::kZhangLinear);
  const Eigen::Vector3d v(2, -1, -3), w(40, 100, 20);
  const ReboundResult r = applyRebound(p, v, w);
  EXPECT_NEAR(r.v.x(), 0.75 * 2 + 0.0015 * 100, 1e-12);
  EXPECT_NEAR(r.v.y(), 0.75 * -1 + 0.0015 * 40, 1e-12);
  EXPECT_NEAR(r.v.z(), -0.97 * -3, 1e-12);
  EXPECT_NEAR(r.w.x(), -26 * -1 + 0.53 * 40, 1e-12);
  EXPECT_NEAR(r.w.y(), 25 * 2 + 0.6 * 100, 1e-12);
  EXPECT_NEAR(r.w.z(), 0.9 * 20, 1e-12);
}

// 000 eq (36)-(37), the LWR baseline.
TEST(ChenLinear, ReproducesPaperCoefficients) {
  ReboundParams p;
  p.kind = ReboundKind::kChenLinear;
  const ReboundResult r = applyRebound(p, Eigen::Vector3d(-5, 0.5, -3), Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(r.v.x(), 0.648819 * -5 + 0.010491, 1e-12);
  EXPECT_NEAR(r.v.y(), 0.643550 * 0.5 + 0.024064, 1e-12);
  EXPECT_NEAR(r.v.z(), -0.707392 * -3 + 0.468110, 1e-12);
  EXPECT_EQ(r.w, Eigen::Vector3d(1, 2, 3));
}

TEST(Rebound, ValidateNamesTheField) {
  ReboundParams p;
  p.friction = -0.1;
  EXPECT_NE(validate(p).find("rebound.friction"), std::string::npos);
  p = ReboundParams();
  p.restitution = std::nan("");
  EXPECT_NE(validate(p).find("rebound.restitution"), std::string::npos);
  EXPECT_EQ(validate(ReboundParams()), "");
}
