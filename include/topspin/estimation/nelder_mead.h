/// @file The downhill simplex method (Nelder and Mead 1965), as 002 uses for its phase 2: a
/// small, dependency-free minimiser of a function of a few variables.
#pragma once

#include <functional>

#include <Eigen/Core>

namespace topspin {
namespace estimation {

struct NelderMeadOptions {
  int max_iterations = 200;   ///< simplex moves
  double f_tolerance = 1e-12; ///< stop when max f - min f over the simplex is below this
  double x_tolerance = 1e-9;  ///< stop when the simplex is smaller than this (∞-norm)
};

struct NelderMeadResult {
  Eigen::VectorXd x;
  double f = 0.0;
  int iterations = 0;
  int evaluations = 0;
};

/// Minimises f from x0 with an initial simplex x0 + step_i e_i (standard coefficients:
/// reflection 1, expansion 2, contraction 1/2, shrink 1/2).
NelderMeadResult nelderMead(const std::function<double(const Eigen::VectorXd&)>& f,
                            const Eigen::VectorXd& x0, const Eigen::VectorXd& step,
                            const NelderMeadOptions& options = {});

}  // namespace estimation
}  // namespace topspin
