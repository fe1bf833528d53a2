/// @file topspin/DemoScorer: scores /topspin/prediction against /topspin/sim/truth in the same
/// nodelet manager (eval::PredictionScorer), so the latency observation -> prediction is measured
/// without an extra process hop. When the simulator reports it has finished (sim/finished) and
/// the pipeline has answered the last shot (a prediction stamped after the last instant the
/// scores look at: bounce - bounce_lead, hit - hit_lead; ~settle is only the longest wait for
/// it), it writes ~summary_json and ~summary_table (the demo's output) and logs the table. It also
/// collects the nodelets' FrameTiming messages (frame_timing) into the per-stage latency
/// breakdown (eval::StageProfile), added to the table and as "pipeline_stages" to the JSON.
/// Return planning: the BallSimulator executes the racket commands and reports each shot's
/// landing on sim/return_landing; this scores it against the commands (sim::ReturnScorer).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <cstdio>
#include <memory>
#include <mutex>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Int32.h>

#include <topspin/BallObservation.h>
#include <topspin/BallSpin.h>
#include <topspin/BallState.h>
#include <topspin/TrackingStatus.h>
#include <topspin/FrameTiming.h>

#include <topspin/PredictedTrajectory.h>
#include <topspin/RacketCommand.h>
#include <topspin/ReboundParameters.h>
#include <topspin/ReturnLanding.h>
#include <topspin/ShotTruth.h>

#include "topspin/io/trajectory_csv.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/scorer_params.h"
#include "topspin/eval/prediction_score.h"
#include "topspin/sim/return_score.h"
#include "topspin/eval/stage_profile.h"

namespace topspin {
namespace nodelets {

namespace {
/// A stamp rounded to the microsecond [us]: the stereo nodelet passes stamps through double
/// seconds, so equal frames may differ by a nanosecond.
std::int64_t stampKey(const ros::Time& t) { return std::llround(t.toSec() * 1e6); }
}  // namespace

class DemoScorer : public nodelet::Nodelet {
 private:
  void onInit() override;
  void onTruth(const topspin::ShotTruth::ConstPtr& msg);
  void onPrediction(const topspin::PredictedTrajectory::ConstPtr& msg);
  void onFinished(const std_msgs::Int32::ConstPtr& msg);
  void onRebound(const topspin::ReboundParameters::ConstPtr& msg);
  void onObservation(const topspin::BallObservation::ConstPtr& msg);
  void onTrueState(const topspin::BallState::ConstPtr& msg);
  void onLatency(const std_msgs::Float64::ConstPtr& msg);
  void onTiming(const topspin::FrameTiming::ConstPtr& msg);
  void onRacketCommand(const topspin::RacketCommand::ConstPtr& msg);
  void onReturnLanding(const topspin::ReturnLanding::ConstPtr& msg);
  void onTimer(const ros::WallTimerEvent&);
  void write();

  std::unique_ptr<eval::PredictionScorer> scorer_;
  /// Return planning: the BallSimulator executes each shot's racket command on its true ball
  /// and reports the landing (sim/return_landing); scored against the commands when the run
  /// ends, once every command and every shot's landing has arrived.
  sim::ReturnScorer returns_;
  std::vector<sim::ReturnExecution> executions_;
  int true_hits_ = 0;  ///< shots whose truth has a hitting-plane crossing
  bool any_command_ = false;
  ros::Subscriber command_sub_, landing_sub_;
  eval::StageProfile stages_{eval::StageProfile::imagePipelineStages()};
  std::mutex mutex_;
  std::string json_path_, table_path_;
  double settle_ = 5.0;
  double bounce_lead_ = 0.1, hit_lead_ = 0.1;
  bool finishing_ = false, written_ = false;
  /// The latest shot's last scored instant [s] (-inf before any truth) and the latest
  /// prediction stamp [s]: the summary is complete once the second is past the first.
  double last_scored_ = -std::numeric_limits<double>::infinity();
  double latest_prediction_ = -std::numeric_limits<double>::infinity();
  ros::WallTime finish_at_;
  ros::Subscriber truth_sub_, pred_sub_, finished_sub_, rebound_sub_;
  ros::Subscriber obs_sub_, true_state_sub_, latency_sub_, timing_sub_, wake_sub_;
  /// Brand mode: the spin's method and the pan-tilt trackers' errors.
  ros::Subscriber spin_sub_;
  bool seen_spin_message_ = false;  ///< a BallSpin arrived: spin is an input, not EKF state
  std::vector<ros::Subscriber> tracking_subs_;
  /// Per head: locked on the ball (a servo frame within 10 px since it was last lost) and the
  /// stamp of its last servo frame [s].
  bool locked_[2] = {false, false};
  double last_servo_[2] = {-1e9, -1e9};
  ros::WallTimer timer_;
};

void DemoScorer::onInit() {
  bridge::ScorerParams params;
  bridge::ParamSet set;
  bridge::declare(&params, &set);
  const std::string error = set.read(getPrivateNodeHandle());
  if (!error.empty()) {
    NODELET_FATAL("DemoScorer: %s", error.c_str());
    throw std::runtime_error(error);
  }
  const eval::ScoringConfig& c = params.scoring;
  settle_ = params.settle;
  bounce_lead_ = c.bounce_lead;
  hit_lead_ = c.hit_lead;
  json_path_ = params.summary_json;
  table_path_ = params.summary_table;
  scorer_ = std::make_unique<eval::PredictionScorer>(c);
  // A summary left by an earlier run must not be mistaken for this one's.
  if (!json_path_.empty()) std::remove(json_path_.c_str());
  if (!table_path_.empty()) std::remove(table_path_.c_str());
  ros::NodeHandle& nh = getNodeHandle();
  truth_sub_ = nh.subscribe("sim/truth", 50, &DemoScorer::onTruth, this);
  pred_sub_ = nh.subscribe("prediction", 500, &DemoScorer::onPrediction, this,
                           ros::TransportHints().tcpNoDelay());
  finished_sub_ = nh.subscribe("sim/finished", 1, &DemoScorer::onFinished, this);
  rebound_sub_ = nh.subscribe("rebound/parameters", 1, &DemoScorer::onRebound, this);
  // Triangulation RMSE: stereo observations against the simulator's truth at the same stamp.
  obs_sub_ = nh.subscribe("observation", 500, &DemoScorer::onObservation, this);
  true_state_sub_ = nh.subscribe("sim/true_state", 500, &DemoScorer::onTrueState, this);
  latency_sub_ = nh.subscribe("sim/pipeline_latency", 500, &DemoScorer::onLatency, this);
  wake_sub_ = nh.subscribe<std_msgs::Float64>("sim/wake_latency", 500,
                                              [this](const std_msgs::Float64::ConstPtr& m) {
                                                std::lock_guard<std::mutex> lock(mutex_);
                                                scorer_->addWakeLatency(m->data);
                                              });
  spin_sub_ = nh.subscribe<topspin::BallSpin>("spin", 100, [this](const topspin::BallSpin::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    seen_spin_message_ = true;
    scorer_->addSpinMessage(m->method == topspin::BallSpin::METHOD_BRAND);
    Eigen::Matrix3d cov;
    for (int i = 0; i < 9; ++i) cov(i / 3, i % 3) = m->spin_covariance[i];
    scorer_->addSpinEstimate(m->header.stamp.toSec(), Eigen::Vector3d(m->spin.x, m->spin.y, m->spin.z), cov,
                             m->method, m->trajectory_id);
  });
  // Tracking error on the frames a head servos on the ball once locked on (acquisition, where
  // the ball enters the view anywhere, is not tracking), not pressed against a joint limit.
  const char* heads[2] = {"pantilt_left", "pantilt_right"};
  for (int h = 0; h < 2; ++h)
    tracking_subs_.push_back(nh.subscribe<topspin::TrackingStatus>(
        std::string(heads[h]) + "/tracking", 100, [this, h](const topspin::TrackingStatus::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          const double t = m->header.stamp.toSec();
          if (m->mode != topspin::TrackingStatus::MODE_SERVO) {
            if (m->mode == topspin::TrackingStatus::MODE_LOST || t - last_servo_[h] > 0.1)
              locked_[h] = false;
            return;
          }
          if (t - last_servo_[h] > 0.1) locked_[h] = false;
          last_servo_[h] = t;
          if (m->error_px <= 10.0) locked_[h] = true;
          scorer_->addTrackingFrame(locked_[h]);
          if (locked_[h] && !m->at_joint_limit) scorer_->addTrackingError(m->error_px);
        }));
  timing_sub_ = nh.subscribe("frame_timing", 1000, &DemoScorer::onTiming, this);
  command_sub_ = nh.subscribe("racket_command", 200, &DemoScorer::onRacketCommand, this);
  landing_sub_ = nh.subscribe("sim/return_landing", 200, &DemoScorer::onReturnLanding, this);
  timer_ = nh.createWallTimer(ros::WallDuration(0.1), &DemoScorer::onTimer, this);
}

void DemoScorer::onTruth(const topspin::ShotTruth::ConstPtr& m) {
  eval::TruthRecord t;
  t.id = m->shot_id;
  t.t_launch = m->header.stamp.toSec();
  t.t_end = m->end.toSec();
  t.has_bounce = m->has_bounce;
  t.t_bounce = m->bounce.header.stamp.toSec();
  t.bounce_p = Eigen::Vector3d(m->bounce.position.x, m->bounce.position.y, m->bounce.position.z);
  t.has_hit = m->has_hit;
  t.t_hit = m->hit.header.stamp.toSec();
  t.hit_p = Eigen::Vector3d(m->hit.position.x, m->hit.position.y, m->hit.position.z);
  t.spin = Eigen::Vector3d(m->initial.spin.x, m->initial.spin.y, m->initial.spin.z);
  // The last instant a score of this shot looks at; without bounce and hit, its last frame.
  double last = -std::numeric_limits<double>::infinity();
  if (t.has_bounce) last = std::max(last, t.t_bounce - bounce_lead_);
  if (t.has_hit) last = std::max(last, t.t_hit - hit_lead_);
  if (!t.has_bounce && !t.has_hit) last = t.t_end;
  std::lock_guard<std::mutex> lock(mutex_);
  scorer_->addTruth(t);
  last_scored_ = last;
  if (m->has_hit) ++true_hits_;
}

void DemoScorer::onPrediction(const topspin::PredictedTrajectory::ConstPtr& m) {
  eval::ScoredPrediction p;
  p.t_received = ros::Time::now().toSec();
  p.t_start = m->header.stamp.toSec();
  p.has_bounce = m->has_bounce && m->bounce_on_table;
  p.bounce_p = Eigen::Vector3d(m->bounce.position.x, m->bounce.position.y, m->bounce.position.z);
  p.has_hit = m->has_hit;
  p.hit_p = Eigen::Vector3d(m->hit.position.x, m->hit.position.y, m->hit.position.z);
  p.spin_valid = m->start.spin_valid;
  p.spin = Eigen::Vector3d(m->start.spin.x, m->start.spin.y, m->start.spin.z);
  p.trajectory_id = m->start.trajectory_id;
  std::lock_guard<std::mutex> lock(mutex_);
  scorer_->addPrediction(p);
  // Spin in the EKF state (no BallSpin on `spin`: --fast, --images): the spin the prediction
  // flew with and its covariance block are the estimate whose NEES is scored, as a trajectory
  // method's. With a spin input (brand, given) the prediction's spin is that input, scored
  // from `spin` itself; without spin (--spin none) start.spin_valid is false.
  if (m->start.spin_valid && !seen_spin_message_) {
    Eigen::Matrix3d cov;
    for (int i = 0; i < 9; ++i) cov(i / 3, i % 3) = m->start.covariance[(6 + i / 3) * 9 + 6 + i % 3];
    scorer_->addSpinEstimate(p.t_start, p.spin, cov, topspin::BallSpin::METHOD_TRAJECTORY,
                             p.trajectory_id);
  }
  latest_prediction_ = std::max(latest_prediction_, p.t_start);
}

void DemoScorer::onRebound(const topspin::ReboundParameters::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (m->learnt) scorer_->setRebound(m->model, m->restitution, m->friction, m->samples);
}

void DemoScorer::onObservation(const topspin::BallObservation::ConstPtr& m) {
  if (m->source != "stereo") return;  // simulated measurements are not triangulated
  std::lock_guard<std::mutex> lock(mutex_);
  scorer_->addObservation(stampKey(m->header.stamp),
                          Eigen::Vector3d(m->position.x, m->position.y, m->position.z));
}

void DemoScorer::onTrueState(const topspin::BallState::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  scorer_->addTruePosition(stampKey(m->header.stamp),
                           Eigen::Vector3d(m->position.x, m->position.y, m->position.z));
  scorer_->addTrueSpin(m->header.stamp.toSec(), Eigen::Vector3d(m->spin.x, m->spin.y, m->spin.z));
}

void DemoScorer::onLatency(const std_msgs::Float64::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  scorer_->addPipelineLatency(m->data);
}

void DemoScorer::onTiming(const topspin::FrameTiming::ConstPtr& m) {
  const std::int64_t key = stampKey(m->header.stamp);
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < m->stages.size() && i < m->wall_times.size(); ++i)
    stages_.add(key, m->stages[i], m->wall_times[i]);
  if (m->full_frame_searches > 0) stages_.addFullFrameSearches(key, m->full_frame_searches);
}

void DemoScorer::onRacketCommand(const topspin::RacketCommand::ConstPtr& m) {
  sim::ReturnCommandRecord c;
  const std::string bad = bridge::fromMsg(*m, &c);
  if (!bad.empty()) {
    NODELET_WARN_THROTTLE(2.0, "DemoScorer: dropping a racket command: %s", bad.c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  any_command_ = true;
  returns_.addCommand(c);
}

void DemoScorer::onReturnLanding(const topspin::ReturnLanding::ConstPtr& m) {
  sim::ReturnExecution e;
  e.hit_time = m->header.stamp.toSec();
  e.commanded = m->commanded;
  e.command_stamp = m->command_stamp.toSec();
  e.feasible = m->feasible;
  e.landed = m->landed;
  e.landing = Eigen::Vector2d(m->landing.x, m->landing.y);
  std::lock_guard<std::mutex> lock(mutex_);
  executions_.push_back(e);
}

void DemoScorer::onFinished(const std_msgs::Int32::ConstPtr&) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finishing_) return;
  finishing_ = true;
  finish_at_ = ros::WallTime::now() + ros::WallDuration(settle_);
}

void DemoScorer::onTimer(const ros::WallTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!finishing_ || written_) return;
  // Answered: a prediction past the last shot's scored instants, and the simulator's landing
  // of every shot that reached the hitting plane (with return planning).
  const bool answered = latest_prediction_ > last_scored_ &&
                        (!any_command_ || static_cast<int>(executions_.size()) >= true_hits_);
  if (!answered && ros::WallTime::now() < finish_at_) return;
  if (!answered)
    NODELET_WARN("DemoScorer: no prediction after the last shot's scored instants (or not every "
                 "shot's return landing: %zu of %d) within ~settle = %.1f s of the end; writing "
                 "the summary without it", executions_.size(), true_hits_, settle_);
  write();
}

void DemoScorer::write() {
  written_ = true;
  const eval::ScoreSummary s = scorer_->summary();
  std::string table = s.table(), json = s.toJson();
  int unknown = 0;
  for (const sim::ReturnExecution& e : executions_) unknown += !returns_.addExecution(e);
  if (unknown > 0)
    NODELET_WARN("DemoScorer: %d executed returns name a racket command never received here "
                 "(counted, not scored)", unknown);
  if (any_command_) {
    const sim::ReturnScoreSummary& r = returns_.summary();
    table += r.table();
    const std::size_t close = json.rfind('}');
    if (close != std::string::npos)
      json = json.substr(0, json.find_last_not_of(" \n", close - 1) + 1) + ",\n  " +
             r.jsonFields() + "\n}\n";
  }
  const eval::StageSummary st = stages_.summary();
  if (st.frames > 0) {  // image mode (every stage reported): the per-stage breakdown
    table += st.table();
    const std::size_t close = json.rfind('}');
    if (close != std::string::npos)
      json = json.substr(0, json.find_last_not_of(" \n", close - 1) + 1) +
             ",\n  \"pipeline_stages\": " + st.json() + "\n}\n";
  }
  NODELET_INFO("DemoScorer:\n%s", table.c_str());
  try {
    if (!json_path_.empty()) io::writeFileAtomic(json_path_, json);
    if (!table_path_.empty()) io::writeFileAtomic(table_path_, table);
  } catch (const std::exception& e) {
    NODELET_ERROR("DemoScorer: cannot write the summary: %s", e.what());
  }
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::DemoScorer, nodelet::Nodelet)
