/// @file Statistics of the audit: the noise level of measured positions, the paired
/// significance test, residual whiteness, and the measured bounce of a trajectory.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "topspin/io/trajectory_csv.h"

namespace topspin {
namespace audit {

/// Position noise σ per axis [m], estimated from the data alone: 1.4826 MAD of the third
/// differences of evenly spaced samples divided by √20 (a smooth flight has negligible third
/// differences at camera rates; bounces are outliers the median ignores).
double estimateNoise(const std::vector<io::Trajectory>& trajectories);

/// Largest number of non-zero differences for which wilcoxonGreater uses the exact
/// distribution; above it, the normal approximation.
constexpr std::size_t kWilcoxonExactMax = 200;

/// One-sided Wilcoxon signed-rank test of "the median of d is > 0": zeros dropped, ties
/// given mid-ranks; the exact permutation distribution of W+ given the ranks for up to
/// kWilcoxonExactMax values, the normal approximation (tie and continuity corrections)
/// above. Returns the p-value; 1 for fewer than 5 non-zero values.
double wilcoxonGreater(const std::vector<double>& d);

/// Pooled lag-1 autocorrelation of residual series (each series its own mean removed).
double lag1Autocorrelation(const std::vector<std::vector<double>>& series);

/// Index of the sample nearest the first bounce (a local minimum of z with a clear fall before
/// and rise after, by more than 4σ over 3 samples), or -1.
int detectBounce(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                 double sigma);

/// The measured bounce point: intersection in time of straight-line fits of z to the samples
/// before and after index `k` (4 each); returns false when there are too few samples.
bool measuredBouncePoint(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                         int k, double* t_bounce, Eigen::Vector3d* point);

}  // namespace audit
}  // namespace topspin
