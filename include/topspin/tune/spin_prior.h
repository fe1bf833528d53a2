/// @file The distribution of spins seen in recorded flights (issue 8), learnt by `topspin tune`
/// from the training flights' latent spins and stored as the optional `spin_prior` block of
/// the model YAML; `topspin predict --spin-prior` gives it to our estimator as a Gaussian prior
/// term on ω in place of the default weak one.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace topspin {
namespace tune {

/// Gaussian over ω (table frame).
struct SpinPrior {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();           ///< [rad/s]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< [(rad/s)^2]
  int flights = 0;  ///< spins it was learnt from [-]
};

/// Sample mean and covariance of `spins`, each eigenvalue of the covariance raised to at
/// least floor_sigma² (a few flights cannot claim a component is known exactly). Throws
/// std::invalid_argument for fewer than 3 spins or a non-finite one.
SpinPrior learnSpinPrior(const std::vector<Eigen::Vector3d>& spins, double floor_sigma = 5.0);

/// The `spin_prior:` YAML block (top level, to append to a model YAML).
std::string spinPriorYaml(const SpinPrior& prior);

/// Reads the optional `spin_prior` block of a model YAML text: false when absent; throws
/// std::runtime_error naming `source` for a malformed block (wrong sizes, non-finite, a
/// covariance that is not symmetric positive definite).
bool readSpinPrior(const std::string& yaml_text, const std::string& source, SpinPrior* prior);

}  // namespace tune
}  // namespace topspin
