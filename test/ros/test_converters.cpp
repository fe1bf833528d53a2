// Message <-> core converters: round trips and validation, no rosmaster needed.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "topspin/ros/converters.h"

using namespace topspin;

namespace {
Eigen::Matrix3d randomSpd(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::Matrix3d A;
  for (int i = 0; i < 9; ++i) A(i) = N(rng);
  return scale * (A * A.transpose() + 0.1 * Eigen::Matrix3d::Identity());
}
}  // namespace

TEST(Converters, ObservationRoundTrip) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    bridge::Observation o;
    o.t = 1000.0 + 10 * std::abs(N(rng));
    o.p = Eigen::Vector3d(N(rng), N(rng), N(rng));
    o.R = randomSpd(rng, 1e-5);
    bridge::Observation back;
    ASSERT_EQ(bridge::fromMsg(bridge::toMsg(o), &back), "");
    EXPECT_NEAR(back.t, o.t, 1e-9);
    EXPECT_EQ(back.p, o.p);
    EXPECT_EQ(back.R, o.R);
    EXPECT_EQ(back.frame, "table");
  }
}

TEST(Converters, ObservationValidationNamesTheField) {
  bridge::Observation o;
  o.t = 5.0;
  o.R = 1e-6 * Eigen::Matrix3d::Identity();
  topspin::BallObservation m = bridge::toMsg(o);
  bridge::Observation out;
  out.p = Eigen::Vector3d(7, 7, 7);
  topspin::BallObservation bad = m;
  bad.position.y = std::nan("");
  EXPECT_NE(bridge::fromMsg(bad, &out).find("position"), std::string::npos);
  EXPECT_EQ(out.p, Eigen::Vector3d(7, 7, 7)) << "a refused message must change nothing";
  bad = m;
  bad.position_covariance[1] = 1.0;  // asymmetric
  EXPECT_NE(bridge::fromMsg(bad, &out).find("symmetric"), std::string::npos);
  bad = m;
  bad.position_covariance[0] = -1.0;
  EXPECT_NE(bridge::fromMsg(bad, &out).find("positive definite"), std::string::npos);
  bad = m;
  bad.header.stamp = ros::Time(0);
  EXPECT_NE(bridge::fromMsg(bad, &out).find("stamp"), std::string::npos);
  bad = m;
  bad.header.frame_id = "";
  EXPECT_NE(bridge::fromMsg(bad, &out).find("frame_id"), std::string::npos);
  bad = m;
  bad.pixel_u = {1.0};
  EXPECT_NE(bridge::fromMsg(bad, &out).find("pixel"), std::string::npos);
}

TEST(Converters, StateRoundTrip) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> N(0.0, 1.0);
  physics::BallState s;
  s.t = 12.25;
  s.p = Eigen::Vector3d(N(rng), N(rng), N(rng));
  s.v = Eigen::Vector3d(N(rng), N(rng), N(rng));
  s.w = 100 * Eigen::Vector3d(N(rng), N(rng), N(rng));
  Eigen::Matrix<double, 9, 9> A;
  for (int i = 0; i < 81; ++i) A(i) = N(rng);
  const estimation::StateCovariance P = A * A.transpose();
  bridge::StateInfo info;
  info.trajectory_id = 42;
  info.bounces = 1;
  info.phase = topspin::BallState::PHASE_AFTER_BOUNCE;
  info.spin_valid = true;
  info.nis = 2.5;
  physics::BallState s2;
  estimation::StateCovariance P2;
  bridge::StateInfo info2;
  ASSERT_EQ(bridge::fromMsg(bridge::toMsg(s, P, info), &s2, &P2, &info2), "");
  EXPECT_NEAR(s2.t, s.t, 1e-9);
  EXPECT_EQ(s2.p, s.p);
  EXPECT_EQ(s2.v, s.v);
  EXPECT_EQ(s2.w, s.w);
  EXPECT_EQ(P2, P);
  EXPECT_EQ(info2.trajectory_id, 42);
  EXPECT_EQ(info2.bounces, 1);
  EXPECT_EQ(info2.phase, topspin::BallState::PHASE_AFTER_BOUNCE);
  EXPECT_TRUE(info2.spin_valid);
  EXPECT_DOUBLE_EQ(info2.nis, 2.5);
  topspin::BallState bad = bridge::toMsg(s, P, info);
  bad.velocity.x = INFINITY;
  EXPECT_NE(bridge::fromMsg(bad, &s2, &P2, &info2).find("velocity"), std::string::npos);
}

TEST(Converters, SpinRoundTripAndValidation) {
  bridge::Spin s;
  s.t = 3.0;
  s.w = Eigen::Vector3d(10, -150, 20);
  s.cov = 25 * Eigen::Matrix3d::Identity();
  s.method = topspin::BallSpin::METHOD_BRAND;
  s.confidence = 0.7;
  s.trajectory_id = 3;
  bridge::Spin b;
  ASSERT_EQ(bridge::fromMsg(bridge::toMsg(s), &b), "");
  EXPECT_EQ(b.w, s.w);
  EXPECT_EQ(b.cov, s.cov);
  EXPECT_EQ(b.method, s.method);
  EXPECT_DOUBLE_EQ(b.confidence, 0.7);
  EXPECT_EQ(b.trajectory_id, 3);
  topspin::BallSpin bad = bridge::toMsg(s);
  bad.confidence = 1.5;
  EXPECT_NE(bridge::fromMsg(bad, &b).find("confidence"), std::string::npos);
  bad = bridge::toMsg(s);
  bad.spin.z = std::nan("");
  EXPECT_NE(bridge::fromMsg(bad, &b).find("spin"), std::string::npos);
}

TEST(Converters, BrandObservationRoundTripAndValidation) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 20; ++i) {
    bridge::BrandReading r;
    r.t = 1.0 + 0.01 * i;
    r.camera_frame = i % 2 ? "pan_tilt_left_optical" : "pan_tilt_right_optical";
    r.direction = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    r.pixel_u = 320 + 30 * g(rng);
    r.pixel_v = 240 + 30 * g(rng);
    r.ball_u = r.pixel_u + 5 * g(rng);
    r.ball_v = r.pixel_v + 5 * g(rng);
    r.ball_radius_px = 20 + std::abs(g(rng));
    r.confidence = std::uniform_real_distribution<double>(0, 1)(rng);
    bridge::BrandReading b;
    const topspin::BrandObservation m = bridge::toMsg(r);
    ASSERT_EQ(bridge::fromMsg(m, &b), "");
    EXPECT_NEAR(b.t, r.t, 1e-9);
    EXPECT_EQ(b.camera_frame, r.camera_frame);
    EXPECT_EQ(m.header.frame_id, r.camera_frame);
    EXPECT_LT((b.direction - r.direction).norm(), 1e-12);
    EXPECT_EQ(b.direction_frame, "table");
    EXPECT_DOUBLE_EQ(b.pixel_u, r.pixel_u);
    EXPECT_DOUBLE_EQ(b.pixel_v, r.pixel_v);
    EXPECT_DOUBLE_EQ(b.ball_u, r.ball_u);
    EXPECT_DOUBLE_EQ(b.ball_v, r.ball_v);
    EXPECT_DOUBLE_EQ(b.ball_radius_px, r.ball_radius_px);
    EXPECT_DOUBLE_EQ(b.confidence, r.confidence);
  }
  bridge::BrandReading r;
  r.t = 2.0;
  r.camera_frame = "cam";
  r.ball_radius_px = 20;
  r.confidence = 0.8;
  bridge::BrandReading untouched;
  untouched.pixel_u = -7;
  auto expectError = [&](topspin::BrandObservation bad, const std::string& field) {
    bridge::BrandReading b = untouched;
    EXPECT_NE(bridge::fromMsg(bad, &b).find(field), std::string::npos) << field;
    EXPECT_EQ(b.pixel_u, -7) << "a refused message wrote " << field;
  };
  topspin::BrandObservation bad = bridge::toMsg(r);
  bad.direction.x = 0.5;  // not a unit vector
  expectError(bad, "direction");
  bad = bridge::toMsg(r);
  bad.direction.y = std::nan("");
  expectError(bad, "direction");
  bad = bridge::toMsg(r);
  bad.confidence = -0.1;
  expectError(bad, "confidence");
  bad = bridge::toMsg(r);
  bad.ball_radius_px = 0;
  expectError(bad, "ball_radius_px");
  bad = bridge::toMsg(r);
  bad.pixel_v = INFINITY;
  expectError(bad, "pixel");
  bad = bridge::toMsg(r);
  bad.header.frame_id = "";
  expectError(bad, "frame_id");
  bad = bridge::toMsg(r);
  bad.direction_frame = "";
  expectError(bad, "direction_frame");
  bad = bridge::toMsg(r);
  bad.header.stamp = ros::Time();
  expectError(bad, "stamp");
}

TEST(Converters, ReboundParametersRoundTrip) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (const char* kind : {"sliding_rolling", "chen_friction", "zhang_linear", "chen_linear"}) {
    rebound::ReboundParams p;
    ASSERT_TRUE(rebound::parseReboundKind(kind, &p.kind));
    p.restitution = 0.8 + 0.1 * U(rng);
    p.friction = 0.1 + 0.2 * U(rng);
    p.b1 = Eigen::Vector2d(U(rng), U(rng));
    p.b3 = -U(rng);
    p.b5 = Eigen::Vector2d(20 * U(rng), U(rng));
    p.b6 = U(rng);
    const topspin::ReboundParameters m = bridge::toMsg(p, 7, 0.05, true, 9.0);
    EXPECT_EQ(m.model, kind);
    EXPECT_EQ(m.samples, 7);
    rebound::ReboundParams q;
    ASSERT_EQ(bridge::fromMsg(m, &q), "");
    EXPECT_EQ(q.kind, p.kind);
    EXPECT_DOUBLE_EQ(q.restitution, p.restitution);
    EXPECT_DOUBLE_EQ(q.friction, p.friction);
    EXPECT_EQ(q.b1, p.b1);
    EXPECT_EQ(q.b3, p.b3);
    EXPECT_EQ(q.b5, p.b5);
    EXPECT_EQ(q.b6, p.b6);
  }
  topspin::ReboundParameters bad = bridge::toMsg(rebound::ReboundParams(), 0, 0, false, 1.0);
  bad.model = "bouncy";
  rebound::ReboundParams q;
  q.restitution = 0.5;
  EXPECT_NE(bridge::fromMsg(bad, &q).find("bouncy"), std::string::npos);
  EXPECT_DOUBLE_EQ(q.restitution, 0.5);
  bad.model = "sliding_rolling";
  bad.friction = -1;
  EXPECT_NE(bridge::fromMsg(bad, &q).find("friction"), std::string::npos);
}

TEST(Converters, PredictionToMessage) {
  estimation::Prediction p;
  p.ok = true;
  for (int i = 0; i < 5; ++i) {
    physics::BallState s;
    s.t = 10.0 + 0.01 * i;
    s.p = Eigen::Vector3d(1.0 - 0.05 * i, 0.1, 0.3);
    p.arc.push_back(s);
  }
  p.has_bounce = true;
  p.bounce_on_table = true;
  p.bounce.t = 10.3;
  p.bounce.p = Eigen::Vector3d(-0.5, 0.1, 0.02);
  p.bounce_cov = 1e-4 * Eigen::Matrix3d::Identity();
  p.has_hit = true;
  p.hit.p = Eigen::Vector3d(-1.37, 0.12, 0.25);
  p.hit.t = 10.5;
  p.hit_cov = 4e-4 * Eigen::Matrix3d::Identity();
  topspin::BallState start;
  start.header.stamp = ros::Time(10.0);
  start.trajectory_id = 5;
  physics::HitPlane plane;
  const topspin::PredictedTrajectory m = bridge::toMsg(p, start, plane);
  ASSERT_EQ(m.positions.size(), 5u);
  EXPECT_NEAR(m.times[4].toSec(), 10.04, 1e-9);
  EXPECT_DOUBLE_EQ(m.positions[2].x, 0.9);
  EXPECT_EQ(m.trajectory_id, 5);
  EXPECT_TRUE(m.has_bounce);
  EXPECT_DOUBLE_EQ(m.bounce.position.x, -0.5);
  EXPECT_DOUBLE_EQ(m.bounce_covariance[0], 1e-4);
  EXPECT_DOUBLE_EQ(m.hit.position.y, 0.12);
  EXPECT_DOUBLE_EQ(m.hit_covariance[8], 4e-4);
  EXPECT_EQ(m.plane_axis, topspin::PredictedTrajectory::PLANE_X);
  EXPECT_DOUBLE_EQ(m.plane_value, -1.37);
  EXPECT_EQ(m.header.stamp, start.header.stamp);
}
