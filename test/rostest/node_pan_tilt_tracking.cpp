// rostest node for the simulated pan-tilt heads (BallSimulator ~render_pantilt) and two
// topspin/PanTiltTracker nodelets, with TrajectoryPrediction in the same manager. The node owns
// /clock: it advances simulated time one camera frame at a time once both trackers answered the
// frame, so the loop is the same on a loaded machine. Shots up to 10 m/s. Checks: (1) the left
// head keeps the true ball centre within 10 px of the image centre on the frames it servos on
// the ball once locked on, between the bounces and through each bounce (2 frames before to 6
// after: none led by the line of sight), errors per frame printed; it acquires
// the ball by pointing at the prediction first and falls back to the prediction when its view is
// blocked (occlusion); (2) the right head, whose tilt is limited so that the ball is out of
// reach, reports the joint limit, holds there and never sends a non-finite command;
// (3) malformed commands (NaN, wrong size, wrong names, stale, future) do not move a head.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Int32.h>

#include <topspin/BallState.h>
#include <topspin/ShotTruth.h>
#include <topspin/TrackingStatus.h>

#include "topspin/ros/pan_tilt_head_config.h"
#include "topspin/eval/prediction_score.h"
#include "topspin/vision/long_lens.h"

using namespace topspin;

namespace {

std::int64_t key(const ros::Time& t) { return std::llround(t.toSec() * 1e6); }

struct Recorder {
  std::mutex m;
  std::condition_variable cv;
  std::map<std::int64_t, Eigen::Vector2d> q[2];
  std::map<std::int64_t, topspin::TrackingStatus> status[2];
  std::map<std::int64_t, Eigen::Vector3d> truth;
  std::vector<double> bounces;      // true bounce times [s]
  std::vector<double> shot_starts;  // [s]
  int non_finite_commands = 0, commands = 0;
  bool finished = false;
};

}  // namespace

TEST(PanTiltTracking, TracksHoldsAtLimitsAndRefusesBadCommands) {
  ros::NodeHandle nh, pnh("~");
  const double rate = pnh.param("rate_hz", 125.0);
  const double tilt_max_right = pnh.param("tilt_max_right", 0.25);
  const int max_frames = pnh.param("max_frames", 2500);
  const double T = 1.0 / rate;
  const char* heads[2] = {"pantilt_left", "pantilt_right"};
  Recorder rec;
  std::vector<ros::Subscriber> subs;
  for (int h = 0; h < 2; ++h) {
    subs.push_back(nh.subscribe<sensor_msgs::JointState>(
        std::string(heads[h]) + "/joint_states", 100, [&rec, h](const sensor_msgs::JointState::ConstPtr& m) {
          std::lock_guard<std::mutex> l(rec.m);
          rec.q[h][key(m->header.stamp)] = Eigen::Vector2d(m->position[0], m->position[1]);
        }));
    subs.push_back(nh.subscribe<topspin::TrackingStatus>(
        std::string(heads[h]) + "/tracking", 100, [&rec, h](const topspin::TrackingStatus::ConstPtr& m) {
          std::lock_guard<std::mutex> l(rec.m);
          rec.status[h][key(m->header.stamp)] = *m;
          rec.cv.notify_all();
        }));
    subs.push_back(nh.subscribe<sensor_msgs::JointState>(
        std::string(heads[h]) + "/command", 100, [&rec](const sensor_msgs::JointState::ConstPtr& m) {
          std::lock_guard<std::mutex> l(rec.m);
          ++rec.commands;
          if (m->name.size() == 2 && m->name[0] == "pan")  // the trackers' (not this node's bad ones)
            for (double v : m->velocity) rec.non_finite_commands += !std::isfinite(v);
        }));
  }
  subs.push_back(nh.subscribe<topspin::BallState>("sim/true_state", 200, [&rec](const topspin::BallState::ConstPtr& m) {
    std::lock_guard<std::mutex> l(rec.m);
    rec.truth[key(m->header.stamp)] = Eigen::Vector3d(m->position.x, m->position.y, m->position.z);
  }));
  subs.push_back(nh.subscribe<topspin::ShotTruth>("sim/truth", 20, [&rec](const topspin::ShotTruth::ConstPtr& m) {
    std::lock_guard<std::mutex> l(rec.m);
    rec.shot_starts.push_back(m->header.stamp.toSec());
    if (m->has_bounce) rec.bounces.push_back(m->bounce.header.stamp.toSec());
  }));
  subs.push_back(nh.subscribe<std_msgs::Int32>("sim/finished", 1, [&rec](const std_msgs::Int32::ConstPtr&) {
    std::lock_guard<std::mutex> l(rec.m);
    rec.finished = true;
  }));
  ros::Publisher clock = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Publisher bad = nh.advertise<sensor_msgs::JointState>(std::string(heads[1]) + "/command", 10);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // Wait (wall) for the simulator and both trackers.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(40.0);
  auto connected = [&] {
    for (const ros::Subscriber& s : subs) if (s.getNumPublishers() == 0) return false;
    return clock.getNumSubscribers() > 0 && bad.getNumSubscribers() > 0;
  };
  while (!connected() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  ASSERT_TRUE(connected()) << "simulator or trackers not up";
  ros::WallDuration(1.0).sleep();

  int timeouts = 0, finished_frames = 0;
  const int bad_from = 40, bad_to = 60, hold_check = 100;
  for (int k = 0; k < max_frames; ++k) {
    const ros::Time t = ros::Time(1.0) + ros::Duration(k * T);
    rosgraph_msgs::Clock c;
    c.clock = t;
    clock.publish(c);
    if (k >= bad_from && k < bad_to) {
      // Malformed commands to the right head (while its tracker holds it at home).
      sensor_msgs::JointState m;
      m.header.stamp = t;
      switch (k % 5) {
        case 0:
          m.velocity = {std::nan(""), 1.0};
          break;
        case 1:
          m.velocity = {3.0};
          break;
        case 2:
          m.velocity = {3.0, -3.0};
          m.name = {"tilt", "pan"};
          break;
        case 3:
          m.velocity = {5.0, -5.0};
          m.header.stamp = t - ros::Duration(1.0);
          break;
        default:
          m.velocity = {5.0, -5.0};
          m.header.stamp = t + ros::Duration(1.0);
          break;
      }
      bad.publish(m);
    }
    // Lock-step: the next frame once both trackers answered this one. The wait is only a
    // bound for a frame a tracker does not answer (3 s: a loaded machine stalls a tracker for
    // hundreds of milliseconds, which the old 0.5 s counted as a missing answer).
    std::unique_lock<std::mutex> l(rec.m);
    const bool answered = rec.cv.wait_for(l, std::chrono::milliseconds(3000), [&] {
      return rec.status[0].count(key(t)) && rec.status[1].count(key(t));
    });
    timeouts += !answered;
    if (rec.finished && ++finished_frames > 20) break;
  }
  spinner.stop();
  std::lock_guard<std::mutex> l(rec.m);
  EXPECT_TRUE(rec.finished) << "the shots did not finish within " << max_frames << " frames";
  EXPECT_LE(timeouts, 5) << "frames without both trackers' answer";
  EXPECT_GT(rec.commands, 500);
  EXPECT_EQ(rec.non_finite_commands, 0);

  // (3) Malformed commands did not move the right head (its tracker holds it at home).
  const std::int64_t k_from = key(ros::Time(1.0) + ros::Duration(bad_from * T));
  const std::int64_t k_hold = key(ros::Time(1.0) + ros::Duration(hold_check * T));
  ASSERT_TRUE(rec.q[1].count(k_from) && rec.q[1].count(k_hold));
  EXPECT_LT((rec.q[1][k_hold] - rec.q[1][k_from]).norm(), 1e-3);

  // (1) Left head: true error on the frames it servos on the ball, once locked on (its measured
  // error came within 10 px in this shot), outside the bounce transient and not at a joint
  // limit (the ball out of reach).
  // The heads as the simulator and the trackers read them (the shared description).
  std::vector<bridge::PanTiltHeadConfig> head_configs;
  ASSERT_EQ(bridge::readHeadConfigs(ros::NodeHandle(nh, "pantilt"), &head_configs), "");
  ASSERT_EQ(head_configs.size(), 2u);
  std::vector<pantilt::PanTiltKinematics> kin;
  for (const bridge::PanTiltHeadConfig& c : head_configs) kin.push_back(c.base.kinematics());
  EXPECT_DOUBLE_EQ(head_configs[1].limits.tilt_max, tilt_max_right) << "the test's right-head limit";
  const vision::LongLensIntrinsics K;
  std::vector<double> tracked, blocked, acquisition_frames, transient;
  int servo = 0, acquired_after_pointing = 0, over = 0, limit_frames = 0, bounce_frames = 0;
  struct ShotState {
    bool pointed = false, locked = false;
    int servo = 0;
  };
  std::map<int, ShotState> shots;
  auto shotOf = [&](double t) {
    int s = -1;
    for (size_t i = 0; i < rec.shot_starts.size(); ++i) if (t >= rec.shot_starts[i]) s = static_cast<int>(i);
    return s;
  };
  auto nearBounce = [&](double t) {
    // Through a bounce (2 frames before to 6 after): the line of sight turns within a frame,
    // the filter and the image need a few frames to follow.
    for (size_t b = 0; b < rec.bounces.size(); ++b)
      if (t > rec.bounces[b] - 2 * T && t < rec.bounces[b] + 6 * T) return static_cast<int>(b);
    return -1;
  };
  // Per bounce: the servo frames' true errors, and the cycles led by the line of sight because
  // the filter's prediction was missing or off the ball by more than max_prediction_px (it
  // gated the post-bounce observations and restarted).
  std::vector<std::vector<double>> per_bounce(rec.bounces.size());
  std::vector<int> restart_cycles(rec.bounces.size(), 0);
  std::vector<std::pair<double, std::string>> worst;
  for (const auto& [k, st] : rec.status[0]) {
    if (!rec.truth.count(k) || !rec.q[0].count(k)) continue;
    const double t = k * 1e-6;
    const int shot = shotOf(t);
    if (shot < 0) continue;
    ShotState& ss = shots[shot];
    const Eigen::Vector3d pc = kin[0].cameraPose(rec.q[0][k]).inverse() * rec.truth[k];
    const double err = pc.z() > 0 ? (K.project(pc) - K.centre()).norm() : 1e9;
    if (st.mode == topspin::TrackingStatus::MODE_POINTING && ss.servo == 0) ss.pointed = true;
    const bool servoing = st.mode == topspin::TrackingStatus::MODE_SERVO;
    if (servoing) {
      ++servo;
      if (ss.servo++ == 0 && ss.pointed) ++acquired_after_pointing;
      if (!ss.locked && st.error_px <= 10.0) {
        ss.locked = true;
        acquisition_frames.push_back(ss.servo);
      }
    }
    if (!ss.locked) continue;
    if (st.at_joint_limit) {
      ++limit_frames;
      continue;
    }
    if (const int b = nearBounce(t); b >= 0) {
      ++bounce_frames;
      if (servoing) transient.push_back(err), per_bounce[b].push_back(err);
      if (st.message.find("led by the line of sight") != std::string::npos)
        ++restart_cycles[b];
      continue;
    }
    char what[160];
    std::snprintf(what, sizeof(what), "t %.3f s (shot %d, %s), %.1f px", t, shot,
                  servoing ? "servo" : st.message.c_str(), err);
    worst.emplace_back(err, what);
    if (servoing) {
      tracked.push_back(err);
      over += err > 10.0;
    } else if (st.mode == topspin::TrackingStatus::MODE_POINTING &&
               st.message.find("missed") != std::string::npos) {
      blocked.push_back(err);  // the view was blocked: on the prediction alone
    }
  }
  // Per frame around each bounce (3 frames before to 8 after): true error, mode, measured error.
  for (size_t b = 0; b < rec.bounces.size(); ++b) {
    std::printf("bounce %zu at t %.4f s:", b, rec.bounces[b]);
    for (const auto& [k, st] : rec.status[0]) {
      const double t = k * 1e-6;
      if (t < rec.bounces[b] - 3 * T || t > rec.bounces[b] + 8 * T) continue;
      if (!rec.truth.count(k) || !rec.q[0].count(k)) continue;
      const Eigen::Vector3d pc = kin[0].cameraPose(rec.q[0][k]).inverse() * rec.truth[k];
      const double err = pc.z() > 0 ? (K.project(pc) - K.centre()).norm() : 1e9;
      std::printf(" %+.1f:%.1f%s", (t - rec.bounces[b]) / T, err,
                  st.mode == topspin::TrackingStatus::MODE_SERVO ? "" : st.mode == topspin::TrackingStatus::MODE_POINTING ? "p" : "l");
      if (st.message.find("line of sight") != std::string::npos) std::printf("s");
    }
    std::printf("\n");
  }
  std::sort(worst.rbegin(), worst.rend());
  std::printf("left head: %d servo frames; locked on in %zu shots after %.0f servo frames (median); "
              "%zu locked servo frames: true error median %.2f, p95 %.2f, max %.2f px, %d over "
              "10 px; %zu blocked frames on the prediction alone: max %.2f px; excluded %d at a "
              "joint limit, %d in the bounce transient; %d shots acquired after pointing at the "
              "prediction\n",
              servo, acquisition_frames.size(), eval::quantile(acquisition_frames, 0.5),
              tracked.size(), eval::quantile(tracked, 0.5), eval::quantile(tracked, 0.95),
              eval::quantile(tracked, 1.0), over, blocked.size(), eval::quantile(blocked, 1.0),
              limit_frames, bounce_frames, acquired_after_pointing);
  const long transient_over = std::count_if(transient.begin(), transient.end(), [](double e) { return e > 10.0; });
  std::printf("left head through the bounces (%zu bounces, 2 frames before to 6 after): servo frames "
              "%zu, median %.2f, max %.2f px, %ld over 10 px\n", rec.bounces.size(), transient.size(),
              eval::quantile(transient, 0.5), eval::quantile(transient, 1.0), transient_over);
  for (size_t i = 0; i < std::min<size_t>(5, worst.size()); ++i)
    std::printf("  worst: %s\n", worst[i].second.c_str());
  // Through every bounce, with the pipeline's defaults (bounce hypotheses on): within 10 px
  // (issue 7), the turn of the line of sight started before the contact (the servo's preview)
  // and the arc that flew through the bounce kept while the filter's post-bounce velocity is
  // uncertain or its state lies on the far side of the contact.
  for (size_t b = 0; b < rec.bounces.size(); ++b) {
    const bool restart = restart_cycles[b] >= 3;
    const double worst_b = eval::quantile(per_bounce[b], 1.0);
    std::printf("  bounce %zu: %zu servo frames, max %.2f px, %ld over 10 px%s\n", b,
                per_bounce[b].size(), worst_b,
                static_cast<long>(std::count_if(per_bounce[b].begin(), per_bounce[b].end(),
                                                [](double e) { return e > 10.0; })),
                restart ? " (the filter lost the ball: led by the line of sight)" : "");
    EXPECT_GE(per_bounce[b].size(), 4u) << "bounce " << b << " not followed";
    EXPECT_LE(worst_b, 10.0) << "bounce " << b;
    EXPECT_LT(restart_cycles[b], 3) << "bounce " << b << ": led by the line of sight";
  }
  ASSERT_GT(tracked.size(), 100u);
  EXPECT_LE(eval::quantile(tracked, 1.0), 10.0);
  EXPECT_GE(acquired_after_pointing, 1);
  EXPECT_GT(blocked.size(), 0u) << "no blocked frame seen: occlusion_prob not applied";
  EXPECT_LE(eval::quantile(blocked, 1.0), 10.0);

  // (2) Right head: tilt limited below where the ball flies.
  int at_limit = 0;
  for (const auto& [k, st] : rec.status[1]) {
    at_limit += st.at_joint_limit;
    EXPECT_TRUE(std::isfinite(st.command[0]) && std::isfinite(st.command[1]));
  }
  for (const auto& [k, q] : rec.q[1]) {
    ASSERT_TRUE(q.allFinite());
    EXPECT_LE(q(pantilt::kTilt), tilt_max_right + 1e-9);
  }
  std::printf("right head: %d of %zu cycles at a joint limit\n", at_limit, rec.status[1].size());
  EXPECT_GT(at_limit, 50);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_pan_tilt_tracking");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
