#include "topspin/sim/pan_tilt_rig.h"

#include <algorithm>
#include <cmath>

#include "topspin/sim/brand_scene.h"
#include "topspin/pantilt/pan_tilt_layout.h"

namespace topspin {
namespace sim {

PanTiltRigConfig::PanTiltRigConfig() {
  names.clear();
  for (const pantilt::PanTiltBase& b : pantilt::defaultPanTiltLayout()) {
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
  if (const std::string e = validateTriggers(trigger_offset, trigger_jitter, heads.size());
      !e.empty())
    return e;
  if (!head_limits.empty() && head_limits.size() != heads.size())
    return "head_limits needs one entry per head";
  for (const pantilt::PanTiltLimits& l : head_limits)
    if (!l.validate().empty()) return l.validate();
  std::string e = limits.validate();
  if (e.empty()) e = render.camera.validate();
  return e;
}

PanTiltRig::PanTiltRig(const PanTiltRigConfig& config) : config_(config) {
  for (std::size_t h = 0; h < config_.heads.size(); ++h) {
    const pantilt::PanTiltKinematics& k = config_.heads[h];
    heads_.emplace_back(k, h < config_.head_limits.size() ? config_.head_limits[h] : config_.limits,
                        k.aim(config_.home));
  }
  exposure_.resize(heads_.size());
}

double PanTiltRig::triggerOffset(std::size_t h) const {
  return h < config_.trigger_offset.size() ? config_.trigger_offset[h] : 0.0;
}

double PanTiltRig::exposureTime(std::size_t h) const {
  return h < exposure_.size() ? exposure_[h].t : std::nan("");
}

std::string PanTiltRig::command(std::size_t h, double t_now, double t_stamp,
                                const std::vector<double>& qdot) {
  if (h >= heads_.size()) return "no such head";
  if (qdot.size() != pantilt::kPanTiltJoints)
    return "command has " + std::to_string(qdot.size()) + " velocities, expected 2 (pan, tilt)";
  if (!std::isfinite(qdot[pantilt::kPan]) || !std::isfinite(qdot[pantilt::kTilt]))
    return "command velocity is not finite";
  if (!std::isfinite(t_stamp) || t_now - t_stamp > config_.command_timeout)
    return "command is stale (stamped " + std::to_string(t_now - t_stamp) + " s ago)";
  if (t_stamp > t_now + config_.command_timeout) return "command stamped in the future";
  pantilt::PanTiltHead& head = heads_[h];
  head.command(std::max(t_stamp, head.time()),
               Eigen::Vector2d(qdot[pantilt::kPan], qdot[pantilt::kTilt]));
  return "";
}

void PanTiltRig::advanceTo(double t, const physics::BallState* ball) {
  const bool had_ball = have_ball_;
  const physics::BallState prev = ball_;
  const Eigen::Quaterniond q_prev = q_ball_;
  const double t_prev = last_t_;
  if (ball) {
    // Orientation: constant spin between two true states.
    if (have_ball_ && ball->t > ball_.t) q_ball_ = spinOrientation(q_ball_, ball_.w, ball->t - ball_.t);
    ball_ = *ball;
  }
  have_ball_ = ball != nullptr;
  // Trigger jitter: this call's frame n is exposed jitter[n] of the frame earlier by every head,
  // as in the bench's scene (sim::BrandSceneConfig): an unstaggered head at t - jitter (t -
  // t_prev), a staggered one at t_prev + (offset - jitter) (t - t_prev).
  const std::vector<double>& jit = config_.trigger_jitter;
  const double j = jit.empty() ? 0.0 : jit[frames_ % jit.size()];
  if (t > t_prev || std::isnan(t_prev)) ++frames_;
  for (std::size_t h = 0; h < heads_.size(); ++h) {
    // The exposure as a share of the interval from the previous call.
    const double off = (triggerOffset(h) == 0.0 ? 1.0 : triggerOffset(h)) - j;
    Exposure& e = exposure_[h];
    if (off == 1.0) {
      if (t > heads_[h].time()) heads_[h].advanceTo(t);
      e.t = t;
      e.have_ball = have_ball_;
      e.ball = ball_;
      e.q = q_ball_;
      continue;
    }
    // A staggered head: its exposure between the previous frame and this one.
    if (!(t > t_prev)) continue;  // first call (NaN) or time not moving: no exposure
    const double th = t_prev + off * (t - t_prev);
    if (th > heads_[h].time()) heads_[h].advanceTo(th);
    e.t = th;
    e.have_ball = false;
    if (!had_ball || !ball) continue;
    const std::optional<physics::BallState> s = stateBetween(prev, *ball, th - prev.t);
    if (!s) continue;
    e.have_ball = true;
    e.ball = *s;
    e.q = spinOrientation(q_prev, prev.w, th - prev.t);
  }
  if (std::isnan(last_t_) || t > last_t_) last_t_ = t;
}

std::optional<Eigen::Vector2d> PanTiltRig::ballPixel(std::size_t h) const {
  if (h >= heads_.size() || !exposure_[h].have_ball) return std::nullopt;
  const Eigen::Vector3d pc = heads_[h].cameraPose().inverse() * exposure_[h].ball.p;
  if (pc.z() <= config_.render.radius) return std::nullopt;
  return config_.render.camera.project(pc);
}

bool PanTiltRig::inView(std::size_t h) const {
  const std::optional<Eigen::Vector2d> px = ballPixel(h);
  if (!px) return false;
  const vision::LongLensIntrinsics& K = config_.render.camera;
  const double z = (heads_[h].cameraPose().inverse() * exposure_[h].ball.p).z();
  const double r = K.fx * config_.render.radius / z;  // apparent radius [px]
  return px->x() > -r && px->x() < K.width + r && px->y() > -r && px->y() < K.height + r;
}

cv::Mat PanTiltRig::render(std::size_t h, std::mt19937_64* rng) const {
  BallPose pose;
  if (h < exposure_.size() && exposure_[h].have_ball) {
    const Exposure& e = exposure_[h];
    pose.p = e.ball.p;
    pose.v = e.ball.v;
    pose.w = e.ball.w;
    pose.q_table_body = e.q;
  } else {
    pose.p = Eigen::Vector3d(0, 0, -100.0);  // far below the floor: an empty view
  }
  return renderBrandView(config_.render, heads_[h].cameraPose(), pose, rng);
}

}  // namespace sim
}  // namespace topspin
