// Brand pose restoration (001 eq 7-12, 16) and the pan-tilt chain (eq 13-15): round trips
// through projection, the Rodrigues closed form against the ViSP chain, aiming, the Jacobian.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "topspin/vision/brand_pose.h"
#include "topspin/pantilt/pan_tilt.h"

using namespace topspin;
using namespace topspin::vision;
using namespace topspin::pantilt;

namespace {
Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}
}  // namespace

TEST(BrandPose, RoundTripThroughTheImage) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  const LongLensIntrinsics K;
  const double r = 0.02;
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d ball(0.03 * U(rng), 0.02 * U(rng), 2.0 + 0.8 * U(rng));
    const Eigen::Matrix3d R = randomRotation(rng);  // table <- camera
    const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const BrandProjection bp = projectBrand(K, R, ball, dir, r);
    if (bp.cos_view < 0.05) continue;
    const Eigen::Vector2d ub = K.project(ball);
    const Eigen::Vector3d ball_rt = ballCentreInCamera(K, ub.x(), ub.y(), ball.norm());
    EXPECT_LT((ball_rt - ball).norm(), 1e-9);
    const auto on = brandOnSphere(K, ball_rt, bp.pixel.x(), bp.pixel.y(), r);
    ASSERT_TRUE(on.has_value());
    EXPECT_FALSE(on->grazing);
    EXPECT_NEAR(on->p_c.norm(), r, 1e-9);
    const Eigen::Vector3d back = brandInBallFrame(R, on->p_c);
    EXPECT_LT(std::acos(std::min(1.0, back.dot(dir))), 1e-6) << "case " << i;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(BrandPose, NearSideRootAndGrazingRay) {
  const LongLensIntrinsics K;
  const Eigen::Vector3d ball(0, 0, 2.0);
  // The centre pixel hits the near pole: P_c points back at the camera.
  const auto c = brandOnSphere(K, ball, K.cx, K.cy, 0.02);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->p_c.z(), -0.02, 1e-9);
  // A pixel outside the ball's disc (noise at the limb) gives the tangent point on the sphere.
  const double u_out = K.cx + K.fx * 0.0205 / 2.0;
  const auto g = brandOnSphere(K, ball, u_out, K.cy, 0.02);
  ASSERT_TRUE(g.has_value());
  EXPECT_TRUE(g->grazing);
  EXPECT_NEAR(g->p_c.norm(), 0.02, 1e-12);
  EXPECT_GT(g->p_c.x(), 0.019);
}

TEST(BrandPose, BadInputGivesNothing) {
  const LongLensIntrinsics K;
  EXPECT_FALSE(brandOnSphere(K, Eigen::Vector3d(0, 0, 2), std::nan(""), 10, 0.02).has_value());
  EXPECT_FALSE(brandOnSphere(K, Eigen::Vector3d(0, 0, -2), 320, 240, 0.02).has_value());
  EXPECT_FALSE(brandOnSphere(K, Eigen::Vector3d(0, 0, 2), 320, 240, -1).has_value());
  LongLensIntrinsics bad;
  bad.fx = 0;
  EXPECT_NE(bad.validate(), "");
  EXPECT_EQ(K.validate(), "");
}

TEST(PanTilt, RodriguesClosedFormMatchesTheChain) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 50; ++i) {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.linear() = Eigen::AngleAxisd(3 * U(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    base.translation() = Eigen::Vector3d(U(rng), 2 * U(rng), 1 + U(rng));
    const PanTiltKinematics kin(base);
    const Eigen::Vector2d q(2.5 * U(rng), 1.0 * U(rng));
    const Eigen::Matrix3d chain = kin.cameraPose(q).linear().transpose();
    EXPECT_LT((kin.extrinsicEq15(q) - chain).norm(), 1e-12) << "case " << i;
  }
}

TEST(PanTilt, AimPutsThePointOnTheOpticalAxis) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(-1.3, -1.3, 1.0);
  base.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.03, 0.02, 0.05)}) {
    const PanTiltKinematics kin(base, offset);
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector3d p(1.4 * U(rng), 0.7 * U(rng), 0.1 + 0.4 * std::abs(U(rng)));
      const Eigen::Vector3d pc = kin.cameraPose(kin.aim(p)).inverse() * p;
      ASSERT_GT(pc.z(), 0.5);
      EXPECT_LT(std::hypot(pc.x(), pc.y()) / pc.z(), 1e-7) << "offset " << offset.transpose();
    }
  }
}

TEST(PanTilt, JacobianMatchesNumericalDerivative) {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(1.3, 1.3, 1.0);
  const PanTiltKinematics kin(base, Eigen::Vector3d(0.02, -0.01, 0.04));
  const Eigen::Vector2d q(0.4, 0.3);
  const Eigen::Matrix<double, 6, 2> J = kin.cameraJacobian(q);
  const double h = 1e-6;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d dq = Eigen::Vector2d::Zero();
    dq(j) = h;
    const Eigen::Isometry3d T0 = kin.cameraPose(q), T1 = kin.cameraPose(q + dq);
    const Eigen::Isometry3d D = T0.inverse() * T1;  // motion in the camera frame
    const Eigen::AngleAxisd aa(D.linear());
    const Eigen::Vector3d v = D.translation() / h, w = aa.axis() * aa.angle() / h;
    EXPECT_LT((v - J.block<3, 1>(0, j)).norm(), 1e-5);
    EXPECT_LT((w - J.block<3, 1>(3, j)).norm(), 1e-5);
  }
}
