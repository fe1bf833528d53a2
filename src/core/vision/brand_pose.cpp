#include "topspin/vision/brand_pose.h"

#include <cmath>

namespace topspin {
namespace vision {

std::string LongLensIntrinsics::validate() const {
  if (!(std::isfinite(fx) && fx > 0)) return "fx must be a positive focal length [px]";
  if (!(std::isfinite(fy) && fy > 0)) return "fy must be a positive focal length [px]";
  if (!std::isfinite(cx) || !std::isfinite(cy)) return "principal point must be finite";
  if (width <= 0 || height <= 0) return "image width and height must be positive";
  return "";
}

Eigen::Vector3d ballCentreInCamera(const LongLensIntrinsics& cam, double u_b, double v_b,
                                   double distance) {
  // 001 eq (9): X_b = x̃ Z, Y_b = ỹ Z with X^2 + Y^2 + Z^2 = D^2 (eq 8).
  const Eigen::Vector3d ray = cam.ray(u_b, v_b);
  const double z = distance / ray.norm();
  return ray * z;
}

std::optional<BrandOnSphere> brandOnSphere(const LongLensIntrinsics& cam,
                                           const Eigen::Vector3d& ball_cam, double u_m,
                                           double v_m, double radius) {
  if (!ball_cam.allFinite() || !std::isfinite(u_m) || !std::isfinite(v_m) ||
      !(radius > 0) || ball_cam.z() <= radius)
    return std::nullopt;
  const Eigen::Vector3d d = cam.ray(u_m, v_m);  // X_m = s d, 001 eq (7)
  // 001 eq (11): a s^2 + b s + c = 0.
  const double a = d.squaredNorm();
  const double b = -2.0 * d.dot(ball_cam);
  const double c = ball_cam.squaredNorm() - radius * radius;
  const double disc = b * b - 4.0 * a * c;
  BrandOnSphere out;
  double s;
  if (disc < 0.0) {
    out.grazing = true;
    s = -b / (2.0 * a);  // closest approach: the limb point nearest the ray
  } else {
    s = (-b - std::sqrt(disc)) / (2.0 * a);  // the smaller root: the near side
  }
  Eigen::Vector3d p = s * d - ball_cam;  // 001 eq (12)
  if (out.grazing) p *= radius / p.norm();
  out.p_c = p;
  return out;
}

Eigen::Vector3d brandInBallFrame(const Eigen::Matrix3d& R_table_cam, const Eigen::Vector3d& p_c) {
  return (R_table_cam * p_c).normalized();  // 001 eq (16)
}

BrandProjection projectBrand(const LongLensIntrinsics& cam, const Eigen::Matrix3d& R_table_cam,
                             const Eigen::Vector3d& ball_cam, const Eigen::Vector3d& dir_table,
                             double radius) {
  BrandProjection out;
  const Eigen::Vector3d n_cam = R_table_cam.transpose() * dir_table.normalized();
  const Eigen::Vector3d p = ball_cam + radius * n_cam;
  out.pixel = cam.project(p);
  out.cos_view = -n_cam.dot(p.normalized());
  out.visible = out.cos_view > 0.0;
  return out;
}

}  // namespace vision
}  // namespace topspin
