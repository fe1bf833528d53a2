// `topspin bench accuracy`: the three papers' protocols (DESIGN.md section 9) on simulated data,
// every method side by side with the paper's figures: no spin, Chen (000), Nakashima (002),
// ours (Ceres fit with spin from the trajectory) and the EKF with the true spin (001's
// "observed spin" case).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench.h"
#include "topspin/estimation/methods.h"
#include "topspin/estimation/nakashima.h"
#include "topspin/estimation/polynomial_fit.h"
#include "topspin/estimation/predictor.h"
#include "topspin/estimation/trajectory_fit.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace cli {
namespace {

using estimation::Observations;
using estimation::TrajectoryEstimate;

const char* kUsage =
    "usage: topspin bench accuracy [options]\n"
    "The papers' protocols on simulated data, each method beside the paper's figures:\n"
    "  002: 84 spins, 150 fps, success = hit error < 75 mm and spin error < 100 rad/s at the\n"
    "       termination frame (p_z < 0.05 m); first frame from which a method stays successful\n"
    "  001: shots at 6-10 m/s, spin 60-200 rad/s, 120 fps, 0.9 cm localisation error; errors at\n"
    "       the bounce (x, y) and hitting point (y, z) predicted at the last frame before the\n"
    "       ball has flown 1/4 of the table\n"
    "  000: 25 initial points, mean absolute error per axis over the predicted flight\n\n"
    "  --cases002 N     002 cases, the first N of the 84 (default 84)\n"
    "  --noise002 M     002 white noise sigma per axis [m] (default 0.002)\n"
    "  --shots001 N     001 trajectories (default 15; the paper used 15)\n"
    "  --shots000 N     000 trajectories (default 20)\n"
    "  --noise001 M     001 localisation error [m] (default 0.009, 001's \"< 0.9cm\")\n"
    "  --noise001-reading rms|mean  M as the 3-D RMS error, sigma = M/sqrt(3) per axis\n"
    "                   (default), or as the mean 3-D error, sigma = M/sqrt(8/pi)\n"
    "  --cut001 table|start  001's prediction frame: the last before the ball passes 1/4 of\n"
    "                   the table's length from the opponent's end line (default), or before\n"
    "                   it has flown 1/4 of the table's length from its first frame\n"
    "  --seed S         random seed (default 1)\n"
    "  --spin-prior-sigma S  prior sigma of our estimator's spin [rad/s] (default: its own)\n"
    "  --ekf-accel-noise Q   EKF acceleration noise density [m/s^2/sqrt(Hz)] (default 0.05:\n"
    "                   the simulated flights have no process noise)\n";

double noise001 = 0.009;           // --noise001: localisation error of 001 [m]
bool noise001_mean = false;
bool cut001_from_start = false;    // --cut001 start: 1/4 table length flown from the first frame        // --noise001-reading mean: noise001 is the mean 3-D error

/// Per-axis σ of 001's localisation noise [m]: the 3-D RMS error is √3 σ, the mean 3-D error
/// (Maxwell distribution) √(8/π) σ.
double sigma001() {
  return noise001 / (noise001_mean ? std::sqrt(8.0 / 3.14159265358979323846) : std::sqrt(3.0));
}
double g_spin_prior_sigma = 0.0;  // --spin-prior-sigma (0: the estimator's default)
double g_ekf_accel_noise = 0.05;  // --ekf-accel-noise: the simulated flights have no process noise

enum MethodId { kNoSpin, kChen, kNakashima, kOurs, kEkfTrueSpin, kMethods };
const char* kMethodNames[kMethods] = {"no spin", "Chen 000", "Nakashima 002", "ours",
                                      "EKF true spin"};

/// Measures a flown shot at `rate` with Gaussian noise σ per axis (no drops, no outliers).
Observations measureShot(const sim::ShotTruth& truth, const physics::Model& model, double rate,
                         double sigma, std::mt19937_64& rng, double t_end) {
  physics::Propagator prop(model);
  std::vector<double> times;
  for (double t = truth.initial.t; t <= t_end; t += 1.0 / rate) times.push_back(t);
  const auto states = prop.statesAt(truth.initial, times, 0.001);
  std::normal_distribution<double> n(0.0, sigma);
  Observations o;
  for (size_t i = 0; i < times.size(); ++i) {
    o.t.push_back(times[i]);
    o.p.push_back(states[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  return o;
}

estimation::Prediction predictFrom(const physics::Model& model, const physics::BallState& s) {
  estimation::PredictionRequest req;
  req.with_covariance = false;
  req.integration_dt = 0.005;
  req.horizon = 2.0;
  return estimation::predict(model, s, estimation::StateCovariance::Zero(), req);
}

/// Online per-frame estimators for one trajectory.
struct Online {
  const physics::Model& model;
  Eigen::Vector3d true_spin;
  double sigma;
  estimation::TrajectoryFitter ours, nospin;
  estimation::NakashimaEstimator nakashima;
  estimation::BallEkf ekf;
  Observations obs;

  Online(const physics::Model& m, const Eigen::Vector3d& w, double s)
      : model(m), true_spin(w), sigma(s), ours(m, cfg(s, true)), nospin(m, cfg(s, false)),
        nakashima(m), ekf(m, ekfConfig()) {
    ekf.setSpin(w, Eigen::Matrix3d::Zero());
  }
  static estimation::TrajectoryFitConfig cfg(double s, bool spin) {
    estimation::TrajectoryFitConfig c;
    c.noise_sigma = s;
    c.estimate_spin = spin;
    if (g_spin_prior_sigma > 0) c.spin_prior_sigma = g_spin_prior_sigma;
    return c;
  }
  static estimation::EkfConfig ekfConfig() {
    estimation::EkfConfig c;
    if (g_ekf_accel_noise > 0) c.accel_noise = g_ekf_accel_noise;
    return c;
  }
  void add(double t, const Eigen::Vector3d& p) {
    obs.t.push_back(t);
    obs.p.push_back(p);
    nakashima.addObservation(t, p);
    ekf.addObservation(t, p, Eigen::Matrix3d::Identity() * sigma * sigma);
  }
  /// The estimate of method m from the frames so far.
  TrajectoryEstimate estimate(int m) {
    TrajectoryEstimate e;
    switch (m) {
      case kNoSpin:
        return obs.size() >= 3 ? nospin.fit(obs) : e;
      case kOurs:
        return obs.size() >= 5 ? ours.fit(obs) : e;
      case kChen: {
        const size_t n = obs.size(), w = std::min<size_t>(n, 25);
        Observations tail;
        tail.t.assign(obs.t.end() - w, obs.t.end());
        tail.p.assign(obs.p.end() - w, obs.p.end());
        return estimation::chenEstimate(tail, model);
      }
      case kNakashima:
        return nakashima.estimateAt(obs.t.back());
      case kEkfTrueSpin:
        e.ok = ekf.initialized() && obs.size() >= 3;
        e.state = ekf.state();
        return e;
    }
    return e;
  }
};

struct Result002 {
  int cases = 0, success[kMethods] = {}, first_frame_sum[kMethods] = {};
  std::vector<int> first_frames[kMethods];
  double hit_err_sum[kMethods] = {};
};

Result002 protocol002(int cases, double sigma, std::uint64_t seed) {
  const physics::Model model = physics::preset("nakashima2014");
  std::mt19937_64 rng(seed);
  Result002 r;
  for (int c = 0; c < cases; ++c) {
    const int i = c / 12 + 1, j = c % 12 + 1;
    const double eta = 50.0 * i, xi = (j - 1) * M_PI / 6.0;
    physics::BallState s0;  // 002 frame shifted by [-1.37, -0.7625, 0]
    s0.p = Eigen::Vector3d(2.5 - 1.37, 0.7625 - 0.7625, 0.8);
    s0.v = Eigen::Vector3d(-5.43, 0.0, 0.8);
    s0.w = Eigen::Vector3d(0.0, eta * std::cos(xi), eta * std::sin(xi));
    const sim::ShotTruth truth = sim::flyShot("c", s0, model);
    if (!truth.has_hit) continue;
    ++r.cases;
    const Observations obs = measureShot(truth, model, 150.0, sigma, rng, truth.hit.before.t);
    Online on(model, s0.w, sigma);
    std::vector<bool> ok_at[kMethods];
    std::vector<double> hit_err_at[kMethods];
    for (size_t k = 0; k < obs.size(); ++k) {
      on.add(obs.t[k], obs.p[k]);
      for (int m = 0; m < kMethods; ++m) {
        const TrajectoryEstimate e = on.estimate(m);
        bool ok = false;
        double herr = NAN;
        if (e.ok) {
          const auto pred = predictFrom(model, e.state);
          if (pred.has_hit) {
            herr = (pred.hit.p - truth.hit.before.p).norm();
            ok = herr < 0.075 && (e.state.w - s0.w).norm() < 100.0;
          }
        }
        ok_at[m].push_back(ok);
        hit_err_at[m].push_back(herr);
      }
      if (obs.p[k].z() - model.table.surface_z < 0.05) break;  // 002's termination
    }
    const size_t last = ok_at[0].size() - 1;
    for (int m = 0; m < kMethods; ++m) {
      if (!ok_at[m][last]) continue;
      ++r.success[m];
      size_t first = last;
      while (first > 0 && ok_at[m][first - 1]) --first;
      r.first_frames[m].push_back(static_cast<int>(first) + 1);  // 002 counts steps from 1
      r.hit_err_sum[m] += hit_err_at[m][last];
    }
  }
  return r;
}

struct Result001 {
  int shots = 0;
  double bx[kMethods] = {}, by[kMethods] = {}, hy[kMethods] = {}, hz[kMethods] = {};
  int nb[kMethods] = {}, nh[kMethods] = {}, failed[kMethods] = {};
  /// Per shot, per method: |Δx|, |Δy| at the bounce [m] (NaN: no bounce predicted), so every
  /// method can be scored on the same shots.
  std::vector<std::array<Eigen::Vector2d, kMethods>> bounce_err;
};

Result001 protocol001(int shots, std::uint64_t seed) {
  const physics::Model model = physics::preset("zhang2014");
  sim::ShotConfig sc;
  sc.shots = shots;
  sc.seed = seed;
  sc.speed_min = 6.0;
  sc.speed_max = 10.0;
  sc.spin_min = 60.0;
  sc.spin_max = 200.0;
  sc.serve_fraction = 0.0;
  const auto initials = sim::generateShots(sc, model);
  std::mt19937_64 rng(seed + 7);
  const double sigma = sigma001();
  Result001 r;
  for (size_t s = 0; s < initials.size(); ++s) {
    const sim::ShotTruth truth = sim::flyShot("s", initials[s], model);
    if (!truth.has_bounce || !truth.has_hit) continue;
    ++r.shots;
    const Observations all = measureShot(truth, model, 120.0, sigma, rng, truth.hit.before.t);
    // Frames before the ball passes 1/4 of the table's length (001 section VI, Fig. 9): from the
    // opponent's end line (default), or (--cut001 start) 1/4 length flown from the first frame.
    const double quarter = 0.5 * model.table.halfLength();
    size_t n = 0;
    if (cut001_from_start) {
      while (n < all.size() && std::abs(all.p[n].x() - all.p[0].x()) < quarter) ++n;
    } else {
      while (n < all.size() && all.p[n].x() > model.table.halfLength() - quarter) ++n;
    }
    Online on(model, initials[s].w, sigma);
    for (size_t k = 0; k < n; ++k) on.add(all.t[k], all.p[k]);
    r.bounce_err.emplace_back();
    for (int m = 0; m < kMethods; ++m) {
      r.bounce_err.back()[m].setConstant(std::numeric_limits<double>::quiet_NaN());
      const TrajectoryEstimate e =
          m == kNakashima ? estimation::nakashimaEstimate(on.obs, model) : on.estimate(m);
      if (!e.ok) {
        ++r.failed[m];
        continue;
      }
      const auto pred = predictFrom(model, e.state);
      if (pred.has_bounce) {
        r.bounce_err.back()[m] = (pred.bounce.p - truth.bounce.before.p).head<2>().cwiseAbs();
        r.bx[m] += std::abs(pred.bounce.p.x() - truth.bounce.before.p.x());
        r.by[m] += std::abs(pred.bounce.p.y() - truth.bounce.before.p.y());
        ++r.nb[m];
      }
      if (pred.has_hit) {
        r.hy[m] += std::abs(pred.hit.p.y() - truth.hit.before.p.y());
        r.hz[m] += std::abs(pred.hit.p.z() - truth.hit.before.p.z());
        ++r.nh[m];
      }
    }
  }
  return r;
}

struct Result000 {
  int shots = 0;
  Eigen::Vector3d mae[kMethods];
  int n[kMethods] = {};
};

Result000 protocol000(int shots, std::uint64_t seed) {
  const physics::Model model = physics::preset("chen2010");
  sim::ShotConfig sc;
  sc.shots = shots;
  sc.seed = seed + 3;
  sc.speed_min = 4.0;
  sc.speed_max = 8.0;
  sc.spin_max = 300.0;
  sc.serve_fraction = 0.0;
  const auto initials = sim::generateShots(sc, model);
  std::mt19937_64 rng(seed + 11);
  const double sigma = 0.002;
  Result000 r;
  for (auto& m : r.mae) m.setZero();
  physics::Propagator prop(model);
  std::vector<double> count(kMethods, 0.0);
  for (size_t s = 0; s < initials.size(); ++s) {
    const sim::ShotTruth truth = sim::flyShot("s", initials[s], model);
    if (!truth.has_hit) continue;
    const Observations all = measureShot(truth, model, 150.0, sigma, rng, truth.hit.before.t);
    if (all.size() < 30) continue;
    ++r.shots;
    Online on(model, initials[s].w, sigma);
    for (size_t k = 0; k < 25; ++k) on.add(all.t[k], all.p[k]);
    const std::vector<double> later(all.t.begin() + 25, all.t.end());
    const auto truth_later = prop.statesAt(truth.initial, later, 0.001);
    for (int m = 0; m < kMethods; ++m) {
      const TrajectoryEstimate e = m == kNakashima ? estimation::nakashimaEstimate(on.obs, model)
                                                   : on.estimate(m);
      if (!e.ok) continue;
      const auto pred = prop.statesAt(e.state, later, 0.002);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < later.size(); ++i)
        sum += (pred[i].p - truth_later[i].p).cwiseAbs();
      r.mae[m] += sum / later.size();
      ++r.n[m];
    }
  }
  for (int m = 0; m < kMethods; ++m)
    if (r.n[m]) r.mae[m] /= r.n[m];
  return r;
}

int median(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[v.size() / 2];
}

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 1e3 * v);
  return b;
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  const int cases = a.integer("cases002", 84, 1, 84);
  const double noise = a.num("noise002", 0.002, 0.0, 0.05);
  const int shots001 = a.integer("shots001", 15, 1, 1000);
  const int shots000 = a.integer("shots000", 20, 1, 1000);
  const std::uint64_t seed = static_cast<std::uint64_t>(a.integer("seed", 1, 0, 1 << 30));
  g_spin_prior_sigma = a.num("spin-prior-sigma", 0.0, 0.0, 1e4);
  g_ekf_accel_noise = a.num("ekf-accel-noise", 0.05, 1e-6, 100.0);
  noise001 = a.num("noise001", 0.009, 0.0, 0.1);
  const std::string reading = a.str("noise001-reading", "rms");
  if (reading != "rms" && reading != "mean")
    throw UsageError("--noise001-reading must be rms or mean, not " + reading);
  noise001_mean = reading == "mean";
  const std::string cut = a.str("cut001", "table");
  if (cut != "table" && cut != "start")
    throw UsageError("--cut001 must be table or start, not " + cut);
  cut001_from_start = cut == "start";
  a.finish();
  const Result002 r2 = protocol002(cases, noise, seed);
  const Result001 r1 = protocol001(shots001, seed);
  const Result000 r0 = protocol000(shots000, seed);

  // Paper figures beside ours (blank where the paper has none for that method).
  const char* p002[kMethods][2] = {{"", ""}, {"", ""}, {"91.1", "~60"}, {"", ""}, {"", ""}};
  const char* p001b[kMethods] = {"65.9/78.6", "", "", "35.6/36.4", "13.2/21.6"};
  const char* p001h[kMethods] = {"141.7/29.4", "", "", "46.6/39.1", "18.6/20.6"};
  const char* p000[kMethods] = {"", "8.1/5.9/5.1", "", "", ""};
  std::printf("topspin bench accuracy (seed %llu): measured (paper)\n",
              static_cast<unsigned long long>(seed));
  std::printf("002: %d cases, 150 fps, noise %.1f mm | 001: %d shots, 120 fps, %.1f mm as the %s "
              "3-D error (sigma %.2f mm per axis) | 000: %d shots, 25 points, 150 fps, 2 mm\n\n",
              r2.cases, 1e3 * noise, r1.shots, 1e3 * noise001, noise001_mean ? "mean" : "RMS",
              1e3 * sigma001(), r0.shots);
  std::printf("%-14s | %-16s %-12s %-8s | %-22s %-22s | %-24s\n", "method", "002 success %",
              "first frame", "hit mm", "001 bounce x/y mm", "001 hit y/z mm",
              "000 MAE x/y/z mm");
  for (int m = 0; m < kMethods; ++m) {
    char s002[64], f002[64], h002[32], b001[64], h001[64], m000[64];
    const double rate = r2.cases ? 100.0 * r2.success[m] / r2.cases : NAN;
    std::vector<int> ff = r2.first_frames[m];
    std::sort(ff.begin(), ff.end());
    std::snprintf(s002, sizeof s002, "%.1f%s%s%s", rate, *p002[m][0] ? " (" : "", p002[m][0],
                  *p002[m][0] ? ")" : "");
    if (ff.empty())
      std::snprintf(f002, sizeof f002, "-");
    else
      std::snprintf(f002, sizeof f002, "%d%s%s%s", ff[ff.size() / 2], *p002[m][1] ? " (" : "",
                    p002[m][1], *p002[m][1] ? ")" : "");
    std::snprintf(h002, sizeof h002, "%s",
                  r2.success[m] ? mm(r2.hit_err_sum[m] / r2.success[m]).c_str() : "-");
    const int nb = std::max(1, r1.nb[m]), nh = std::max(1, r1.nh[m]);
    std::snprintf(b001, sizeof b001, "%s/%s%s%s%s", r1.nb[m] ? mm(r1.bx[m] / nb).c_str() : "-",
                  r1.nb[m] ? mm(r1.by[m] / nb).c_str() : "-", *p001b[m] ? " (" : "", p001b[m],
                  *p001b[m] ? ")" : "");
    std::snprintf(h001, sizeof h001, "%s/%s%s%s%s", r1.nh[m] ? mm(r1.hy[m] / nh).c_str() : "-",
                  r1.nh[m] ? mm(r1.hz[m] / nh).c_str() : "-", *p001h[m] ? " (" : "", p001h[m],
                  *p001h[m] ? ")" : "");
    std::snprintf(m000, sizeof m000, "%s/%s/%s%s%s%s", mm(r0.mae[m].x()).c_str(),
                  mm(r0.mae[m].y()).c_str(), mm(r0.mae[m].z()).c_str(), *p000[m] ? " (" : "",
                  p000[m], *p000[m] ? ")" : "");
    std::printf("%-14s | %-16s %-12s %-8s | %-22s %-22s | %-24s\n", kMethodNames[m], s002, f002,
                h002, b001, h001, m000);
  }
  std::printf("\n(paper) beside each figure: 002 -> Nakashima; 001 Method 1/2/3 -> no spin / ours "
              "(spin from the trajectory) / EKF true spin; 000 Table II -> Chen.\n");
  std::printf("targets: 002 success >= 99 %% before frame 60 (ours: %s); 001 bounce <= 20 mm with "
              "spin from the trajectory (ours: %s), <= 10 mm with observed spin (EKF: %s)\n",
              r2.cases && 100.0 * r2.success[kOurs] / r2.cases >= 99.0 &&
                      !r2.first_frames[kOurs].empty() &&
                      median(r2.first_frames[kOurs]) < 60
                  ? "met"
                  : "NOT met",
              r1.nb[kOurs] && std::max(r1.bx[kOurs], r1.by[kOurs]) / r1.nb[kOurs] <= 0.020
                  ? "met"
                  : "NOT met",
              r1.nb[kEkfTrueSpin] &&
                      std::max(r1.bx[kEkfTrueSpin], r1.by[kEkfTrueSpin]) / r1.nb[kEkfTrueSpin] <=
                          0.010
                  ? "met"
                  : "NOT met");
  {
    // The same shots for every method: those where all of them predict a bounce.
    Eigen::Vector2d sum[kMethods];
    for (auto& v : sum) v.setZero();
    int common = 0;
    for (const auto& shot : r1.bounce_err) {
      bool all = true;
      for (int m = 0; m < kMethods; ++m) all = all && shot[m].allFinite();
      if (!all) continue;
      ++common;
      for (int m = 0; m < kMethods; ++m) sum[m] += shot[m];
    }
    std::printf("001 bounce x/y mm on the %d of %d shots where every method predicts a bounce:",
                common, r1.shots);
    for (int m = 0; common > 0 && m < kMethods; ++m)
      std::printf("  %s %s/%s", kMethodNames[m], mm(sum[m].x() / common).c_str(),
                  mm(sum[m].y() / common).c_str());
    std::printf("\n");
  }
  for (int m = 0; m < kMethods; ++m)
    if (r1.failed[m] || r1.nb[m] < r1.shots)
      std::printf("note 001: %s: %d shots without an estimate, %d of %d with a predicted bounce\n",
                  kMethodNames[m], r1.failed[m], r1.nb[m], r1.shots);
  return 0;
}

BenchRegistrar reg("accuracy", "the papers' protocols (002, 001, 000) side by side", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
