// Spin from the trajectory never worse than none (issue 14 part 4): short noisy windows of
// no-spin balls flown in a world whose drag differs from the model's (seeded random factor),
// where the free spin fit trades drag for spin and predicts the bounce worse than no spin;
// the evidence rules (spin_evidence.h: soft, the model average with the Laplace evidence
// weights; hard, the chi-square test) lean to the prior mean there and are not worse, while for
// spinning balls they keep the spin and stay far better than none; and the soft rule's spin
// NEES on simulated windows lies within its chi-square bounds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "topspin/estimation/spin_evidence.h"
#include "topspin/estimation/trajectory_fit.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"

using namespace topspin;

namespace {

struct Errors {
  double none = 0.0, free_fit = 0.0, evidence = 0.0;  ///< mean bounce-point error [m]
  double spin_free = 0.0, spin_evidence = 0.0;         ///< mean spin error |ω̂ - ω| [rad/s]
  int kept = 0, balls = 0;
  double nees = 0.0;  ///< mean NEES of the rule's spin against the truth (3 dof) [-]
  double nees_y = 0.0;  ///< the same of ω_y alone (1 dof) [-]
};

estimation::SpinEvidenceConfig rule(estimation::SpinRule r) {
  estimation::SpinEvidenceConfig c;
  c.rule = r;
  return c;
}

/// Where the model puts the first bounce from the estimated state (NaN when none).
Eigen::Vector2d bounceFrom(const physics::Propagator& prop, const physics::BallState& s) {
  physics::FlyOptions fo;
  fo.dt = 0.005;
  fo.record = false;
  fo.hit_plane.enabled = false;
  const physics::FlightResult r = prop.fly(s, fo);
  const physics::Event* b = r.firstBounce();
  if (!b) return Eigen::Vector2d::Constant(std::nan(""));
  return b->before.p.head<2>();
}

/// n balls toward -x from the far half over the net, spin magnitude in [w_lo, w_hi] about ±y (topspin or
/// backspin, or none when w_hi = 0), flown in `world`, measured at 120 Hz with σ noise for
/// `frames` frames, estimated with `model`.
void print(estimation::SpinRule r, double drag_factor, const Errors& e) {
  std::printf("%s, drag x%.3f: bounce error none %.1f mm, free spin %.1f mm, rule %.1f mm "
              "(spin kept %d/%d); spin error free %.1f, rule %.1f rad/s\n",
              estimation::toString(r), drag_factor, 1e3 * e.none, 1e3 * e.free_fit,
              1e3 * e.evidence, e.kept, e.balls, e.spin_free, e.spin_evidence);
}

Errors run(const physics::Model& model, const physics::Model& world, int n, double w_lo,
           double w_hi, int frames, double sigma, unsigned seed,
           const estimation::SpinEvidenceConfig& evc,
           const Eigen::Matrix3d* population = nullptr) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, sigma);
  const physics::Propagator truth(world), pred(model);
  estimation::TrajectoryFitConfig cfg;
  cfg.noise_sigma = sigma;
  if (population) {  // the world's spin population as the fit's prior
    cfg.spin_prior_full = true;
    cfg.spin_prior_covariance = *population;
  }
  estimation::TrajectoryFitConfig none = cfg;
  none.estimate_spin = false;
  Errors e;
  for (int i = 0; i < n; ++i) {
    physics::BallState s;
    s.p = Eigen::Vector3d(1.2, 0.3 * u(rng), 0.30 + 0.03 * u(rng));
    s.v = Eigen::Vector3d(-4.5 + 0.4 * u(rng), 0.3 * u(rng), 1.4 + 0.2 * u(rng));
    const double mag = w_lo + (w_hi - w_lo) * 0.5 * (1.0 + u(rng));
    s.w = Eigen::Vector3d(0.0, (u(rng) > 0 ? -1.0 : 1.0) * mag, 0.0);
    std::vector<double> t;
    for (int k = 0; k < frames; ++k) t.push_back(k / 120.0);
    const auto st = truth.statesAt(s, t, 0.002);
    estimation::Observations obs;
    for (int k = 0; k < frames; ++k) {
      obs.t.push_back(t[k]);
      obs.p.push_back(st[k].p + Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    const Eigen::Vector2d real = bounceFrom(truth, s);
    const auto a = estimation::fitTrajectory(obs, model, none);
    const auto b = estimation::fitTrajectory(obs, model, cfg);
    estimation::SpinEvidence ev;
    const auto c = estimation::fitTrajectoryWithSpinEvidence(obs, model, cfg, evc, &ev);
    if (!(a.ok && b.ok && c.ok) || !real.allFinite()) continue;  // counted by the callers
    EXPECT_TRUE(ev.tested) << "ball " << i;
    const Eigen::Vector2d pa = bounceFrom(pred, a.state), pb = bounceFrom(pred, b.state),
                          pc = bounceFrom(pred, c.state);
    if (!(pa.allFinite() && pb.allFinite() && pc.allFinite())) continue;
    e.none += (pa - real).norm();
    e.free_fit += (pb - real).norm();
    e.evidence += (pc - real).norm();
    e.spin_free += (b.state.w - s.w).norm();
    e.spin_evidence += (c.state.w - s.w).norm();
    e.kept += ev.spin_kept ? 1 : 0;
    // The estimate's covariance stays a covariance: finite, the spin block positive.
    EXPECT_TRUE(c.cov.allFinite());
    if (c.has_cov) {
      const Eigen::Matrix3d P = c.cov.bottomRightCorner<3, 3>();
      EXPECT_GT(P.trace(), 0.0);
      const Eigen::Vector3d d = c.state.w - s.w;
      e.nees += d.dot(P.ldlt().solve(d));
      e.nees_y += d.y() * d.y() / P(1, 1);
    }
    ++e.balls;
  }
  if (e.balls > 0) {
    e.none /= e.balls;
    e.free_fit /= e.balls;
    e.evidence /= e.balls;
    e.spin_free /= e.balls;
    e.spin_evidence /= e.balls;
    e.nees /= e.balls;
    e.nees_y /= e.balls;
  }
  return e;
}

/// The model's drag scaled by f (either aero kind).
physics::Model withDrag(physics::Model m, double f) {
  m.flight.k_d *= f;
  m.flight.a_D *= f;
  m.flight.b_D *= f;
  return m;
}

}  // namespace

TEST(SpinEvidence, NoSpinBallsWithWrongDragAreNotMadeWorseBySpin) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937 rng(14004);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // The world's drag 10-20 % off the model's, either way.
  const double f = (u(rng) < 0.5 ? 1.0 : -1.0) * (0.10 + 0.10 * u(rng));
  const physics::Model world = withDrag(model, 1.0 + f);
  RecordProperty("drag_factor", std::to_string(1.0 + f));
  for (const auto r : {estimation::SpinRule::kSoft, estimation::SpinRule::kHard}) {
    SCOPED_TRACE(estimation::toString(r));
    const Errors e = run(model, world, 16, 0.0, 0.0, 15, 0.005, 14005, rule(r));
    ASSERT_GE(e.balls, 14);
    print(r, 1.0 + f, e);
    // The free fit reports a spin these balls do not have (it trades drag for spin); the rule
    // keeps it on few balls and reports at most a third of that spurious spin ...
    EXPECT_GT(e.spin_free, 10.0);
    EXPECT_LT(e.spin_evidence, e.spin_free / 3.0);
    EXPECT_LE(e.kept, 3);
    // ... the free spin predicts the bounce worse than no spin here (the failure mode) ...
    EXPECT_GT(e.free_fit, e.none * 1.1);
    // ... and the rule's bounce point is not worse than no spin's (within 2 % or 1 mm).
    EXPECT_LE(e.evidence, std::max(e.none * 1.02, e.none + 0.001));
  }
}

TEST(SpinEvidence, SpinningBallsKeepTheirSpin) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937 rng(14006);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double f = (u(rng) < 0.5 ? 1.0 : -1.0) * (0.05 + 0.05 * u(rng));
  const physics::Model world = withDrag(model, 1.0 + f);
  for (const auto r : {estimation::SpinRule::kSoft, estimation::SpinRule::kHard}) {
    SCOPED_TRACE(estimation::toString(r));
    const Errors e = run(model, world, 12, 200.0, 450.0, 25, 0.003, 14007, rule(r));
    ASSERT_GE(e.balls, 10);
    print(r, 1.0 + f, e);
    EXPECT_LT(e.evidence, 0.5 * e.none);
    EXPECT_GE(3 * e.kept, 2 * e.balls);  // at least two thirds keep their spin
  }
}

TEST(SpinEvidence, SpinNeesWithinChiSquareBounds) {
  // The model is the world; spin about ±y (⊥ the flight) of a random size, 25 frames at
  // 120 Hz, with this world's spin population as the prior (ω_y of variance w_hi²/3; about x
  // and z none: σ 1 rad/s): each rule's ω_y estimate and variance are consistent, the mean
  // NEES of ω_y within the two-sided 95 % bounds of the mean of N χ²(1). (Two of the three
  // components are exactly zero in this world, and so is a fallback's estimate of them: the
  // 3-component NEES is χ²(1)-like, random axes are SpinNeesOnRandomAxesIsWithinItsInterval.)
  const physics::Model model = physics::preset("topspin");
  std::mt19937 rng(14008);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double w_hi = 100.0 + 150.0 * u(rng);
  for (const auto r : {estimation::SpinRule::kHard, estimation::SpinRule::kSoft}) {
    SCOPED_TRACE(estimation::toString(r));
    const Eigen::Matrix3d population = Eigen::Vector3d(1.0, w_hi * w_hi / 3.0, 1.0).asDiagonal();
    const Errors e = run(model, model, 24, 0.0, w_hi, 25, 0.003, 14009, rule(r), &population);
    ASSERT_GE(e.balls, 20);
    const double k = 1.0 * e.balls, a = 2.0 / (9.0 * k);  // Wilson-Hilferty
    const double lo = std::pow(1.0 - a - 1.96 * std::sqrt(a), 3) * k / e.balls;
    const double hi = std::pow(1.0 - a + 1.96 * std::sqrt(a), 3) * k / e.balls;
    std::printf("%s, spin 0-%.0f rad/s: mean NEES of omega_y %.2f over %d balls (bounds %.2f - "
                "%.2f; 3 components %.2f), spin kept %d\n", estimation::toString(r), w_hi,
                e.nees_y, e.balls, lo, hi, e.nees, e.kept);
    EXPECT_GT(e.nees_y, lo);
    EXPECT_LT(e.nees_y, hi);
  }
}

/// Spin NEES of the default estimator on n balls spinning about uniformly random axes, spin
/// magnitude uniform in [0, 300] rad/s (E|ω|²/3 = 100² per component: the default prior's σ,
/// so its population is this world's), 10-30 frames at 120 Hz, σ 3 mm. `population`: the
/// covariance reported against the population (default) or the Bayesian K alone.
struct RandomAxisNees {
  std::vector<double> q;  ///< per ball, 3 components
  int kept = 0;
};

RandomAxisNees randomAxisNees(int n, unsigned seed, bool population) {
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator truth(model);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), mag(0.0, 300.0);
  std::uniform_int_distribution<int> frames(10, 30);
  std::normal_distribution<double> axis(0.0, 1.0), g(0.0, 0.003);
  estimation::TrajectoryFitConfig cfg;
  cfg.noise_sigma = 0.003;
  cfg.population_covariance = population;
  RandomAxisNees r;
  for (int i = 0; i < n; ++i) {
    physics::BallState s;
    s.p = Eigen::Vector3d(1.2, 0.3 * u(rng), 0.30 + 0.03 * u(rng));
    s.v = Eigen::Vector3d(-4.5 + 0.4 * u(rng), 0.3 * u(rng), 1.4 + 0.2 * u(rng));
    const Eigen::Vector3d a(axis(rng), axis(rng), axis(rng));
    s.w = mag(rng) * a.normalized();
    const int m = frames(rng);
    std::vector<double> t;
    for (int k = 0; k < m; ++k) t.push_back(k / 120.0);
    const auto st = truth.statesAt(s, t, 0.002);
    estimation::Observations obs;
    for (int k = 0; k < m; ++k) {
      obs.t.push_back(t[k]);
      obs.p.push_back(st[k].p + Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    estimation::SpinEvidence ev;
    const auto c = estimation::fitTrajectoryWithSpinEvidence(obs, model, cfg, {}, &ev);
    EXPECT_TRUE(c.ok && c.has_cov) << "ball " << i << ": " << c.message;
    if (!(c.ok && c.has_cov)) continue;
    const Eigen::Matrix3d P = c.cov.bottomRightCorner<3, 3>();
    const Eigen::Vector3d d = c.state.w - s.w;  // no spin decay in the preset's flight
    const double q = d.dot(P.ldlt().solve(d));
    EXPECT_TRUE(std::isfinite(q)) << "ball " << i;
    r.q.push_back(q);
    r.kept += ev.spin_kept ? 1 : 0;
  }
  return r;
}

TEST(SpinEvidence, SpinNeesOnRandomAxesIsWithinItsInterval) {
  // Issue 14 part 4: the default estimator (hard rule, default prior) on balls spinning about
  // random axes: the spin along the flight is held by the prior's σ∥ = 30 rad/s while the
  // population's is 100 rad/s; the reported covariance (the MAP's error covariance over the
  // population, a fallback to zero with the free spin's distance) keeps the mean NEES inside
  // the 95 % interval of the mean of N χ²(3), and at most 5 % + 2 balls above χ²(3, 0.95).
  // The Bayesian covariance under the fit's prior alone is overconfident on the same balls.
  // Seed 14021: not one the estimator or the bench was looked at with.
  const int n = 40;
  const RandomAxisNees honest = randomAxisNees(n, 14021, true);
  const RandomAxisNees bayes = randomAxisNees(n, 14021, false);
  ASSERT_GE(honest.q.size(), 38u);
  const double k = 3.0 * honest.q.size(), a = 2.0 / (9.0 * k);  // Wilson-Hilferty
  const double lo = std::pow(1.0 - a - 1.96 * std::sqrt(a), 3) * k / honest.q.size();
  const double hi = std::pow(1.0 - a + 1.96 * std::sqrt(a), 3) * k / honest.q.size();
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / v.size();
  };
  const int above = static_cast<int>(
      std::count_if(honest.q.begin(), honest.q.end(), [](double q) { return q > 7.815; }));
  std::printf("random axes, 0-300 rad/s, 10-30 frames: mean NEES %.2f over %zu balls (bounds "
              "%.2f - %.2f), %d above chi2(3, 0.95), spin kept %d; the Bayesian K alone: mean "
              "%.2f\n", mean(honest.q), honest.q.size(), lo, hi, above, honest.kept,
              mean(bayes.q));
  EXPECT_GT(mean(honest.q), lo);
  EXPECT_LT(mean(honest.q), hi);
  EXPECT_LE(above, static_cast<int>(0.05 * honest.q.size()) + 2);
  EXPECT_GT(mean(bayes.q), hi);  // the test sees the difference
}

TEST(SpinEvidence, LearntPriorFallsBackToNoSpin) {
  // A learnt prior whose mean is the spin of no ball (a population mixing classes: a random
  // backspin of 10-30 rad/s, σ as learnt from the launcher recording): on no-spin balls in a
  // world with the model's drag 10-20 % off, the hard rule's M₀ is zero spin, so where it
  // falls back the estimate is exactly the no-spin fit and never worse than it.
  const physics::Model model = physics::preset("topspin");
  std::mt19937 rng(14011);
  std::uniform_real_distribution<double> u(0.0, 1.0), s(-1.0, 1.0);
  const double f = (u(rng) < 0.5 ? 1.0 : -1.0) * (0.10 + 0.10 * u(rng));
  const physics::Model world = withDrag(model, 1.0 + f);
  const physics::Propagator truth(world), pred(model);
  std::normal_distribution<double> g(0.0, 0.003);
  estimation::TrajectoryFitConfig cfg;
  cfg.noise_sigma = 0.003;
  cfg.spin_prior = Eigen::Vector3d(0.0, 10.0 + 20.0 * u(rng), 0.0);  // +y: backspin for -x
  cfg.spin_prior_full = true;
  cfg.spin_prior_covariance = Eigen::Vector3d(15.5, 177.7, 39.1).cwiseAbs2().asDiagonal();
  estimation::TrajectoryFitConfig none = cfg;
  none.estimate_spin = false;
  none.spin_prior.setZero();
  int fell_back = 0, balls = 0;
  double err_none = 0.0, err_rule = 0.0;
  for (int i = 0; i < 12; ++i) {
    physics::BallState b;
    b.p = Eigen::Vector3d(1.2, 0.3 * s(rng), 0.30 + 0.03 * s(rng));
    b.v = Eigen::Vector3d(-4.5 + 0.4 * s(rng), 0.3 * s(rng), 1.4 + 0.2 * s(rng));
    std::vector<double> t;
    for (int k = 0; k < 12; ++k) t.push_back(k / 120.0);
    const auto st = truth.statesAt(b, t, 0.002);
    estimation::Observations obs;
    for (int k = 0; k < 12; ++k) {
      obs.t.push_back(t[k]);
      obs.p.push_back(st[k].p + Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    const auto a = estimation::fitTrajectory(obs, model, none);
    estimation::SpinEvidence ev;
    const auto c = estimation::fitTrajectoryWithSpinEvidence(
        obs, model, cfg, rule(estimation::SpinRule::kHard), &ev);
    const Eigen::Vector2d real = bounceFrom(truth, b);
    ASSERT_TRUE(a.ok && c.ok && real.allFinite());
    ++balls;
    if (!ev.spin_kept) {
      ++fell_back;
      EXPECT_EQ(c.state.w, Eigen::Vector3d::Zero());
      EXPECT_NEAR((c.state.p - a.state.p).norm(), 0.0, 1e-9);
      EXPECT_NEAR((c.state.v - a.state.v).norm(), 0.0, 1e-9);
    }
    err_none += (bounceFrom(pred, a.state) - real).norm();
    err_rule += (bounceFrom(pred, c.state) - real).norm();
  }
  std::printf("drag x%.3f, prior mean %.1f rad/s: fell back %d/%d, bounce error none %.1f mm, "
              "rule %.1f mm\n", 1.0 + f, cfg.spin_prior.y(), fell_back, balls,
              1e3 * err_none / balls, 1e3 * err_rule / balls);
  EXPECT_GE(fell_back, balls - 2);
  EXPECT_LE(err_rule, std::max(err_none * 1.02, err_none + 0.001 * balls));
}

TEST(SpinEvidence, SoftWeightsFollowTheEvidence) {
  // Hand-made fits of a 20-sample window with a spin posterior: the weight of the free fit
  // grows with Λ, and the estimate carries the moments of the two-model mixture.
  estimation::TrajectoryEstimate free_fit, fixed_fit;
  free_fit.ok = fixed_fit.ok = true;
  free_fit.has_cov = fixed_fit.has_cov = true;
  free_fit.state.p = Eigen::Vector3d(0.1, 0.0, 0.3);
  fixed_fit.state.p = Eigen::Vector3d(0.1, 0.0, 0.3);
  free_fit.state.v = Eigen::Vector3d(-4.0, 0.0, 1.0);
  fixed_fit.state.v = Eigen::Vector3d(-4.1, 0.0, 1.0);
  free_fit.state.w = Eigen::Vector3d(0, -150, 0);
  fixed_fit.state.w = Eigen::Vector3d::Zero();
  free_fit.cov = estimation::StateCovariance::Identity() * 4.0;
  fixed_fit.cov = estimation::StateCovariance::Identity();
  estimation::SpinPosterior post;
  post.valid = true;
  post.spin = free_fit.state.w;
  post.covariance = Eigen::Matrix3d::Identity() * 400.0;  // σ 20 rad/s
  post.prior_information = Eigen::Matrix3d::Identity() / (100.0 * 100.0);
  post.noise_sigma = 0.003;
  free_fit.rms = 0.003;
  estimation::SpinEvidenceConfig soft = rule(estimation::SpinRule::kSoftLaplace);
  estimation::SpinEvidenceConfig soft_half = soft;  // the covariance with prior odds 1
  soft_half.null_fraction = 0.5;
  std::mt19937 rng(14010);
  std::uniform_real_distribution<double> u(1.0, 1.5);
  double last_weight = -1.0;
  for (double ratio = 1.0; ratio < 2.0; ratio += 0.1 * u(rng)) {
    fixed_fit.rms = 0.003 * ratio;
    estimation::SpinEvidence ev;
    const auto c = estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, soft, &ev, &post);
    ASSERT_TRUE(ev.tested);
    const double w1 = ev.weight_free;
    ASSERT_GE(w1, 0.0);
    ASSERT_LE(w1, 1.0);
    EXPECT_GE(w1, last_weight);
    last_weight = w1;
    EXPECT_NEAR(w1, 1.0 / (1.0 + std::exp(-ev.log_bayes_factor)), 1e-12);
    // The mixture mean; its error covariance under a population of spinning balls
    // (null_fraction 0): the free fit's posterior about the average, P₁ + (x₁ - x̂)(x₁ - x̂)ᵀ.
    EXPECT_NEAR(c.state.w.y(), -150.0 * w1, 1e-9);
    EXPECT_NEAR(c.state.v.x(), -4.0 * w1 - 4.1 * (1.0 - w1), 1e-12);
    EXPECT_NEAR(c.cov(7, 7), 4.0 + std::pow((1.0 - w1) * 150.0, 2), 1e-6);
    EXPECT_NEAR(c.cov(3, 3), 4.0 + std::pow((1.0 - w1) * 0.1, 2), 1e-9);
    EXPECT_NEAR(c.cov(0, 0), 4.0, 1e-12);
    // With half the population spinless, the two-model mixture's moments (spin block: M₀
    // carries the free posterior's); the estimate is the same.
    estimation::SpinEvidence ev_half;
    const auto h =
        estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, soft_half, &ev_half, &post);
    EXPECT_EQ(h.state.w, c.state.w);
    EXPECT_NEAR(h.cov(7, 7), 4.0 + w1 * (1.0 - w1) * 150.0 * 150.0, 1e-6);
    EXPECT_NEAR(h.cov(0, 0), 4.0 * w1 + 1.0 * (1.0 - w1), 1e-12);
  }
  EXPECT_GT(last_weight, 0.99) << "a large Λ must give the free fit";
  // Little evidence: the weight on the prior mean.
  fixed_fit.rms = 0.003;
  estimation::SpinEvidence ev;
  estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, soft, &ev, &post);
  EXPECT_LT(ev.weight_free, 0.05);
  // The Laplace evidence: ½ Λ - ½ d² - ½ ln det(I + Σ₀ I_d) with the information rescaled to σ̂.
  fixed_fit.rms = 0.0036;
  estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, soft, &ev, &post);
  const double s2 = std::pow(0.003 / ev.noise, 2), info = (1.0 / 400.0 - 1e-4) * s2;
  EXPECT_NEAR(ev.log_bayes_factor,
              0.5 * ev.statistic - 0.5 * 2.25 - 1.5 * std::log(1.0 + 1e4 * info), 1e-6);
  // Without a posterior, and in the default soft rule, the BIC penalty: ln B = ½ Λ - ln(3n).
  estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, soft, &ev, nullptr);
  EXPECT_NEAR(ev.log_bayes_factor, 0.5 * ev.statistic - std::log(60.0), 1e-9);
  const double lb_laplace = ev.log_bayes_factor;
  estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, rule(estimation::SpinRule::kSoft),
                                 &ev, &post);
  EXPECT_DOUBLE_EQ(ev.log_bayes_factor, lb_laplace);
}

TEST(SpinEvidence, ChoiceFollowsTheStatistic) {
  // Two hand-made fits of a 20-sample window: the fixed fit's residuals barely larger (no
  // evidence) or much larger (evidence) than the free fit's.
  estimation::TrajectoryEstimate free_fit, fixed_fit;
  free_fit.ok = fixed_fit.ok = true;
  free_fit.has_cov = fixed_fit.has_cov = true;
  free_fit.state.w = Eigen::Vector3d(0, -150, 0);
  fixed_fit.state.w = Eigen::Vector3d::Zero();
  free_fit.cov = estimation::StateCovariance::Identity() * 4.0;
  fixed_fit.cov = estimation::StateCovariance::Identity();
  free_fit.rms = 0.003;
  estimation::SpinEvidence ev;
  fixed_fit.rms = 0.00303;
  estimation::SpinEvidenceConfig hard = rule(estimation::SpinRule::kHard);
  hard.mixture_covariance = false;
  auto c = estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, hard, &ev);
  EXPECT_TRUE(ev.tested);
  EXPECT_FALSE(ev.spin_kept);
  EXPECT_LT(ev.statistic, 9.21);
  EXPECT_EQ(c.state.w, fixed_fit.state.w);
  EXPECT_DOUBLE_EQ(c.cov(8, 8), 4.0);  // the free fit's spin covariance
  EXPECT_DOUBLE_EQ(c.cov(0, 0), 1.0);  // the fixed fit's position covariance
  fixed_fit.rms = 0.006;
  c = estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, hard, &ev);
  EXPECT_TRUE(ev.spin_kept);
  EXPECT_GT(ev.statistic, 9.21);
  EXPECT_EQ(c.state.w, free_fit.state.w);
  // With the mixture covariance: the chosen fit's error covariance under the population.
  // Half of it spinless: the BIC weights of prior odds 1.
  hard.mixture_covariance = true;
  hard.null_fraction = 0.5;
  fixed_fit.rms = 0.0033;  // Λ ≈ 10.8: kept, the fixed model keeps some weight
  c = estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, hard, &ev);
  ASSERT_TRUE(ev.spin_kept);
  const double w0 = 1.0 - ev.weight_free;
  EXPECT_GT(w0, 0.05);
  EXPECT_EQ(c.state.w, free_fit.state.w);
  EXPECT_NEAR(c.cov(7, 7), 4.0 + w0 * 150.0 * 150.0, 1e-6);
  EXPECT_NEAR(c.cov(0, 0), 4.0 * (1.0 - w0) + 1.0 * w0, 1e-12);
  // Every ball spinning (the default): kept, the free fit's own; fallen back to zero, the free
  // posterior about zero, P₁ + (x₁ - 0)(x₁ - 0)ᵀ.
  hard.null_fraction = 0.0;
  c = estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, hard, &ev);
  ASSERT_TRUE(ev.spin_kept);
  EXPECT_EQ(c.cov, free_fit.cov);
  fixed_fit.rms = 0.00303;
  c = estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, hard, &ev);
  ASSERT_FALSE(ev.spin_kept);
  EXPECT_EQ(c.state.w, fixed_fit.state.w);
  EXPECT_NEAR(c.cov(7, 7), 4.0 + 150.0 * 150.0, 1e-6);
  EXPECT_NEAR(c.cov(0, 0), 4.0, 1e-12);
  fixed_fit.rms = 0.0033;
  // A failed fixed fit leaves the free one; a failed free fit the fixed one.
  fixed_fit.ok = false;
  EXPECT_EQ(estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, hard, &ev).state.w,
            free_fit.state.w);
  fixed_fit.ok = true;
  free_fit.ok = false;
  EXPECT_EQ(estimation::chooseSpinEstimate(free_fit, fixed_fit, 20, hard, &ev).state.w,
            fixed_fit.state.w);
}
