// rostest node for topspin/SpinEstimation: renders two pan-tilt long-lens views of a spinning
// ball (core renderer, 120 fps), publishes images, camera_info, tf, the ball state and a coarse
// trajectory spin, and checks the nodelet's BrandObservation and BallSpin (METHOD_BRAND) against
// the truth; then the brand vanishes (plain ball) and the nodelet must fall back to the
// trajectory spin and say so in `method`. Above the single-head Nyquist rate (377 rad/s at
// 120 fps), with a trajectory prior too loose to pick the alias: with head 1 triggered half a
// frame after head 0 (each image stamped at its own exposure) the nodelet must report the
// brand spin correctly; with both triggered together it must refuse the brand and fall back.
// Lock-step, never paced by time alone (docs/design/testing.md): every message of a frame
// (tf, state, prior, then the images in exposure order) is sent only once the nodelet has
// received the one before (its getBusStats, bus_info.h), so its callbacks see them in that
// order whatever the load; a flight is read once the nodelet answered its last instant.
#include <gtest/gtest.h>

#include <cv_bridge/cv_bridge.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_broadcaster.h>

#include <map>

#include <topspin/BallSpin.h>
#include <topspin/BallState.h>
#include <topspin/BrandObservation.h>

#include "topspin/physics/propagator.h"
#include "topspin/ros/converters.h"
#include "topspin/sim/brand_scene.h"
#include "bus_info.h"

using namespace topspin;

namespace {

struct Rig {
  ros::NodeHandle nh;
  ros::Publisher info[2], image[2], state, prior;
  tf2_ros::TransformBroadcaster tf;
  std::vector<topspin::BallSpin> spins;
  std::vector<topspin::BrandObservation> brands;
  ros::Subscriber spin_sub, brand_sub;
  const char* names[2] = {"pantilt_left", "pantilt_right"};
  /// The nodelet (a standalone nodelet: its own node) and what it was sent, per topic.
  std::string node = ros::names::resolve("spin_estimation");
  std::map<std::string, long> sent;
  double since = 0.0;  ///< start of the current flight [s]
  /// Counts a message sent to the nodelet on `topic` and waits until the nodelet has it.
  void sentAndReceived(const std::string& topic, long n = 1) {
    sent[topic] += n;
    EXPECT_TRUE(topspin_test::awaitReceived(node, topic, sent[topic]))
        << node << " did not receive message " << sent[topic] << " on " << topic;
  }
  Rig() {
    for (int i = 0; i < 2; ++i) {
      info[i] = nh.advertise<sensor_msgs::CameraInfo>(std::string(names[i]) + "/camera_info", 5, true);
      image[i] = nh.advertise<sensor_msgs::Image>(std::string(names[i]) + "/image_raw", 5);
    }
    state = nh.advertise<topspin::BallState>("state", 10);
    prior = nh.advertise<topspin::BallSpin>("spin_prior", 10);
    // Only the answers to the current flight (stamped from its start on) are collected.
    spin_sub = nh.subscribe<topspin::BallSpin>("spin", 500, [this](const topspin::BallSpin::ConstPtr& m) {
      if (m->header.stamp.toSec() >= since) spins.push_back(*m);
    });
    brand_sub = nh.subscribe<topspin::BrandObservation>(
        "brand", 500, [this](const topspin::BrandObservation::ConstPtr& m) {
          if (m->header.stamp.toSec() >= since) brands.push_back(*m);
        });
  }
  /// Every input of the nodelet and both its outputs are connected, /tf included (its
  /// listener linked to this node's broadcaster: the only /tf publisher here).
  bool connected() const {
    return image[0].getNumSubscribers() > 0 && image[1].getNumSubscribers() > 0 &&
           info[0].getNumSubscribers() > 0 && info[1].getNumSubscribers() > 0 &&
           state.getNumSubscribers() > 0 && prior.getNumSubscribers() > 0 &&
           spin_sub.getNumPublishers() > 0 && brand_sub.getNumPublishers() > 0 &&
           topspin_test::publisherLinks(node, "/tf") > 0;
  }
  /// Waits (failure bound 30 s) until connected().
  bool awaitConnected() {
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
    while (!connected() && ros::WallTime::now() < give_up) ros::WallDuration(0.01).sleep();
    return connected();
  }
};

/// Films `frames` frames of the flight from s0; `printed` false renders a plain ball. Head 1
/// exposes `offset` frame periods after head 0 (its image and tf stamped then). The trajectory
/// prior is 0.8 of the true spin with σ `prior_sigma` [rad/s] per axis.
void film(Rig& rig, const physics::BallState& s0, int frames, bool printed, int trajectory_id,
          double offset = 0.0, double prior_sigma = 100.0) {
  const physics::Propagator prop(physics::preset("topspin"));
  sim::BrandSceneConfig cfg;
  cfg.render.brand.printed = printed;
  std::mt19937_64 rng(3);
  const double t0 = ros::Time::now().toSec();
  ros::spinOnce();  // answers to an earlier flight are in or gone
  rig.since = t0;
  rig.spins.clear();
  rig.brands.clear();
  Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  for (int i = 0; i < 2; ++i) {
    sensor_msgs::CameraInfo ci;
    ci.width = cfg.render.camera.width;
    ci.height = cfg.render.camera.height;
    ci.K = {cfg.render.camera.fx, 0, cfg.render.camera.cx, 0, cfg.render.camera.fy,
            cfg.render.camera.cy, 0, 0, 1};
    rig.info[i].publish(ci);
  }
  for (int i = 0; i < 2; ++i) rig.sentAndReceived(rig.info[i].getTopic());
  ros::Rate rate(60.0);  // half speed: the stamps carry the 120 fps time
  double last_instant = t0;
  for (int k = 0; k < frames; ++k) {
    physics::BallState s = prop.statesAt(s0, {s0.t + k / 120.0})[0];
    if (k > 0) q = sim::spinOrientation(q, s.w, 1 / 120.0);
    const ros::Time stamp(t0 + k / 120.0);
    s.t = stamp.toSec();
    bridge::StateInfo info;
    info.trajectory_id = trajectory_id;
    rig.state.publish(bridge::toMsg(s, estimation::StateCovariance::Identity() * 1e-4, info));
    rig.sentAndReceived(rig.state.getTopic());
    bridge::Spin prior;
    prior.t = s.t;
    prior.w = s.w * 0.8;
    prior.cov = Eigen::Matrix3d::Identity() * prior_sigma * prior_sigma;
    prior.method = topspin::BallSpin::METHOD_TRAJECTORY;
    prior.confidence = 0.3;
    prior.trajectory_id = trajectory_id;
    rig.prior.publish(bridge::toMsg(prior));
    rig.sentAndReceived(rig.prior.getTopic());
    // Each head at its own exposure: head 1 `offset` frames later (the truth interpolated).
    physics::BallState sh[2] = {s, s};
    Eigen::Quaterniond qh[2] = {q, q};
    const double dt1 = offset / 120.0;
    sh[1] = prop.statesAt(s0, {s0.t + k / 120.0 + dt1})[0];
    sh[1].t = s.t + dt1;
    qh[1] = sim::spinOrientation(q, s.w, dt1);
    for (int i = 0; i < 2; ++i) {
      const pantilt::PanTiltKinematics& kin = cfg.heads[i];
      const Eigen::Isometry3d T = kin.cameraPose(kin.aim(sh[i].p));
      geometry_msgs::TransformStamped ts = tf2::eigenToTransform(T);
      ts.header.stamp = bridge::toRosTime(sh[i].t);
      ts.header.frame_id = "table";
      ts.child_frame_id = std::string(rig.names[i]) + "_optical";
      rig.tf.sendTransform(ts);
    }
    rig.sentAndReceived("/tf", 2);
    // In exposure order (head 1 `offset` frames after head 0): the nodelet drops an image
    // older than the instant it is collecting.
    const int order[2] = {offset < 0.0 ? 1 : 0, offset < 0.0 ? 0 : 1};
    for (int i : order) {
      const pantilt::PanTiltKinematics& kin = cfg.heads[i];
      const Eigen::Isometry3d T = kin.cameraPose(kin.aim(sh[i].p));
      const cv::Mat img =
          sim::renderBrandView(cfg.render, T, {sh[i].p, sh[i].v, qh[i], sh[i].w}, &rng);
      std_msgs::Header h;
      h.stamp = bridge::toRosTime(sh[i].t);
      h.frame_id = std::string(rig.names[i]) + "_optical";
      rig.image[i].publish(cv_bridge::CvImage(h, "mono8", img).toImageMsg());
      rig.sentAndReceived(rig.image[i].getTopic());
    }
    last_instant = std::max(sh[0].t, sh[1].t);
    ros::spinOnce();
    rate.sleep();
  }
  // The flight is read once the nodelet has answered its last instant (every frame has a
  // trajectory prior, so every instant is answered with a spin); failure bound 20 s.
  const std::int64_t last_us = std::llround(last_instant * 1e6);
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(20.0);
  auto answered = [&] {
    for (const auto& m : rig.spins)
      if (std::llround(m.header.stamp.toSec() * 1e6) == last_us) return true;
    return false;
  };
  while (!answered() && ros::WallTime::now() < give_up) {
    ros::spinOnce();
    ros::WallDuration(0.005).sleep();
  }
  EXPECT_TRUE(answered()) << "no spin for the flight's last instant " << last_instant;
  ros::spinOnce();
  for (const char* topic : {"pantilt_left/image_raw", "pantilt_right/image_raw", "state"})
    EXPECT_EQ(topspin_test::dropped(rig.node, ros::names::resolve(topic)), 0)
        << "the nodelet dropped messages on " << topic;
}

physics::BallState shot() {
  physics::BallState s0;
  s0.p = Eigen::Vector3d(1.2, 0.1, 0.3);
  s0.v = Eigen::Vector3d(-7.0, 0.2, 1.0);
  s0.w = Eigen::Vector3d(80, -220, 60);
  return s0;
}

/// One rig for all cases (made in main): its links to the nodelet, and so the nodelet's
/// per-link message counts, last the whole run.
Rig* the_rig = nullptr;

}  // namespace

TEST(SpinEstimationNodelet, BrandSpinFromRenderedPanTiltViews) {
  Rig& rig = *the_rig;
  ASSERT_TRUE(rig.awaitConnected()) << "SpinEstimation did not subscribe";
  const physics::BallState s0 = shot();
  film(rig, s0, 24, true, 1);
  EXPECT_GT(rig.brands.size(), 5u) << "no BrandObservation";
  for (const auto& b : rig.brands) {
    EXPECT_NEAR(std::sqrt(b.direction.x * b.direction.x + b.direction.y * b.direction.y +
                          b.direction.z * b.direction.z), 1.0, 1e-6);
    EXPECT_GE(b.confidence, 0.0);
    EXPECT_LE(b.confidence, 1.0);
  }
  int brand = 0;
  const topspin::BallSpin* last = nullptr;
  for (const auto& m : rig.spins)
    if (m.method == topspin::BallSpin::METHOD_BRAND) ++brand, last = &m;
  ASSERT_GT(brand, 0) << "no METHOD_BRAND spin from " << rig.brands.size() << " brand readings";
  const Eigen::Vector3d w(last->spin.x, last->spin.y, last->spin.z);
  EXPECT_LT(sim::rateErrorPct(w, s0.w), 5.0) << w.transpose();
  EXPECT_LT(sim::axisErrorDeg(w, s0.w), 8.0) << w.transpose();
}

TEST(SpinEstimationNodelet, UnreadableBrandFallsBackToTheTrajectory) {
  Rig& rig = *the_rig;
  ASSERT_TRUE(rig.awaitConnected());
  film(rig, shot(), 12, false, 10);  // a plain ball: nothing to read
  EXPECT_TRUE(rig.brands.empty());
  ASSERT_FALSE(rig.spins.empty());
  for (const auto& m : rig.spins) EXPECT_EQ(m.method, topspin::BallSpin::METHOD_TRAJECTORY);
}

/// Brand spins of one flight at 120 fps with head 1 `offset` frames after head 0 and a prior
/// too loose (σ 1000 rad/s) to choose between rate aliases 754 rad/s apart.
std::vector<topspin::BallSpin> fastSpin(double offset, int trajectory_id) {
  Rig& rig = *the_rig;
  EXPECT_TRUE(rig.awaitConnected());
  physics::BallState s0 = shot();
  s0.w = Eigen::Vector3d(150, -450, 120);  // 497 rad/s, above π / T = 377 rad/s
  film(rig, s0, 24, true, trajectory_id, offset, 1000.0);
  EXPECT_GE(rig.brands.size(), 6u) << "too few brand readings to test the alias";
  return rig.spins;
}

TEST(SpinEstimationNodelet, StaggeredTriggersResolveTheRateAlias) {
  const Eigen::Vector3d w_true(150, -450, 120);
  const std::vector<topspin::BallSpin> spins = fastSpin(0.5, 20);
  const topspin::BallSpin* last = nullptr;
  for (const auto& m : spins)
    if (m.method == topspin::BallSpin::METHOD_BRAND) {
      last = &m;
      const Eigen::Vector3d w(m.spin.x, m.spin.y, m.spin.z);
      EXPECT_LT(sim::rateErrorPct(w, w_true), 20.0) << "confidently wrong: " << w.transpose();
      EXPECT_LT(sim::axisErrorDeg(w, w_true), 20.0) << "confidently wrong: " << w.transpose();
    }
  ASSERT_NE(last, nullptr) << "no METHOD_BRAND spin with staggered triggers";
  const Eigen::Vector3d w(last->spin.x, last->spin.y, last->spin.z);
  EXPECT_LT(sim::rateErrorPct(w, w_true), 3.0) << w.transpose();
  EXPECT_LT(sim::axisErrorDeg(w, w_true), 5.0) << w.transpose();
}

TEST(SpinEstimationNodelet, SimultaneousTriggersRefuseTheAliasedRate) {
  const std::vector<topspin::BallSpin> spins = fastSpin(0.0, 30);
  ASSERT_FALSE(spins.empty()) << "no spin at all: the trajectory fallback is missing";
  for (const auto& m : spins)
    EXPECT_EQ(m.method, topspin::BallSpin::METHOD_TRAJECTORY)
        << "a brand spin from one sampling phase above the Nyquist rate";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_spin_estimation");
  ros::NodeHandle nh;
  Rig rig;
  the_rig = &rig;
  return RUN_ALL_TESTS();
}
