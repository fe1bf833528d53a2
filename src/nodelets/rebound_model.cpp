/// @file topspin/ReboundModel: detects bounces in /topspin/state (rebound::BounceDetector), learns
/// the rebound coefficients online (rebound::ReboundLearner: 001 eq (20) least squares, or e and
/// μ of the friction model), publishes them latched on /topspin/rebound/parameters and serves
/// /topspin/compute_rebound with the current model.
#include <memory>
#include <mutex>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <topspin/ComputeRebound.h>

#include "topspin/physics/model.h"
#include "topspin/estimation/bounce_detector.h"
#include "topspin/estimation/rebound_learner.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/node_params.h"
#include "topspin/ros/rebound_params.h"

namespace topspin {
namespace nodelets {

class ReboundModel : public nodelet::Nodelet {
 private:
  void onInit() override;
  bool readParameters(std::string* error);
  void onState(const topspin::BallState::ConstPtr& msg);
  bool onCompute(topspin::ComputeRebound::Request& req, topspin::ComputeRebound::Response& res);
  void publish(double stamp);

  bridge::ReboundNodeParams params_;
  physics::Model model_;
  rebound::BounceDetectorConfig detector_config_;
  rebound::LearnerConfig learner_config_;
  std::unique_ptr<rebound::BounceDetector> detector_;
  std::unique_ptr<rebound::ReboundLearner> learner_;
  rebound::ReboundFit fit_;
  std::mutex mutex_;
  ros::Subscriber state_sub_;
  ros::Publisher params_pub_;
  ros::ServiceServer compute_srv_;
};

bool ReboundModel::readParameters(std::string* error) {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  *error = set.read(getPrivateNodeHandle());
  if (!error->empty()) return false;
  if (!bridge::loadModelParam(params_.model, params_.setup, &model_, error)) return false;
  rebound::parseReboundKind(params_.rebound_kind, &model_.rebound.kind);
  detector_config_ = params_.detector;
  learner_config_ = params_.learner;
  for (const std::string& err :
       {rebound::validate(detector_config_), rebound::validate(learner_config_)}) {
    if (!err.empty()) {
      *error = "parameters: " + err;
      return false;
    }
  }
  return true;
}

void ReboundModel::onInit() {
  std::string error;
  if (!readParameters(&error)) {
    NODELET_FATAL("ReboundModel: %s", error.c_str());
    throw std::runtime_error(error);
  }
  detector_ = std::make_unique<rebound::BounceDetector>(model_, detector_config_);
  learner_ = std::make_unique<rebound::ReboundLearner>(model_.rebound, learner_config_);
  fit_ = learner_->fit();
  ros::NodeHandle& nh = getNodeHandle();
  params_pub_ = nh.advertise<topspin::ReboundParameters>("rebound/parameters", 1, true);
  state_sub_ = nh.subscribe("state", 200, &ReboundModel::onState, this);
  compute_srv_ = nh.advertiseService("compute_rebound", &ReboundModel::onCompute, this);
  publish(ros::Time::now().toSec());
  NODELET_INFO("ReboundModel: learning %s (prior e %.3f, mu %.3f)", params_.rebound_kind.c_str(),
               model_.rebound.restitution, model_.rebound.friction);
}

void ReboundModel::publish(double stamp) {
  topspin::ReboundParameters m =
      bridge::toMsg(fit_.params, fit_.samples, fit_.rms_residual, fit_.learnt, stamp);
  m.rejected = fit_.rejected;
  m.note = fit_.note;
  params_pub_.publish(m);
}

void ReboundModel::onState(const topspin::BallState::ConstPtr& msg) {
  physics::BallState s;
  estimation::StateCovariance P;
  bridge::StateInfo info;
  const std::string err = bridge::fromMsg(*msg, &s, &P, &info);
  if (!err.empty()) {
    NODELET_WARN_THROTTLE(2.0, "ReboundModel: dropping /topspin/state: %s", err.c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  rebound::BounceSample sample;
  if (!detector_->add(s, info.trajectory_id, info.spin_valid && params_.learner.fit_spin_rows, &sample))
    return;
  const bool taken = learner_->add(sample);
  fit_ = learner_->fit();
  if (!taken)
    NODELET_WARN("ReboundModel: bounce at (%.3f, %.3f) refused (%s)", sample.position.x(),
                 sample.position.y(), fit_.note.c_str());
  else
    NODELET_INFO("ReboundModel: bounce %d at (%.3f, %.3f): e %.3f, mu %.3f, rms %.3f m/s%s%s%s",
                 fit_.samples, sample.position.x(), sample.position.y(), fit_.params.restitution,
                 fit_.params.friction, fit_.rms_residual, fit_.learnt ? "" : " (not learnt)",
                 fit_.note.empty() ? "" : "; ", fit_.note.c_str());
  publish(sample.t);  // the rejection count and note change too
}

bool ReboundModel::onCompute(topspin::ComputeRebound::Request& req,
                             topspin::ComputeRebound::Response& res) {
  const Eigen::Vector3d v(req.velocity.x, req.velocity.y, req.velocity.z);
  const Eigen::Vector3d w(req.spin.x, req.spin.y, req.spin.z);
  if (!v.allFinite() || !w.allFinite()) {
    res.success = false;
    res.message = "velocity and spin must be finite";
    return true;
  }
  if (v.z() >= 0.0) {
    res.success = false;
    res.message = "velocity.z must be negative (the ball must be moving into the table)";
    return true;
  }
  if (v.norm() > 50.0 || w.norm() > 2000.0) {
    res.success = false;
    res.message = "velocity above 50 m/s or spin above 2000 rad/s";
    return true;
  }
  rebound::ReboundParams p;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    p = fit_.params;
  }
  const rebound::ReboundResult r = rebound::applyRebound(p, v, w);
  res.success = true;
  res.velocity_out = bridge::toVector3Msg(r.v);
  res.spin_out = bridge::toVector3Msg(r.w);
  res.rolling = r.rolling;
  return true;
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::ReboundModel, nodelet::Nodelet)
