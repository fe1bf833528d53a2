// Random directions for the brand-spin tests (test_brand_spin, test_brand_stagger,
// test_spin_covariance): a uniform unit vector and a brand reading with tangent noise.
#pragma once

#include <cmath>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace topspin {
namespace test {

/// A unit vector uniform on the sphere.
inline Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

/// `d` with noise of σ `sigma` [rad] along each of two tangent directions.
inline Eigen::Vector3d jitterRad(const Eigen::Vector3d& d, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, sigma);
  const Eigen::Vector3d a = d.unitOrthogonal(), b = d.cross(a);
  return (d + g(rng) * a + g(rng) * b).normalized();
}

/// The same with σ in degrees.
inline Eigen::Vector3d jitter(const Eigen::Vector3d& d, double sigma_deg, std::mt19937_64& rng) {
  return jitterRad(d, sigma_deg * M_PI / 180, rng);
}

}  // namespace test
}  // namespace topspin
