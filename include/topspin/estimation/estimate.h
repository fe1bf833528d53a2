/// @file What every trajectory estimator takes (observed positions) and gives (a state with
/// spin and its covariance at a reference time).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/estimation/ekf.h"
#include "topspin/physics/types.h"

namespace topspin {
namespace estimation {

/// Observed ball positions in the `table` frame, strictly increasing in time.
struct Observations {
  std::vector<double> t;           ///< [s]
  std::vector<Eigen::Vector3d> p;  ///< [m]
  size_t size() const { return t.size(); }
  /// The first n samples.
  Observations head(size_t n) const;
  /// "" when usable (finite, strictly increasing, sizes agree), else the reason.
  std::string validate() const;
};

/// Result of a trajectory estimator.
struct TrajectoryEstimate {
  bool ok = false;
  std::string message;         ///< why not ok
  physics::BallState state;    ///< estimated state (p, v, ω) at the last observed time
  StateCovariance cov = StateCovariance::Zero();  ///< its covariance, when the method gives one
  bool has_cov = false;
  int iterations = 0;          ///< solver iterations (0 for closed-form methods)
  double rms = 0.0;            ///< RMS position residual over the observations [m]
};

}  // namespace estimation
}  // namespace topspin
