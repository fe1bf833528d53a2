// pantilt::Tracker, the PanTiltTracker nodelet's policy without a master: the prediction
// extended from the newest usable start leads the head toward the ball before it is in view;
// a new flight with an unknown velocity drops the arc, the same flight keeps it; without a
// prediction the head holds, then looks at home after home_after; in view it servoes on the
// image, and a prediction that disagrees with the image hands the lead to the line of sight.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "topspin/pantilt/pan_tilt_layout.h"
#include "topspin/pantilt/tracker.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"

using namespace topspin;
using namespace topspin::pantilt;

namespace {

constexpr double kT = 1.0 / 120.0;

struct Rig {
  physics::Model model = physics::loadModel("topspin");
  PanTiltBase base = defaultPanTiltLayout()[0];
  PanTiltLimits limits;
  TrackerConfig cfg;
  Rig() { cfg.servo.period = kT; }
  Tracker make() const { return Tracker(cfg, model, base.kinematics(), limits); }
};

/// A serve across the table from the near end (table frame), random within a few cm (seeded).
physics::BallState serve(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  physics::BallState s;
  s.t = 0.0;
  s.p = Eigen::Vector3d(-1.2 + 0.05 * u(*rng), 0.1 * u(*rng), 0.30 + 0.03 * u(*rng));
  s.v = Eigen::Vector3d(4.0 + 0.3 * u(*rng), 0.2 * u(*rng), 1.0 + 0.2 * u(*rng));
  s.w = Eigen::Vector3d(0.0, 30.0 * u(*rng), 0.0);
  return s;
}

TrackerStart startOf(const physics::BallState& s, double sigma, int id) {
  TrackerStart n;
  n.state = s;
  n.velocity_sigma = sigma;
  n.trajectory_id = id;
  return n;
}

double aimError(const PanTiltKinematics& kin, const Eigen::Vector3d& p, const Eigen::Vector2d& q) {
  Eigen::Vector2d e = kin.aim(p) - q;
  e(kPan) = std::remainder(e(kPan), 2 * M_PI);
  return e.norm();
}

/// The long-lens image of a ball at p (table frame) seen from camera pose T: a bright disc.
cv::Mat render(const vision::LongLensIntrinsics& K, const Eigen::Isometry3d& T_table_cam,
               const Eigen::Vector3d& p, double radius) {
  cv::Mat img(K.height, K.width, CV_8UC1, cv::Scalar(20));
  const Eigen::Vector3d pc = T_table_cam.inverse() * p;
  const Eigen::Vector2d uv = K.project(pc);
  cv::circle(img, cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))),
             static_cast<int>(std::lround(K.fx * radius / pc.z())), cv::Scalar(230), cv::FILLED);
  return img;
}

}  // namespace

TEST(PanTiltTracker, PointsTheHeadAlongThePredictionBeforeTheBallIsInView) {
  Rig rig;
  std::mt19937 rng(7);
  const physics::BallState s0 = serve(&rng);
  const physics::Propagator prop(rig.model);
  Tracker tracker = rig.make();
  EXPECT_FALSE(tracker.predicted(0.0).has_value());
  ASSERT_EQ(tracker.takeStart(startOf(s0, 0.05, 1), true), StartUse::kUse);
  // The prediction is the model flown from the start, up to prediction_timeout after it.
  const Eigen::Vector3d p1 = prop.statesAt(s0, {0.1})[0].p;
  ASSERT_TRUE(tracker.predicted(0.1).has_value());
  EXPECT_LT((*tracker.predicted(0.1) - p1).norm(), 1e-9);
  EXPECT_FALSE(tracker.predicted(rig.cfg.prediction_timeout + 0.01).has_value());
  EXPECT_FALSE(tracker.predicted(-0.06).has_value());

  // The real head (the tracker only sees its joint states), starting at zero pan and tilt;
  // the filter publishes the ball's state every frame.
  PanTiltHead real(rig.base.kinematics(), rig.limits);
  const PanTiltKinematics& kin = rig.base.kinematics();
  const double e0 = aimError(kin, s0.p, real.q());
  int cycles = 0;
  double e_end = 0;
  for (int k = 0; k <= 36; ++k) {
    const double t = k * kT;
    const physics::BallState s = prop.statesAt(s0, {t})[0];
    tracker.takeStart(startOf(s, 0.05, 1), true);
    real.advanceTo(t);
    const std::optional<TrackerCycle> c = tracker.joints(t, real.q(), real.qdot());
    ASSERT_TRUE(c.has_value()) << "every joint state a period apart runs a cycle";
    ++cycles;
    EXPECT_EQ(c->out.mode, TrackingMode::kPointing) << c->out.message;
    EXPECT_FALSE(c->led_by_sight);
    EXPECT_TRUE(c->out.qdot.allFinite());
    real.command(t, c->out.qdot);
    e_end = aimError(kin, s.p, real.q());
  }
  EXPECT_EQ(cycles, 37);
  // 0.3 s later the head points at the ball within a third of the long lens's half view.
  const double half_view = 0.5 * vision::LongLensIntrinsics().width / vision::LongLensIntrinsics().fx;
  EXPECT_GT(e0, half_view) << "the ball starts out of view";
  EXPECT_LT(e_end, half_view / 3) << "initial error " << e0;
  // A joint state less than 3/4 of a period after the last cycle runs none.
  EXPECT_FALSE(tracker.joints(36 * kT + 0.25 * kT, real.q(), real.qdot()).has_value());
}

TEST(PanTiltTracker, ANewFlightWithAnUnknownVelocityDropsTheArcTheSameFlightKeepsIt) {
  Rig rig;
  std::mt19937 rng(11);
  const physics::BallState s0 = serve(&rng);
  Tracker tracker = rig.make();
  ASSERT_EQ(tracker.takeStart(startOf(s0, 0.05, 3), true), StartUse::kUse);
  physics::BallState later = s0;
  later.t = 0.02;
  // The same flight, its velocity σ above max_velocity_sigma (a bounce just taken): kept.
  EXPECT_EQ(tracker.takeStart(startOf(later, 5.0, 3), true), StartUse::kKeepCurrent);
  EXPECT_TRUE(tracker.predicted(0.05).has_value());
  // A new flight whose velocity is not known yet: no arc at all.
  EXPECT_EQ(tracker.takeStart(startOf(later, 5.0, 4), true), StartUse::kDrop);
  EXPECT_FALSE(tracker.predicted(0.05).has_value());
  // Without a valid spin the arc is flown spinless.
  ASSERT_EQ(tracker.takeStart(startOf(later, 0.05, 4), false), StartUse::kUse);
  physics::BallState spinless = later;
  spinless.w.setZero();
  const Eigen::Vector3d p = physics::Propagator(rig.model).statesAt(spinless, {0.15})[0].p;
  ASSERT_TRUE(tracker.predicted(0.15).has_value());
  EXPECT_LT((*tracker.predicted(0.15) - p).norm(), 1e-9);
}

TEST(PanTiltTracker, HoldsWithoutAPredictionThenLooksAtHome) {
  Rig rig;
  std::mt19937 rng(5);
  const physics::BallState s0 = serve(&rng);
  Tracker tracker = rig.make();
  ASSERT_EQ(tracker.takeStart(startOf(s0, 0.05, 1), true), StartUse::kUse);
  PanTiltHead real(rig.base.kinematics(), rig.limits);
  const PanTiltKinematics& kin = rig.base.kinematics();
  int pointing = 0, holding = 0, home = 0;
  for (int k = 0; k <= 60; ++k) {
    const double t = k * kT;
    real.advanceTo(t);
    const std::optional<TrackerCycle> c = tracker.joints(t, real.q(), real.qdot());
    ASSERT_TRUE(c.has_value());
    real.command(t, c->out.qdot);
    // The servo reads the arc up to a latency and a period ahead.
    if (t + rig.limits.latency + kT < rig.cfg.prediction_timeout - 1e-9) {
      EXPECT_EQ(c->out.mode, TrackingMode::kPointing) << t;
      ++pointing;
    } else if (t <= rig.cfg.prediction_timeout) {
      continue;  // the servo's horizon runs past the arc's end
    } else if (t <= rig.cfg.home_after) {
      // The start is stale, home_after not yet reached: hold.
      EXPECT_EQ(c->out.mode, TrackingMode::kLost) << t;
      EXPECT_EQ(c->out.qdot.norm(), 0.0) << t;
      ++holding;
    } else {
      EXPECT_EQ(c->out.mode, TrackingMode::kLost) << t;
      EXPECT_EQ(c->out.message, "ball lost and no prediction: looking at home") << t;
      ++home;
    }
  }
  EXPECT_GT(pointing, 20);
  EXPECT_GT(holding, 5);
  EXPECT_GT(home, 10);
  real.advanceTo(61 * kT);
  const double e_home = aimError(kin, rig.cfg.home, real.q());
  EXPECT_LT(e_home, 0.5 * aimError(kin, rig.cfg.home, kin.aim(s0.p)))
      << "the head turned toward home";
}

TEST(PanTiltTracker, ServoesOnTheImageAndTheLineOfSightLeadsWhenThePredictionDisagrees) {
  Rig rig;
  std::mt19937 rng(3);
  const physics::BallState truth = serve(&rng);
  const physics::Propagator prop(rig.model);
  const vision::LongLensIntrinsics K;
  const PanTiltKinematics& kin = rig.base.kinematics();
  for (const double offset : {0.0, 0.08}) {
    // The filter's start: the truth, or 8 cm off to the side (a filter that missed something).
    physics::BallState start = truth;
    start.p.y() += offset;
    Tracker tracker = rig.make();
    EXPECT_FALSE(tracker.readyForImages()) << "no image before camera_info";
    tracker.setCamera(K);
    ASSERT_TRUE(tracker.readyForImages());
    ASSERT_EQ(tracker.takeStart(startOf(start, 0.05, 1), true), StartUse::kUse);
    int sight = 0;
    for (int k = 1; k <= 3; ++k) {
      const double t = 0.05 + k * kT;
      const Eigen::Vector3d p = prop.statesAt(truth, {t})[0].p;
      // The head looks at the true ball, a little off (the image error to servo away).
      const Eigen::Vector2d q = kin.aim(p) + Eigen::Vector2d(0.004, -0.003);
      tracker.joints(t, q, Eigen::Vector2d::Zero());
      const cv::Mat img = render(K, kin.cameraPose(q), p, rig.cfg.ball_radius);
      const std::optional<TrackerCycle> c = tracker.image(t, img);
      ASSERT_TRUE(c.has_value());
      EXPECT_EQ(c->out.mode, TrackingMode::kServo) << c->out.message;
      const Eigen::Vector2d uv = K.project(kin.cameraPose(q).inverse() * p);
      EXPECT_NEAR(c->out.error_px, (uv - K.centre()).norm(), 1.5);
      if (c->led_by_sight) {
        ++sight;
        EXPECT_NE(c->out.message.find("prediction disagrees with the image"), std::string::npos)
            << c->out.message;
      }
    }
    if (offset == 0.0)
      EXPECT_EQ(sight, 0) << "an agreeing prediction leads";
    else
      EXPECT_EQ(sight, 2) << "the line of sight leads from its second point on";
  }
}

TEST(PanTiltTracker, AnImageOlderThanTheJointStateIsDropped) {
  Rig rig;
  Tracker tracker = rig.make();
  tracker.setCamera(vision::LongLensIntrinsics());
  tracker.joints(1.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  const cv::Mat img(480, 640, CV_8UC1, cv::Scalar(20));
  EXPECT_FALSE(tracker.image(1.0 - 1.5 * kT, img).has_value());
  const std::optional<TrackerCycle> c = tracker.image(1.0 - 0.5 * kT, img);
  ASSERT_TRUE(c.has_value()) << "within a period of the joint state";
  EXPECT_NE(c->out.mode, TrackingMode::kServo) << "an empty image has no ball";
}

TEST(PanTiltTracker, ConfigValidationNamesTheField) {
  TrackerConfig c;
  EXPECT_EQ(c.validate(), "");
  c.search_px = 0;
  EXPECT_NE(c.validate().find("search_px"), std::string::npos);
  c = TrackerConfig();
  c.servo.lambda = -1;
  EXPECT_NE(c.validate().find("lambda"), std::string::npos);
  c = TrackerConfig();
  c.home.z() = NAN;
  EXPECT_NE(c.validate().find("home"), std::string::npos);
}
