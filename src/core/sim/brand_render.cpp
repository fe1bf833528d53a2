#include "topspin/sim/brand_render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace topspin {
namespace sim {

Eigen::Quaterniond spinOrientation(const Eigen::Quaterniond& q, const Eigen::Vector3d& w,
                                   double dt) {
  const double angle = w.norm() * dt;
  if (angle < 1e-12) return q;
  return (Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized())) * q).normalized();
}

namespace {

struct SubPose {
  Eigen::Vector3d c_cam;        // ball centre, optical frame [m]
  Eigen::Matrix3d R_body_cam;   // optical -> body rotation
  double gain;
};

}  // namespace

cv::Mat renderBrandView(const BrandRenderConfig& cfg, const Eigen::Isometry3d& T_table_cam,
                        const BallPose& ball, std::mt19937_64* rng) {
  const vision::LongLensIntrinsics& K = cfg.camera;
  cv::Mat img(K.height, K.width, CV_32F);
  const Lighting& L = cfg.light;
  for (int v = 0; v < K.height; ++v) {
    float* row = img.ptr<float>(v);
    for (int u = 0; u < K.width; ++u)
      row[u] = static_cast<float>(L.background + L.background_gradient * (u + v) /
                                                     (K.width + K.height));
  }
  const Eigen::Isometry3d T_cam_table = T_table_cam.inverse();
  const Eigen::Matrix3d R_cam_table = T_cam_table.linear();
  const Eigen::Vector3d l_cam = (R_cam_table * L.light_dir.normalized());
  const int ns = std::max(1, cfg.blur_samples);
  std::vector<SubPose> poses;
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (int k = 0; k < ns; ++k) {
    const double tau = ns == 1 ? 0.0 : cfg.exposure * ((k + 0.5) / ns - 0.5);
    SubPose sp;
    const Eigen::Vector3d p = ball.p + ball.v * tau;
    sp.c_cam = T_cam_table * p;
    const Eigen::Quaterniond q = spinOrientation(ball.q_table_body, ball.w, tau);
    sp.R_body_cam = q.toRotationMatrix().transpose() * T_table_cam.linear();
    sp.gain = L.gain * std::max(0.2, 1.0 + L.gain_gradient * p.x());
    if (sp.c_cam.z() <= cfg.radius * 2) continue;  // behind or at the lens: nothing visible
    poses.push_back(sp);
    const Eigen::Vector2d px = K.project(sp.c_cam);
    const double rpx = K.fx * cfg.radius / (sp.c_cam.z() - cfg.radius) + 2.0;
    umin = std::min(umin, px.x() - rpx);
    umax = std::max(umax, px.x() + rpx);
    vmin = std::min(vmin, px.y() - rpx);
    vmax = std::max(vmax, px.y() + rpx);
  }
  const int u0 = std::max(0, static_cast<int>(std::floor(umin)));
  const int u1 = std::min(K.width - 1, static_cast<int>(std::ceil(umax)));
  const int v0 = std::max(0, static_cast<int>(std::floor(vmin)));
  const int v1 = std::min(K.height - 1, static_cast<int>(std::ceil(vmax)));
  const int ss = std::max(1, cfg.supersample);
  const double r2 = cfg.radius * cfg.radius;
  const double cos_brand = std::cos(cfg.brand.angular_radius);
  const Eigen::Vector3d brand_dir = cfg.brand.dir_body.normalized();
  for (int v = v0; !poses.empty() && v <= v1; ++v) {
    float* row = img.ptr<float>(v);
    for (int u = u0; u <= u1; ++u) {
      double acc = 0.0;
      const int n = ss * ss * static_cast<int>(poses.size());
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const Eigen::Vector3d d =
              K.ray(u + (sx + 0.5) / ss - 0.5, v + (sy + 0.5) / ss - 0.5).normalized();
          for (const SubPose& sp : poses) {
            const double b = d.dot(sp.c_cam);
            const double disc = b * b - (sp.c_cam.squaredNorm() - r2);
            if (disc < 0.0) {
              acc += row[u];
              continue;
            }
            const Eigen::Vector3d hit = (b - std::sqrt(disc)) * d;
            const Eigen::Vector3d nrm = (hit - sp.c_cam) / cfg.radius;
            double albedo = 1.0;
            if (cfg.brand.printed && (sp.R_body_cam * nrm).dot(brand_dir) > cos_brand)
              albedo = cfg.brand.albedo;
            const double lambert = std::max(0.0, nrm.dot(l_cam));
            const Eigen::Vector3d refl = 2.0 * nrm.dot(l_cam) * nrm - l_cam;
            const double spec = lambert > 0 ? std::pow(std::max(0.0, -refl.dot(d)), L.shininess)
                                            : 0.0;
            acc += sp.gain * (albedo * (L.ambient + L.diffuse * lambert) + L.specular * spec);
          }
        }
      row[u] = static_cast<float>(acc / n);
    }
  }
  if (rng && cfg.noise_sigma > 0) {
    cv::Mat noise(img.size(), CV_32F);
    cv::RNG cvrng(static_cast<std::uint64_t>((*rng)()));
    cvrng.fill(noise, cv::RNG::NORMAL, 0.0, cfg.noise_sigma);
    img += noise;
  }
  cv::Mat out;
  img.convertTo(out, CV_8U);  // saturating
  return out;
}

}  // namespace sim
}  // namespace topspin
