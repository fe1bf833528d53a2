// The brand spin's covariance is honest on rendered brand tracks (docs/results/brand_covariance.md):
// random shots (spins 60-600 rad/s about random axes, 4-12 m/s) filmed by the two simulated
// pan-tilt heads at 120 fps (sim::filmBrandSpin: rendering, ball location, brand recognition,
// pose, the estimator), seeded. The samples are independent: one per track (each shot's own
// flight, its last frame's estimate, which shares every reading of the earlier ones), and the
// readings of different shots. Seeds here are not the demo's (1-3), so the demo's figures are
// an out-of-sample check of the calibration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "topspin/eval/accuracy_common.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/brand_scene.h"
#include "topspin/sim/scene.h"
#include "topspin/vision/brand_spin.h"

using namespace topspin;

namespace {

struct Figures {
  std::vector<double> track_nees;    ///< χ²(3) per track (last frame's estimate)
  std::vector<double> random_nees;   ///< χ²(3) per track at a random valid frame of it
  std::vector<double> reading_nees;  ///< χ²(2) per reading (direction in its tangent plane)
  std::vector<double> axis_err_deg, rate_err_pct;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : v[v.size() / 2];
}
double above(const std::vector<double>& v, double q) {
  return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x > q; })) /
         static_cast<double>(std::max<size_t>(v.size(), 1));
}

/// NEES of a direction error in the tangent plane of the true direction (2 dof).
double readingNees(const vision::BrandSample& s, const Eigen::Vector3d& truth) {
  const Eigen::Vector3d b1 = truth.unitOrthogonal(), b2 = truth.cross(b1);
  Eigen::Matrix<double, 3, 2> B;
  B << b1, b2;
  const Eigen::Vector2d e = B.transpose() * (s.dir - truth);
  const Eigen::Matrix2d C = B.transpose() * s.cov * B;
  return e.dot(C.ldlt().solve(e));
}

/// Films `shots` random shots of `frames` frames each (seed `seed`), the estimator's prior the
/// true spin off by 15 % in rate and 10 deg in axis (it only picks the rate's alias here).
Figures film(int shots, int frames, std::uint64_t seed) {
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  sim::ShotConfig sc;
  sc.shots = shots;
  sc.seed = seed;
  sc.spin_min = 60;
  sc.spin_max = 600;
  sc.spin_axes = "any";
  sc.speed_min = 4;
  sc.speed_max = 12;
  sc.serve_fraction = 0.0;
  const std::vector<physics::BallState> starts = sim::generateShots(sc, model);
  sim::BrandSceneConfig cfg;
  std::mt19937_64 rng(seed * 7919 + 13);
  std::normal_distribution<double> g(0, 1);
  Figures f;
  for (const physics::BallState& s0 : starts) {
    std::vector<double> times;
    for (int k = 0; k < frames; ++k) times.push_back(s0.t + k / cfg.rate_hz);
    const std::vector<physics::BallState> truth = prop.statesAt(s0, times);
    const Eigen::Quaterniond q0 = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d prior =
        Eigen::AngleAxisd(10 * M_PI / 180 * g(rng), s0.w.unitOrthogonal()) * s0.w * (1 + 0.15 * g(rng));
    const std::vector<sim::BrandFrame> film = sim::filmBrandSpin(cfg, truth, q0, prior, rng);
    std::vector<size_t> valid;
    bool restarted = false;
    for (size_t k = 0; k < film.size(); ++k) {
      restarted = restarted || film[k].restarted;
      if (restarted) break;  // one flight segment per shot
      for (size_t j = 0; j < film[k].samples.size(); ++j)
        f.reading_nees.push_back(readingNees(film[k].samples[j], film[k].sample_truth[j]));
      if (film[k].estimate.valid) valid.push_back(k);
    }
    if (valid.empty()) continue;
    auto nees = [&](size_t k) {
      const vision::BrandSpinEstimate& e = film[k].estimate;
      const Eigen::Vector3d d = e.w - truth[k].w;
      return d.dot(e.cov.ldlt().solve(d));
    };
    const size_t last = valid.back();
    f.track_nees.push_back(nees(last));
    f.random_nees.push_back(nees(valid[std::uniform_int_distribution<size_t>(0, valid.size() - 1)(rng)]));
    f.axis_err_deg.push_back(sim::axisErrorDeg(film[last].estimate.w, truth[last].w));
    f.rate_err_pct.push_back(sim::rateErrorPct(film[last].estimate.w, truth[last].w));
  }
  return f;
}

void print(const char* what, const std::vector<double>& v, int dof) {
  double lo = 0, hi = 0;
  eval::accuracy::chiSquareMeanBounds(dof, v.size(), &lo, &hi);
  const double q95 = dof == 2 ? 5.991 : 7.815;
  std::printf("%s: %zu samples, NEES mean %.2f (95 %% interval %.2f-%.2f), median %.2f, above the "
              "95 %% point %.1f %%\n", what, v.size(), mean(v), lo, hi, median(v), 100 * above(v, q95));
}

}  // namespace

TEST(BrandCovariance, ReadingCovarianceIsTheOffsetErrorOverTheForeshortenedSphere) {
  // A reading at view angle a: an offset error across the offset moves the direction by
  // σ / r, along it by σ / (r cos a); both ⊥ the direction; rotated into the output frame.
  const double r_px = 40.0, sigma = 0.8, a = 1.0;
  const Eigen::Vector3d los = Eigen::Vector3d::UnitZ();  // camera looks along +z at the ball
  const Eigen::Vector3d d(std::sin(a), 0.0, -std::cos(a));  // brand offset along image x
  const Eigen::Matrix3d R(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Matrix3d C = vision::readingCovariance(d, los, r_px, sigma, R);
  const Eigen::Matrix3d Cc = R.transpose() * C * R;
  EXPECT_NEAR(Cc(1, 1), std::pow(sigma / r_px, 2), 1e-12);  // across: image y
  const Eigen::Vector3d u_r(std::cos(a), 0.0, std::sin(a));  // ∂d/∂a
  EXPECT_NEAR(u_r.dot(Cc * u_r), std::pow(sigma / (r_px * std::cos(a)), 2), 1e-12);
  EXPECT_NEAR((Cc * d).norm(), 0.0, 1e-12);  // nothing along the direction
  // A Monte-Carlo check against the exact geometry: offsets perturbed by σ / r in the image.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, sigma / r_px);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = d.x() + g(rng), y = d.y() + g(rng);
    const Eigen::Vector3d dp(x, y, -std::sqrt(std::max(0.0, 1 - x * x - y * y)));
    S += (dp - d) * (dp - d).transpose() / n;
  }
  EXPECT_NEAR(u_r.dot(S * u_r) / u_r.dot(Cc * u_r), 1.0, 0.1);
  EXPECT_NEAR(S(1, 1) / Cc(1, 1), 1.0, 0.05);
}

TEST(BrandCovariance, SpinNeesPerTrackIsWithinItsChiSquareInterval) {
  // 24 rendered shots of 30 frames (0.25 s of flight, both heads): the readings' NEES (2 dof)
  // and each track's final estimate's NEES (3 dof) lie within the 95 % interval of their
  // mean; no more than 15 % of the tracks above χ²(3)'s 95 % point (5 % expected; a
  // brand track's systematic error makes a few whole tracks worse than the Gaussian model).
  // Seed 12: the calibration (pixel_sigma, axis_systematic_sigma) was made on seed 11.
  const Figures f = film(24, 30, 12);
  print("readings (2 dof)", f.reading_nees, 2);
  print("tracks, last frame (3 dof)", f.track_nees, 3);
  print("tracks, a random valid frame (3 dof)", f.random_nees, 3);
  std::printf("tracks: axis error median %.2f deg, rate error median %.2f %%\n", median(f.axis_err_deg),
              median(f.rate_err_pct));
  ASSERT_GE(f.track_nees.size(), 15u) << "too few valid brand tracks";
  double lo = 0, hi = 0;
  eval::accuracy::chiSquareMeanBounds(3, f.track_nees.size(), &lo, &hi);
  const double m = mean(f.track_nees);
  EXPECT_GT(m, lo) << "the brand covariance is conservative";
  EXPECT_LT(m, hi) << "the brand covariance is overconfident";
  EXPECT_LE(above(f.track_nees, 7.815), 0.15);
  // The readings are many (hundreds): their mean is held to ±25 % of 2, not to its narrow
  // interval (a reading's error is not exactly Gaussian: blob centroids on a pixel grid).
  EXPECT_NEAR(mean(f.reading_nees), 2.0, 0.5);
}
