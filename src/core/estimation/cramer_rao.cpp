#include "topspin/estimation/cramer_rao.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "topspin/estimation/window_flow.h"

namespace topspin {
namespace estimation {

WindowInformation windowInformation(const physics::Model& model, const std::vector<double>& times,
                                    const State9& x0, double sigma, double max_step) {
  WindowInformation out;
  if (times.empty() || !(sigma > 0.0)) return out;
  WindowFlow flow(model, max_step);
  flow.ensure(model, times, x0, true);
  for (size_t i = 0; i < flow.size(); ++i)
    out.fisher += flow.jacobian(i).transpose() * flow.jacobian(i);
  out.fisher /= sigma * sigma;
  out.phi_last = flow.lastPhi();
  out.x_last = flow.lastState();
  out.t_last = times.back();
  out.bounces = flow.bounces();
  return out;
}

Matrix9 stateBound(const WindowInformation& info, bool spin_known,
                   const Eigen::Matrix3d& spin_prior_information) {
  Matrix9 P0 = Matrix9::Zero();
  if (spin_known) {
    using Matrix6 = Eigen::Matrix<double, 6, 6>;
    P0.topLeftCorner<6, 6>() =
        info.fisher.topLeftCorner<6, 6>().ldlt().solve(Matrix6::Identity());
  } else {
    Matrix9 I = info.fisher;
    I.bottomRightCorner<3, 3>() += spin_prior_information;
    P0 = I.ldlt().solve(Matrix9::Identity());
  }
  return info.phi_last * P0 * info.phi_last.transpose();  // Φ P₀ Φᵀ
}

Prediction predictionBound(const physics::Model& model, const WindowInformation& info,
                           const Matrix9& bound, const PredictionRequest& request) {
  PredictionRequest r = request;
  r.with_covariance = true;
  return predict(model, fromState9(info.x_last, info.t_last), bound, r);
}

double meanAbsoluteFloor(double variance) {
  return std::sqrt(2.0 * std::max(0.0, variance) / M_PI);
}

}  // namespace estimation
}  // namespace topspin
