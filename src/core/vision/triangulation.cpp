#include "topspin/vision/triangulation.h"

#include <ceres/ceres.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace topspin {
namespace vision {
namespace {

/// Whitened pixel reprojection residual of a table point in one camera (plumb_bob).
struct ReprojectionCost {
  ReprojectionCost(const Camera& cam, const Eigen::Vector2d& pixel, double sigma)
      : pixel_(pixel), inv_sigma_(1.0 / sigma) {
    const Eigen::Isometry3d T = cam.poseInTable().inverse();
    R_ = T.linear();
    t_ = T.translation();
    K_ = cam.info().K;
    for (int i = 0; i < 5; ++i) d_[i] = cam.info().D[i];
  }
  template <typename T>
  bool operator()(const T* X, T* residual) const {
    T pc[3];
    for (int r = 0; r < 3; ++r)
      pc[r] = R_(r, 0) * X[0] + R_(r, 1) * X[1] + R_(r, 2) * X[2] + t_(r);
    if (pc[2] < T(1e-6)) return false;
    const T x = pc[0] / pc[2], y = pc[1] / pc[2];
    T xd, yd;
    distortNormalised(d_, x, y, &xd, &yd);
    const T u = K_(0, 0) * xd + K_(0, 1) * yd + K_(0, 2), v = K_(1, 1) * yd + K_(1, 2);
    residual[0] = (u - pixel_.x()) * inv_sigma_;
    residual[1] = (v - pixel_.y()) * inv_sigma_;
    return true;
  }
  Eigen::Vector2d pixel_;
  double inv_sigma_;
  Eigen::Matrix3d R_, K_;
  Eigen::Vector3d t_;
  double d_[5];
};

using CostFn = ceres::AutoDiffCostFunction<ReprojectionCost, 2, 3>;

bool validViews(const std::vector<View>& views, std::string* why) {
  if (views.size() < 2) {
    *why = "need at least 2 views, got " + std::to_string(views.size());
    return false;
  }
  for (const auto& v : views)
    if (!v.camera || !v.pixel.allFinite() || !(v.sigma_px > 0.0) || !std::isfinite(v.sigma_px)) {
      *why = "a view has no camera, a non-finite pixel or a non-positive sigma";
      return false;
    }
  return true;
}

Triangulation solve(const std::vector<View>& views, const std::vector<int>& idx,
                    const TriangulationOptions& o) {
  Triangulation r;
  std::vector<View> sub;
  for (int i : idx) sub.push_back(views[i]);
  r.used = idx;
  Eigen::Vector3d X;
  if (!triangulateDlt(sub, &X)) {
    r.message = "degenerate geometry (rays nearly parallel or point behind a camera)";
    return r;
  }
  if (o.refine) {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (const auto& v : sub)
      problem.AddResidualBlock(new CostFn(new ReprojectionCost(*v.camera, v.pixel, v.sigma_px)),
                               nullptr, X.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = o.max_iterations;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable() || !X.allFinite()) {
      r.message = "refinement failed: " + summary.message;
      return r;
    }
  }
  double ss = 0.0, worst = 0.0;
  for (const auto& v : sub) {
    Eigen::Vector2d px;
    if (!v.camera->project(X, &px)) {
      r.message = "point behind camera " + v.camera->name();
      return r;
    }
    const double e = (px - v.pixel).norm();
    r.residual_px.push_back(e);
    ss += e * e;
    worst = std::max(worst, e);
  }
  r.position = X;
  r.rms_reprojection_px = std::sqrt(ss / sub.size());
  r.covariance = triangulationCovariance(sub, X);
  if (worst > o.max_reprojection_px) {
    r.message = "reprojection error " + std::to_string(worst) + " px exceeds the gate of " +
                std::to_string(o.max_reprojection_px) + " px";
    return r;
  }
  if (!r.covariance.allFinite()) {
    r.message = "covariance not finite (degenerate geometry)";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace

bool triangulateDlt(const std::vector<View>& views, Eigen::Vector3d* position) {
  if (views.size() < 2) return false;
  // Each view x ~ [R|t] X (x undistorted, normalised) gives x (P3 X) - P1 X = 0 and
  // y (P3 X) - P2 X = 0 (Hartley-Zisserman eq 12.2); the rows are normalised to unit length.
  Eigen::MatrixXd A(2 * views.size(), 4);
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Camera& cam = *views[i].camera;
    const Eigen::Vector2d xn = cam.undistort(views[i].pixel);
    const Eigen::Isometry3d T = cam.poseInTable().inverse();
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = T.linear();
    P.col(3) = T.translation();
    A.row(2 * i) = xn.x() * P.row(2) - P.row(0);
    A.row(2 * i + 1) = xn.y() * P.row(2) - P.row(1);
    A.row(2 * i).normalize();
    A.row(2 * i + 1).normalize();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d s = svd.singularValues().head<4>();
  if (!(s(2) > 1e-9 * s(0))) return false;
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h(3)) < 1e-12) return false;
  const Eigen::Vector3d X = h.head<3>() / h(3);
  for (const auto& v : views)
    if (!(v.camera->toCamera(X).z() > 0.0)) return false;
  *position = X;
  return X.allFinite();
}

Eigen::Matrix3d triangulationCovariance(const std::vector<View>& views,
                                        const Eigen::Vector3d& X) {
  // Gauss-Newton information J^T J of the whitened residuals (pixel noise sigma_px per axis).
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  for (const auto& v : views) {
    CostFn cost(new ReprojectionCost(*v.camera, v.pixel, v.sigma_px));
    double res[2], jac[6];
    const double* params[1] = {X.data()};
    double* jacs[1] = {jac};
    if (!cost.Evaluate(params, res, jacs)) continue;
    const Eigen::Map<const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jac);
    info += J.transpose() * J;
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(info);
  if (!lu.isInvertible()) return Eigen::Matrix3d::Constant(std::nan(""));
  return lu.inverse();
}

Triangulation triangulate(const std::vector<View>& views, const TriangulationOptions& o) {
  Triangulation r;
  if (!validViews(views, &r.message)) return r;
  std::vector<int> all(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) all[i] = static_cast<int>(i);
  r = solve(views, all, o);
  if (r.ok || !o.drop_worst || views.size() < 3 || r.residual_px.empty()) return r;
  // Gate failed with >= 3 views: one bad view (wrong blob) is the usual cause; leave out the
  // view with the largest residual and try again.
  const int worst = static_cast<int>(
      std::max_element(r.residual_px.begin(), r.residual_px.end()) - r.residual_px.begin());
  std::vector<int> rest;
  for (int i : all)
    if (i != worst) rest.push_back(i);
  Triangulation retry = solve(views, rest, o);
  if (retry.ok) return retry;
  return r;
}

}  // namespace vision
}  // namespace topspin
