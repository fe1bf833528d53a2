#include "topspin/sim/brand_scene.h"

#include <algorithm>
#include <cmath>

#include "topspin/vision/brand_pose.h"

namespace topspin {
namespace sim {

std::vector<vision::PanTiltKinematics> BrandSceneConfig::defaultHeads() {
  // One head on each side of the table (001), raised and set diagonally so that neither line
  // of sight lies along the common topspin (y) or sidespin (z) axes: viewed along its axis the
  // brand's circle stays on the limb.
  std::vector<vision::PanTiltKinematics> h;
  const Eigen::Vector3d bases[2] = {Eigen::Vector3d(-1.3, -1.3, 1.0), Eigen::Vector3d(1.3, 1.3, 1.0)};
  for (const Eigen::Vector3d& b : bases) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = b;
    T.linear() = Eigen::AngleAxisd(std::atan2(-b.y(), -b.x()), Eigen::Vector3d::UnitZ())
                     .toRotationMatrix();  // facing the table centre at zero pan
    h.emplace_back(T);
  }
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

std::vector<BrandFrame> filmBrandSpin(const BrandSceneConfig& config,
                                      const std::vector<physics::BallState>& truth,
                                      const Eigen::Quaterniond& q0,
                                      const std::optional<Eigen::Vector3d>& prior,
                                      std::mt19937_64& rng) {
  std::vector<BrandFrame> out;
  std::vector<vision::BrandRecognizer> recog(config.heads.size(),
                                             vision::BrandRecognizer(config.recognition));
  vision::BrandSpinEstimator est(config.spin);
  std::normal_distribution<double> g(0.0, 1.0);
  const vision::LongLensIntrinsics& K = config.render.camera;
  Eigen::Quaterniond q = q0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const physics::BallState& s = truth[i];
    if (i > 0) q = spinOrientation(q, truth[i - 1].w, s.t - truth[i - 1].t);
    BallPose pose{s.p, s.v, q, s.w};
    // The position vision system's measurement of the ball [m].
    const Eigen::Vector3d p_meas =
        s.p + config.position_noise * Eigen::Vector3d(g(rng), g(rng), g(rng));
    std::vector<vision::BrandSample> samples;
    BrandFrame f;
    for (size_t h = 0; h < config.heads.size(); ++h) {
      const vision::PanTiltKinematics& kin = config.heads[h];
      // The tracker keeps the ball near the image centre: aim at a slightly displaced point.
      const Eigen::Vector2d q_aim = kin.aim(s.p);
      const Eigen::Isometry3d T0 = kin.cameraPose(q_aim);
      const Eigen::Vector3d bc = T0.inverse() * s.p;
      const Eigen::Vector3d off_cam = bc + Eigen::Vector3d(
          config.tracking_noise_px * g(rng) / K.fx * bc.z(),
          config.tracking_noise_px * g(rng) / K.fy * bc.z(), 0.0);
      const Eigen::Isometry3d T_cam = kin.cameraPose(kin.aim(T0 * off_cam));
      const cv::Mat img = renderBrandView(config.render, T_cam, pose, &rng);
      // Ball in the image: the predicted pixel of the measured position, refined in the image.
      const Eigen::Vector3d pc_meas = T_cam.inverse() * p_meas;
      const Eigen::Vector2d guess = K.project(pc_meas);
      const double r_guess = K.fx * config.render.radius / pc_meas.z();
      vision::BallImage ball;
      if (!vision::locateBall(img, {guess.x(), guess.y(), r_guess}, 2.5 * r_guess, &ball)) {
        recog[h].reset();
        f.notes.push_back("ball not located");
        continue;
      }
      const vision::BrandDetection det = recog[h].process(img, ball);
      if (!det.found) {
        f.notes.push_back(det.reason);
        continue;
      }
      // 001 eq (8): D from the measured ball position and the camera centre.
      const double D = (p_meas - T_cam.translation()).norm();
      const Eigen::Vector3d ball_cam = vision::ballCentreInCamera(K, ball.u, ball.v, D);
      const auto on = vision::brandOnSphere(K, ball_cam, det.u, det.v, config.render.radius);
      if (!on) {
        f.notes.push_back("brand ray misses the ball");
        continue;
      }
      f.notes.push_back("brand read");
      samples.push_back({vision::brandInBallFrame(T_cam.linear(), on->p_c), det.confidence});
    }
    // A bounce between the frames changes the spin: restart the track (001 section VI).
    if (i > 0 && truth[i - 1].v.z() < 0.0 && s.v.z() > 0.0) {
      est.restart();
      f.restarted = true;
    }
    est.addFrame(s.t, samples);
    f.t = s.t;
    f.brand_detections = static_cast<int>(samples.size());
    f.samples = samples;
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
    if (frames[i].restarted) est.restart();
    est.addFrame(frames[i].t, frames[i].samples);
  }
  return est.estimate(prior, prior_cov);
}

}  // namespace sim
}  // namespace topspin
