#include "topspin/sim/pan_tilt_rig.h"

#include <algorithm>
#include <cmath>

#include "topspin/vision/pan_tilt_layout.h"

namespace topspin {
namespace sim {

PanTiltRigConfig::PanTiltRigConfig() {
  names.clear();
  for (const vision::PanTiltBase& b : vision::defaultPanTiltLayout()) {
    names.push_back(b.name);
    heads.push_back(b.kinematics());
  }
}

std::string PanTiltRigConfig::validate() const {
  if (heads.empty()) return "no pan-tilt head";
  if (names.size() != heads.size()) return "one name per pan-tilt head is needed";
  for (const std::string& n : names)
    if (n.empty()) return "a pan-tilt head has an empty name";
  if (!(command_timeout > 0)) return "command_timeout must be positive [s]";
  if (!home.allFinite()) return "home must be finite [m]";
  if (!head_limits.empty() && head_limits.size() != heads.size())
    return "head_limits needs one entry per head";
  for (const vision::PanTiltLimits& l : head_limits)
    if (!l.validate().empty()) return l.validate();
  std::string e = limits.validate();
  if (e.empty()) e = render.camera.validate();
  return e;
}

PanTiltRig::PanTiltRig(const PanTiltRigConfig& config) : config_(config) {
  for (std::size_t h = 0; h < config_.heads.size(); ++h) {
    const vision::PanTiltKinematics& k = config_.heads[h];
    heads_.emplace_back(k, h < config_.head_limits.size() ? config_.head_limits[h] : config_.limits,
                        k.aim(config_.home));
  }
}

std::string PanTiltRig::command(std::size_t h, double t_now, double t_stamp,
                                const std::vector<double>& qdot) {
  if (h >= heads_.size()) return "no such head";
  if (qdot.size() != vision::kPanTiltJoints)
    return "command has " + std::to_string(qdot.size()) + " velocities, expected 2 (pan, tilt)";
  if (!std::isfinite(qdot[vision::kPan]) || !std::isfinite(qdot[vision::kTilt]))
    return "command velocity is not finite";
  if (!std::isfinite(t_stamp) || t_now - t_stamp > config_.command_timeout)
    return "command is stale (stamped " + std::to_string(t_now - t_stamp) + " s ago)";
  if (t_stamp > t_now + config_.command_timeout) return "command stamped in the future";
  vision::PanTiltHead& head = heads_[h];
  head.command(std::max(t_stamp, head.time()),
               Eigen::Vector2d(qdot[vision::kPan], qdot[vision::kTilt]));
  return "";
}

void PanTiltRig::advanceTo(double t, const physics::BallState* ball) {
  for (vision::PanTiltHead& h : heads_)
    if (t > h.time()) h.advanceTo(t);
  if (!ball) {
    have_ball_ = false;
    return;
  }
  // Orientation: constant spin between two true states.
  if (have_ball_ && ball->t > ball_.t) q_ball_ = spinOrientation(q_ball_, ball_.w, ball->t - ball_.t);
  ball_ = *ball;
  have_ball_ = true;
}

std::optional<Eigen::Vector2d> PanTiltRig::ballPixel(std::size_t h) const {
  if (!have_ball_ || h >= heads_.size()) return std::nullopt;
  const Eigen::Vector3d pc = heads_[h].cameraPose().inverse() * ball_.p;
  if (pc.z() <= config_.render.radius) return std::nullopt;
  return config_.render.camera.project(pc);
}

bool PanTiltRig::inView(std::size_t h) const {
  const std::optional<Eigen::Vector2d> px = ballPixel(h);
  if (!px) return false;
  const vision::LongLensIntrinsics& K = config_.render.camera;
  const double z = (heads_[h].cameraPose().inverse() * ball_.p).z();
  const double r = K.fx * config_.render.radius / z;  // apparent radius [px]
  return px->x() > -r && px->x() < K.width + r && px->y() > -r && px->y() < K.height + r;
}

cv::Mat PanTiltRig::render(std::size_t h, std::mt19937_64* rng) const {
  BallPose pose;
  if (have_ball_) {
    pose.p = ball_.p;
    pose.v = ball_.v;
    pose.w = ball_.w;
    pose.q_table_body = q_ball_;
  } else {
    pose.p = Eigen::Vector3d(0, 0, -100.0);  // far below the floor: an empty view
  }
  return renderBrandView(config_.render, heads_[h].cameraPose(), pose, rng);
}

}  // namespace sim
}  // namespace topspin
