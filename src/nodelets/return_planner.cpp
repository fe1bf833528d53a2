/// @file topspin/ReturnPlanner: for every prediction with a hitting point, plans the racket
/// command that returns the ball to the target on the opponent's half (planning::ReturnPlanner:
/// racket rebound law + flight model, Levenberg-Marquardt with Broyden updates), publishes it
/// on /topspin/racket_command with rviz markers (the racket face and the planned return arc) on
/// /topspin/return_markers, and serves /topspin/plan_return. All planning lives in core.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <topspin/PlanReturn.h>
#include <topspin/PredictedTrajectory.h>
#include <topspin/RacketCommand.h>

#include "topspin/physics/propagator.h"
#include "topspin/planning/return_planner.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/node_params.h"
#include "topspin/ros/return_planner_params.h"

namespace topspin {
namespace nodelets {

namespace {

using bridge::toPointMsg;
using bridge::toVector3Msg;

/// The ball at the prediction's hitting point with a 9x9 covariance: the position block from
/// hit_covariance, velocity and spin from the start state's covariance (they change little in
/// the flight to the plane). "" or the reason it cannot be used.
std::string hitState(const topspin::PredictedTrajectory& m, physics::BallState* s,
                     Eigen::Matrix<double, 9, 9>* P) {
  if (!m.has_hit) return "the prediction has no hitting point";
  const auto& h = m.hit;
  s->t = h.header.stamp.toSec();
  s->p = Eigen::Vector3d(h.position.x, h.position.y, h.position.z);
  s->v = Eigen::Vector3d(h.velocity.x, h.velocity.y, h.velocity.z);
  s->w = h.spin_valid ? Eigen::Vector3d(h.spin.x, h.spin.y, h.spin.z) : Eigen::Vector3d::Zero();
  if (!std::isfinite(s->t) || s->t <= 0 || !s->p.allFinite() || !s->v.allFinite() ||
      !s->w.allFinite())
    return "hit state is not finite";
  P->setZero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) (*P)(i, j) = m.hit_covariance[3 * i + j];
  for (int i = 3; i < 9; ++i)
    for (int j = 3; j < 9; ++j) (*P)(i, j) = m.start.covariance[9 * i + j];
  if (!h.spin_valid) {
    // No spin in the prediction: the planner's own prior, uncorrelated with the velocity (the
    // start's spin rows would otherwise be kept beside a smaller spin variance than theirs: a
    // flight's first predictions carry init_spin_sigma 300 rad/s, and P was not PSD).
    P->block<6, 3>(0, 6).setZero();
    P->block<3, 6>(6, 0).setZero();
    P->bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 100.0 * 100.0;
  }
  if (!P->allFinite()) return "hit covariance is not finite";
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(*P);
  // Relative to the matrix's scale (variances from mm² to 1e4 (rad/s)²).
  const double scale = std::max(1.0, eig.eigenvalues().cwiseAbs().maxCoeff());
  if (eig.eigenvalues().minCoeff() < -1e-12 * scale) {
    char why[160];
    std::snprintf(why, sizeof(why),
                  "hit covariance is not positive semi-definite (eigenvalue %.3g of %.3g)",
                  eig.eigenvalues().minCoeff(), scale);
    return why;
  }
  return "";
}

}  // namespace

class ReturnPlanner : public nodelet::Nodelet {
 private:
  void onInit() override;
  void onPrediction(const topspin::PredictedTrajectory::ConstPtr& msg);
  bool onPlan(topspin::PlanReturn::Request& req, topspin::PlanReturn::Response& res);
  topspin::RacketCommand plan(const physics::BallState& ball, const Eigen::Matrix<double, 9, 9>& P,
                              const planning::ReturnTarget& target, const std_msgs::Header& header,
                              int trajectory_id);
  void publishMarkers(const topspin::RacketCommand& cmd, const planning::ReturnPlan& plan);

  bridge::ReturnPlannerParams params_;
  physics::Model model_;
  planning::ReturnTarget target_;
  std::unique_ptr<planning::ReturnPlanner> planner_;
  std::mutex mutex_;
  topspin::PredictedTrajectory::ConstPtr latest_;
  std::map<int, double> last_plan_;  ///< trajectory id -> stamp of its last plan [s]
  ros::Subscriber prediction_sub_;
  ros::Publisher command_pub_, marker_pub_;
  ros::ServiceServer plan_srv_;
};

void ReturnPlanner::onInit() {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  std::string error = set.read(getPrivateNodeHandle());
  planning::PlannerConfig config;
  if (error.empty() && bridge::loadModelParam(params_.model, params_.setup, &model_, &error))
    error = bridge::toPlanner(params_, &config, &target_);
  if (error.empty()) error = planning::validate(target_, model_.table);
  if (!error.empty()) {
    NODELET_FATAL("ReturnPlanner: %s", error.c_str());
    throw std::runtime_error(error);
  }
  planner_ = std::make_unique<planning::ReturnPlanner>(model_, config);
  ros::NodeHandle& nh = getNodeHandle();
  command_pub_ = nh.advertise<topspin::RacketCommand>("racket_command", 10);
  marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("return_markers", 2);
  prediction_sub_ = nh.subscribe("prediction", 20, &ReturnPlanner::onPrediction, this);
  plan_srv_ = nh.advertiseService("plan_return", &ReturnPlanner::onPlan, this);
  NODELET_INFO("ReturnPlanner: target (%.2f, %.2f) m, %s racket law, max %.1f m/s",
               target_.landing.x(), target_.landing.y(), params_.racket_law.c_str(),
               params_.planner.limits.max_speed);
}

topspin::RacketCommand ReturnPlanner::plan(const physics::BallState& ball,
                                           const Eigen::Matrix<double, 9, 9>& P,
                                           const planning::ReturnTarget& target,
                                           const std_msgs::Header& header, int trajectory_id) {
  const auto t0 = std::chrono::steady_clock::now();
  const planning::ReturnPlan p = planner_->plan(ball, P, target);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  topspin::RacketCommand c;
  c.header = header;
  c.trajectory_id = trajectory_id;
  c.feasible = p.feasible;
  c.reason = p.reason;
  const double surface = model_.table.surface_z;
  c.target = toPointMsg(Eigen::Vector3d(target.landing.x(), target.landing.y(), surface));
  c.hit_time = bridge::toRosTime(ball.t);
  c.ball_position = toPointMsg(ball.p);
  c.plan_time = dt;
  if (p.feasible) {
    c.racket_position = toPointMsg(p.racket_position);
    c.racket_normal = toVector3Msg(p.racket.normal);
    c.racket_velocity = toVector3Msg(p.racket.velocity);
    c.ball_velocity_out = toVector3Msg(p.outgoing.v);
    c.ball_spin_out = toVector3Msg(p.outgoing.w);
    c.landing = toPointMsg(Eigen::Vector3d(p.landing.x(), p.landing.y(), surface));
    c.landing_time = bridge::toRosTime(p.landing_time);
    for (int i = 0; i < 4; ++i) c.landing_covariance[i] = p.landing_covariance(i / 2, i % 2);
    c.net_height_above_top = p.net_height_above_top;
    publishMarkers(c, p);
  }
  return c;
}

void ReturnPlanner::publishMarkers(const topspin::RacketCommand& cmd,
                                   const planning::ReturnPlan& plan) {
  if (marker_pub_.getNumSubscribers() == 0) return;
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker face;
  face.header = cmd.header;
  face.ns = "racket";
  face.id = 0;
  face.type = visualization_msgs::Marker::CYLINDER;
  face.pose.position = cmd.racket_position;
  const Eigen::Quaterniond q =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), plan.racket.normal);
  face.pose.orientation.w = q.w();
  face.pose.orientation.x = q.x();
  face.pose.orientation.y = q.y();
  face.pose.orientation.z = q.z();
  face.scale.x = face.scale.y = 0.15;  // a racket blade is about 15 cm across
  face.scale.z = 0.01;
  face.color.r = 0.8;
  face.color.a = 0.8;
  arr.markers.push_back(face);
  visualization_msgs::Marker arc;
  arc.header = cmd.header;
  arc.ns = "return_arc";
  arc.id = 0;
  arc.type = visualization_msgs::Marker::LINE_STRIP;
  arc.pose.orientation.w = 1.0;
  arc.scale.x = 0.01;
  arc.color.g = 0.8;
  arc.color.b = 0.2;
  arc.color.a = 1.0;
  physics::FlyOptions opt;
  opt.max_bounces = 1;
  opt.hit_plane.enabled = false;
  opt.horizon = 2.0;
  for (const physics::BallState& s : physics::Propagator(model_).fly(plan.outgoing, opt).samples)
    arc.points.push_back(toPointMsg(s.p));
  arr.markers.push_back(arc);
  marker_pub_.publish(arr);
}

void ReturnPlanner::onPrediction(const topspin::PredictedTrajectory::ConstPtr& msg) {
  physics::BallState ball;
  Eigen::Matrix<double, 9, 9> P;
  const std::string bad = hitState(*msg, &ball, &P);
  if (!msg->has_hit) return;  // nothing to return (yet)
  if (!bad.empty()) {
    NODELET_WARN_THROTTLE(2.0, "ReturnPlanner: dropping /topspin/prediction: %s", bad.c_str());
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = msg;
    const double stamp = msg->header.stamp.toSec();
    auto it = last_plan_.find(msg->trajectory_id);
    if (params_.replan_period > 0 && it != last_plan_.end() &&
        stamp - it->second < params_.replan_period && stamp >= it->second)
      return;
    last_plan_[msg->trajectory_id] = stamp;
    while (last_plan_.size() > 64) last_plan_.erase(last_plan_.begin());
  }
  const topspin::RacketCommand cmd = plan(ball, P, target_, msg->header, msg->trajectory_id);
  if (!cmd.feasible)
    NODELET_WARN_THROTTLE(2.0, "ReturnPlanner: flight %d: no feasible return: %s",
                          msg->trajectory_id, cmd.reason.c_str());
  command_pub_.publish(cmd);
}

bool ReturnPlanner::onPlan(topspin::PlanReturn::Request& req, topspin::PlanReturn::Response& res) {
  planning::ReturnTarget target = target_;
  target.landing = Eigen::Vector2d(req.target.x, req.target.y);
  target.net_clearance = req.net_clearance;
  std::string bad = planning::validate(target, model_.table);
  physics::BallState ball;
  Eigen::Matrix<double, 9, 9> P;
  std_msgs::Header header;
  int id = -1;
  if (bad.empty() && req.use_latest) {
    topspin::PredictedTrajectory::ConstPtr latest;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      latest = latest_;
    }
    if (!latest) {
      bad = "no prediction with a hitting point received yet";
    } else {
      bad = hitState(*latest, &ball, &P);
      header = latest->header;
      id = latest->trajectory_id;
    }
  } else if (bad.empty()) {
    bridge::StateInfo info;
    bad = bridge::fromMsg(req.ball, &ball, &P, &info);
    header = req.ball.header;
    id = info.trajectory_id;
  }
  if (!bad.empty()) {
    res.success = false;
    res.message = bad;
    return true;
  }
  res.command = plan(ball, P, target, header, id);
  res.success = res.command.feasible;
  res.message = res.command.feasible ? "" : res.command.reason;
  return true;
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::ReturnPlanner, nodelet::Nodelet)
