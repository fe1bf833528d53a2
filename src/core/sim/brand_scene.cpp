#include "topspin/sim/brand_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "topspin/vision/brand_pipeline.h"
#include "topspin/vision/brand_pose.h"
#include "topspin/pantilt/pan_tilt_layout.h"

namespace topspin {
namespace sim {

std::vector<pantilt::PanTiltKinematics> BrandSceneConfig::defaultHeads() {
  // The pipeline's heads (pantilt::defaultPanTiltLayout, config/pan_tilt_heads.yaml): one on
  // each side of the table (001), raised and set diagonally so that neither line of sight lies
  // along the common topspin (y) or sidespin (z) axes, facing the table centre at zero pan.
  std::vector<pantilt::PanTiltKinematics> h;
  for (const pantilt::PanTiltBase& b : pantilt::defaultPanTiltLayout()) h.emplace_back(b.pose());
  return h;
}

double axisErrorDeg(const Eigen::Vector3d& w_est, const Eigen::Vector3d& w_true) {
  if (w_est.norm() < 1e-12 || w_true.norm() < 1e-12) return 180.0;
  const double c = std::clamp(w_est.normalized().dot(w_true.normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

double rateErrorPct(const Eigen::Vector3d& w_est, const Eigen::Vector3d& w_true) {
  return std::abs(w_est.norm() - w_true.norm()) / w_true.norm() * 100.0;
}

double BrandSceneConfig::triggerDelay(size_t h, size_t frame) const {
  const double o = h < trigger_offset.size() ? trigger_offset[h] : 0.0;
  const double j = trigger_jitter.empty() ? 0.0 : trigger_jitter[frame % trigger_jitter.size()];
  return (o - j) / rate_hz;
}

std::string BrandSceneConfig::validate() const {
  if (!(rate_hz > 0 && std::isfinite(rate_hz))) return "rate_hz must be positive [Hz]";
  const std::string e = validateTriggers(trigger_offset, trigger_jitter, heads.size());
  return e.empty() ? spin.validate() : e;
}

std::string validateTriggers(const std::vector<double>& offset,
                             const std::vector<double>& jitter, size_t heads) {
  if (offset.size() > heads) return "trigger_offset has more entries than there are heads";
  for (double o : offset)
    if (!(o >= 0.0 && o < 1.0)) return "trigger_offset entries must be in [0, 1) frame periods";
  for (double j : jitter) {
    bool ok = j >= 0.0 && j < 1.0;
    for (double o : offset) ok = ok && (o == 0.0 || j <= o);
    if (!ok)
      return "trigger_jitter entries must be in [0, 1) frame periods and not above a staggered "
             "head's trigger_offset";
  }
  return "";
}

namespace {

bool bounceBetween(const physics::BallState& a, const physics::BallState& b) {
  return a.v.z() < 0.0 && b.v.z() > 0.0;
}

}  // namespace

std::optional<physics::BallState> stateBetween(const physics::BallState& a,
                                               const physics::BallState& b, double dt) {
  if (!(b.t > a.t) || !(dt >= 0.0) || dt > b.t - a.t || bounceBetween(a, b)) return std::nullopt;
  physics::BallState s = a;
  s.t = a.t + dt;
  const double h = b.t - a.t, u = dt / h;
  const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
  const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
  s.p = h00 * a.p + h10 * h * a.v + h01 * b.p + h11 * h * b.v;
  const double d00 = (6 * u * u - 6 * u) / h, d10 = 3 * u * u - 4 * u + 1;
  const double d01 = (-6 * u * u + 6 * u) / h, d11 = 3 * u * u - 2 * u;
  s.v = d00 * a.p + d10 * a.v + d01 * b.p + d11 * b.v;
  return s;
}

namespace {

/// The ball dt after truth[i] (0 <= dt < the frame period): between frames i and i + 1
/// stateBetween(), after the last frame a constant-acceleration extrapolation with the last
/// interval's mean acceleration; nullopt across a bounce or with one frame only.
std::optional<physics::BallState> stateAfter(const std::vector<physics::BallState>& truth,
                                             size_t i, double dt) {
  const physics::BallState& a = truth[i];
  if (dt == 0.0) return a;
  if (i + 1 < truth.size()) return stateBetween(a, truth[i + 1], dt);
  if (i == 0 || bounceBetween(truth[i - 1], a)) return std::nullopt;
  physics::BallState s = a;
  s.t = a.t + dt;
  const Eigen::Vector3d acc = (a.v - truth[i - 1].v) / (a.t - truth[i - 1].t);
  s.p = a.p + a.v * dt + 0.5 * acc * dt * dt;
  s.v = a.v + acc * dt;
  return s;
}

}  // namespace

std::vector<BrandFrame> filmBrandSpin(const BrandSceneConfig& config,
                                      const std::vector<physics::BallState>& truth,
                                      const Eigen::Quaterniond& q0,
                                      const std::optional<Eigen::Vector3d>& prior,
                                      std::mt19937_64& rng) {
  const std::string bad = config.validate();
  if (!bad.empty()) throw std::invalid_argument("brand scene: " + bad);
  std::vector<BrandFrame> out;
  // The node's brand steps (vision::BrandPipeline), one per head.
  vision::BrandPipelineConfig pipe_cfg;
  pipe_cfg.ball_radius = config.render.radius;
  pipe_cfg.recognition = config.recognition;
  std::vector<vision::BrandPipeline> pipes(config.heads.size(), vision::BrandPipeline(pipe_cfg));
  vision::BrandSpinEstimator est(config.spin);
  std::normal_distribution<double> g(0.0, 1.0);
  const vision::LongLensIntrinsics& K = config.render.camera;
  // Heads in trigger order within a frame.
  std::vector<size_t> order(config.heads.size());
  for (size_t h = 0; h < order.size(); ++h) order[h] = h;
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return config.triggerDelay(x) < config.triggerDelay(y);
  });
  Eigen::Quaterniond q = q0, q_prev = q0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const physics::BallState& s0 = truth[i];
    const double T = i > 0 ? s0.t - truth[i - 1].t : 1.0 / config.rate_hz;
    q_prev = q;
    if (i > 0) q = spinOrientation(q, truth[i - 1].w, s0.t - truth[i - 1].t);
    // The position vision system's measurement of the ball at the frame [m].
    const Eigen::Vector3d p_noise =
        config.position_noise * Eigen::Vector3d(g(rng), g(rng), g(rng));
    BrandFrame f;
    f.notes.resize(config.heads.size());
    f.head_cos_view.assign(config.heads.size(), std::nan(""));
    // A bounce between the frames changes the spin: restart the track (001 section VI).
    if (i > 0 && bounceBetween(truth[i - 1], s0)) {
      est.restart();
      f.restarted = true;
    }
    std::vector<vision::BrandSample> group;  // readings at one instant, fused by the estimator
    double group_t = s0.t;
    auto flush = [&]() {
      if (!group.empty()) est.addFrame(group_t, group);
      group.clear();
    };
    for (size_t h : order) {
      // A jittered frame of an unstaggered head is exposed before its frame's time: between
      // the previous frame and this one.
      const double delay = config.triggerDelay(h, i);
      const bool early = delay < 0.0;
      const std::optional<physics::BallState> sh =
          !early ? stateAfter(truth, i, delay)
                 : (i > 0 ? stateAfter(truth, i - 1, T + delay) : std::nullopt);
      if (!sh) {
        pipes[h].reset();
        f.notes[h] = i > 0 || !early ? "no truth between triggers (bounce)"
                                     : "no truth before the first frame";
        continue;
      }
      const physics::BallState& s = *sh;
      const Eigen::Quaterniond qh = early ? spinOrientation(q_prev, truth[i - 1].w, T + delay)
                                          : spinOrientation(q, s0.w, delay);
      BallPose pose{s.p, s.v, qh, s.w};
      const Eigen::Vector3d p_meas = s.p + p_noise;
      const pantilt::PanTiltKinematics& kin = config.heads[h];
      // The tracker keeps the ball near the image centre: aim at a slightly displaced point.
      const Eigen::Vector2d q_aim = kin.aim(s.p);
      const Eigen::Isometry3d T0 = kin.cameraPose(q_aim);
      const Eigen::Vector3d bc = T0.inverse() * s.p;
      const Eigen::Vector3d off_cam = bc + Eigen::Vector3d(
          config.tracking_noise_px * g(rng) / K.fx * bc.z(),
          config.tracking_noise_px * g(rng) / K.fy * bc.z(), 0.0);
      const Eigen::Isometry3d T_cam = kin.cameraPose(kin.aim(T0 * off_cam));
      const cv::Mat img = renderBrandView(config.render, T_cam, pose, &rng);
      f.head_cos_view[h] = (qh * config.render.brand.dir_body.normalized())
                               .dot((T_cam.translation() - s.p).normalized());
      // Ball in the image near the measured position's pixel, the brand, its pose (001 eq 7-16).
      const vision::BrandPipelineResult r = pipes[h].process(img, K, T_cam, p_meas);
      f.notes[h] = r.note;
      if (!r.read) continue;
      const vision::BrandSample& smp = r.sample;
      if (s.t != group_t) flush();
      group_t = s.t;
      group.push_back(smp);
      f.samples.push_back(smp);
      f.sample_t.push_back(s.t);
      f.sample_head.push_back(static_cast<int>(h));
      f.sample_truth.push_back(qh * config.render.brand.dir_body.normalized());
    }
    flush();
    f.t = s0.t;
    f.brand_detections = static_cast<int>(f.samples.size());
    f.brand_truth = q * config.render.brand.dir_body.normalized();
    f.estimate = est.estimate(prior);
    out.push_back(f);
  }
  return out;
}

vision::BrandSpinEstimate reestimate(const vision::BrandSpinConfig& config,
                                     const std::vector<BrandFrame>& frames, size_t k,
                                     const std::optional<Eigen::Vector3d>& prior,
                                     const std::optional<Eigen::Matrix3d>& prior_cov) {
  vision::BrandSpinEstimator est(config);
  for (size_t i = 0; i <= k && i < frames.size(); ++i) {
    const BrandFrame& f = frames[i];
    if (f.restarted) est.restart();
    // Samples at one instant are fused; each instant is one point of the track.
    for (size_t a = 0; a < f.samples.size();) {
      const double t = a < f.sample_t.size() ? f.sample_t[a] : f.t;
      size_t b = a;
      std::vector<vision::BrandSample> group;
      while (b < f.samples.size() && (b < f.sample_t.size() ? f.sample_t[b] : f.t) == t)
        group.push_back(f.samples[b++]);
      est.addFrame(t, group);
      a = b;
    }
  }
  return est.estimate(prior, prior_cov);
}

}  // namespace sim
}  // namespace topspin
