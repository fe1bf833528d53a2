// `topspin bench accuracy`: the three papers' protocols (docs/design/contracts.md section 9) on
// simulated data, every method side by side with the paper's figures: no spin, Chen (000),
// Nakashima (002), ours (Ceres fit with spin from the trajectory), ours and the EKF with the true
// spin (001's "observed spin" case). 001's protocol is in accuracy_001.cpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "topspin/eval/accuracy_001.h"
#include "topspin/eval/accuracy_common.h"
#include "bench.h"
#include "topspin/estimation/methods.h"
#include "topspin/estimation/nakashima.h"
#include "topspin/estimation/polynomial_fit.h"
#include "topspin/estimation/predictor.h"
#include "topspin/estimation/trajectory_fit.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace cli {
namespace accuracy = eval::accuracy;
namespace {

using estimation::Observations;
using estimation::TrajectoryEstimate;

const char* kUsage =
    "usage: topspin bench accuracy [options]\n"
    "The papers' protocols on simulated data, each method beside the paper's figures:\n"
    "  002: 84 spins, 150 fps, success = hit error < 75 mm and spin error < 100 rad/s at the\n"
    "       termination frame (p_z < 0.05 m); first frame from which a method stays successful\n"
    "  001: shots at 6-10 m/s, spin 60-200 rad/s, 120 fps, 0.9 cm localisation error; errors at\n"
    "       the bounce (along, lateral) and hitting point (lateral, height) predicted at the\n"
    "       last frame before the ball has flown 1/4 of the table, means over every shot, beside\n"
    "       the Cramer-Rao floors (spin known; spin from the trajectory with and without prior)\n"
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
    "  --no-spin-evidence    our estimator keeps its free spin (default: the spin only where a\n"
    "                        window supports it, leaning to the prior mean elsewhere)\n"
    "  --spin-rule R    hard (default: a chi-square test chooses our free spin or the spin at\n"
    "                   the prior mean) | soft | soft-laplace (the two averaged with their BIC /\n"
    "                   Laplace evidence weights)\n"
    "  --spin-population world|prior  our spin covariance: the estimate's error covariance\n"
    "                   over the protocol's spin population (default world), or over the\n"
    "                   estimator's own prior (docs/results/spin_prior.md)\n"
    "  --ekf-accel-noise Q   EKF acceleration noise density [m/s^2/sqrt(Hz)] (default 0.05:\n"
    "                   the simulated flights have no process noise)\n"
    "  --rate000 HZ     000 camera rate (default 150; 000 does not state it)\n"
    "  --noise000 M     000 noise sigma per axis [m] (default 0.002; 000 does not state it)\n"
    "  --points000 N    000's input: the first N measured points (default 25)\n"
    "  --sweep000       also Chen's and our 000 errors at noise 0 to 5 mm\n"
    "  --detail         one line per failed 002 case and per 001 shot\n"
    "  --only 002|001|000  run one protocol\n";

using accuracy::kMethods;
using accuracy::kMethodNames;
using accuracy::Online;
using accuracy::predictFrom;
using accuracy::measureShot;
enum : int {
  kNoSpin = accuracy::kNoSpin,
  kChen = accuracy::kChen,
  kNakashima = accuracy::kNakashima,
  kOurs = accuracy::kOurs,
  kOursTrueSpin = accuracy::kOursTrueSpin,
  kEkfTrueSpin = accuracy::kEkfTrueSpin
};

struct Case002 {
  int i = 0, j = 0;
  double hit_err = NAN, spin_err = NAN;  ///< at the termination frame [m], [rad/s]
  Eigen::Vector3d spin, estimated;
};

struct Result002 {
  int cases = 0, success[kMethods] = {};
  std::vector<int> first_frames[kMethods];
  double hit_err_sum[kMethods] = {};
  std::vector<Case002> failed[kMethods];  ///< the cases a method fails at its last frame
};

Result002 protocol002(int cases, double sigma, std::uint64_t seed,
                      const accuracy::Settings& settings) {
  const physics::Model model = physics::preset("nakashima2014");
  std::mt19937_64 rng(seed);
  Result002 r;
  // The world's spin population: the second moments of the cases' spins (002's grid).
  accuracy::Settings world = settings;
  world.population_given = true;
  for (int c = 0; c < cases; ++c) {
    const double eta = 50.0 * (c / 12 + 1), xi = (c % 12) * M_PI / 6.0;
    const Eigen::Vector3d w(0.0, eta * std::cos(xi), eta * std::sin(xi));
    world.spin_population += w * w.transpose() / cases;
  }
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
    Online on(model, s0.w, sigma, world);
    on.events = truth.flight.events;
    std::vector<bool> ok_at[kMethods];
    std::vector<double> hit_err_at[kMethods];
    Case002 last_case[kMethods];
    for (size_t k = 0; k < obs.size(); ++k) {
      on.add(obs.t[k], obs.p[k]);
      for (int m = 0; m < kMethods; ++m) {
        const TrajectoryEstimate e = on.estimate(m);
        bool ok = false;
        Case002 cs;
        cs.i = i;
        cs.j = j;
        cs.spin = s0.w;
        if (e.ok) {
          cs.estimated = e.state.w;
          cs.spin_err = (e.state.w - s0.w).norm();
          const auto pred = predictFrom(model, e.state);
          if (pred.has_hit) {
            cs.hit_err = (pred.hit.p - truth.hit.before.p).norm();
            ok = cs.hit_err < 0.075 && cs.spin_err < 100.0;
          }
        }
        ok_at[m].push_back(ok);
        hit_err_at[m].push_back(cs.hit_err);
        last_case[m] = cs;
      }
      if (obs.p[k].z() - model.table.surface_z < 0.05) break;  // 002's termination
    }
    const size_t last = ok_at[0].size() - 1;
    for (int m = 0; m < kMethods; ++m) {
      if (!ok_at[m][last]) {
        r.failed[m].push_back(last_case[m]);
        continue;
      }
      ++r.success[m];
      size_t first = last;
      while (first > 0 && ok_at[m][first - 1]) --first;
      r.first_frames[m].push_back(static_cast<int>(first) + 1);  // 002 counts steps from 1
      r.hit_err_sum[m] += hit_err_at[m][last];
    }
  }
  return r;
}

struct Result000 {
  int shots = 0;
  size_t points = 25;  ///< the measured points given as input
  double rate = 150.0, sigma = 0.002;
  Eigen::Vector3d mae[kMethods];       ///< against the true flight [m]
  Eigen::Vector3d mae_data[kMethods];  ///< against the measured samples (000's reading) [m]
  int n[kMethods] = {};
};

/// 000 section V: the first 25 measured points of a shot (`points`) are the input, the rest of the
/// recorded flight (through the bounce, to the hitting plane) is predicted; mean absolute error
/// per axis against the true flight and against the measured samples (000's Table II reading).
Result000 protocol000(int shots, std::uint64_t seed, double rate, double sigma, size_t points,
                      const accuracy::Settings& settings) {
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
  Result000 r;
  r.points = points;
  accuracy::Settings world = settings;  // the covariance against this world's spin population
  world.population_given = true;
  world.spin_population = accuracy::flownPopulation(sc, model, 400, seed + 1000003, false);
  r.rate = rate;
  r.sigma = sigma;
  for (auto& m : r.mae) m.setZero();
  for (auto& m : r.mae_data) m.setZero();
  physics::Propagator prop(model);
  for (size_t s = 0; s < initials.size(); ++s) {
    const sim::ShotTruth truth = sim::flyShot("s", initials[s], model);
    if (!truth.has_hit) continue;
    const Observations all = measureShot(truth, model, rate, sigma, rng, truth.hit.before.t);
    if (all.size() < points + 5) continue;
    ++r.shots;
    Online on(model, initials[s].w, std::max(sigma, 1e-4), world);
    on.events = truth.flight.events;
    for (size_t k = 0; k < points; ++k) on.add(all.t[k], all.p[k]);
    const std::vector<double> later(all.t.begin() + points, all.t.end());
    const auto truth_later = prop.statesAt(truth.initial, later, 0.001);
    for (int m = 0; m < kMethods; ++m) {
      const TrajectoryEstimate e = m == kNakashima ? estimation::nakashimaEstimate(on.obs, model)
                                                   : on.estimate(m);
      if (!e.ok) continue;
      const auto pred = prop.statesAt(e.state, later, 0.002);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_data = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < later.size(); ++i) {
        sum += (pred[i].p - truth_later[i].p).cwiseAbs();
        sum_data += (pred[i].p - all.p[points + i]).cwiseAbs();
      }
      r.mae[m] += sum / later.size();
      r.mae_data[m] += sum_data / later.size();
      ++r.n[m];
    }
  }
  for (int m = 0; m < kMethods; ++m)
    if (r.n[m]) {
      r.mae[m] /= r.n[m];
      r.mae_data[m] /= r.n[m];
    }
  return r;
}

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 1e3 * v);
  return b;
}

void print002(const Result002& r, double noise, bool detail) {
  std::printf("002 verification: %d cases, 150 fps, noise %.1f mm per axis; success = hit error < "
              "75 mm and spin error < 100 rad/s at the termination frame (paper in brackets)\n",
              r.cases, 1e3 * noise);
  std::printf("  %-16s | %-14s %-14s %-8s\n", "method", "success %", "first frame", "hit mm");
  for (int m = 0; m < kMethods; ++m) {
    char s002[64], f002[64], h002[32];
    const double rate = r.cases ? 100.0 * r.success[m] / r.cases : NAN;
    std::vector<int> ff = r.first_frames[m];
    std::sort(ff.begin(), ff.end());
    const bool paper = m == kNakashima;
    std::snprintf(s002, sizeof s002, "%.1f%s", rate, paper ? " (91.1)" : "");
    if (ff.empty())
      std::snprintf(f002, sizeof f002, "-");
    else
      std::snprintf(f002, sizeof f002, "%d%s", ff[ff.size() / 2], paper ? " (~60)" : "");
    std::snprintf(h002, sizeof h002, "%s",
                  r.success[m] ? mm(r.hit_err_sum[m] / r.success[m]).c_str() : "-");
    std::printf("  %-16s | %-14s %-14s %-8s\n", kMethodNames[m], s002, f002, h002);
  }
  for (int m = 0; detail && m < kMethods; ++m)
    for (const Case002& c : r.failed[m])
      std::printf("  002 %s fails case i=%d j=%d (spin %.0f %.0f %.0f rad/s): hit error %.1f mm, "
                  "spin error %.1f rad/s (estimate %.0f %.0f %.0f)\n",
                  kMethodNames[m], c.i, c.j, c.spin.x(), c.spin.y(), c.spin.z(),
                  1e3 * c.hit_err, c.spin_err, c.estimated.x(), c.estimated.y(),
                  c.estimated.z());
  std::vector<int> ff = r.first_frames[kOurs];
  std::sort(ff.begin(), ff.end());
  std::printf("  target: success >= 99 %% before frame 60: ours %s\n\n",
              r.cases && 100.0 * r.success[kOurs] / r.cases >= 99.0 && !ff.empty() &&
                      ff[ff.size() / 2] < 60
                  ? "met"
                  : "NOT met");
}

std::string mm3(const Eigen::Vector3d& v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.1f / %.1f / %.1f", 1e3 * v.x(), 1e3 * v.y(), 1e3 * v.z());
  return b;
}

void print000(const Result000& r) {
  std::printf("000 Table II: %d shots (4-8 m/s, spin 0-300 rad/s), the first %zu points at "
              "%.0f fps with %.2f mm noise per axis as input; mean absolute error x / y / z over "
              "the rest of the flight (paper in brackets, in our axes: 000's X is across the table, our y,\n"
              "  its Y along, our x; 000 states neither rate, noise nor spin, and scores against its\n"
              "  vision data)\n",
              r.shots, r.points, r.rate, 1e3 * r.sigma);
  std::printf("  %-16s | %-24s | %s\n", "method", "vs the true flight mm",
              "vs the measured samples mm (000's reading)");
  for (int m = 0; m < kMethods; ++m)
    std::printf("  %-16s | %-24s | %s%s\n", kMethodNames[m], mm3(r.mae[m]).c_str(),
                mm3(r.mae_data[m]).c_str(), m == kChen ? " (5.9 / 8.1 / 5.1)" : "");
}

/// Chen's method (and ours) against the noise: where 000's figures become possible.
void sweep000(int shots, std::uint64_t seed, double rate, size_t points,
              const accuracy::Settings& settings) {
  std::printf("  noise sweep at %.0f fps, MAE x / y / z vs the measured samples [mm]:\n", rate);
  for (double sigma : {0.0, 0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.005}) {
    const Result000 r = protocol000(shots, seed, rate, sigma, points, settings);
    std::printf("    sigma %.2f mm: Chen %s, ours %s, ours true spin %s\n", 1e3 * sigma,
                mm3(r.mae_data[kChen]).c_str(), mm3(r.mae_data[kOurs]).c_str(),
                mm3(r.mae_data[kOursTrueSpin]).c_str());
  }
}

/// Our spin estimate's NEES against the truth, with the 95 % bounds of a consistent one.
void printNees(const char* protocol, const accuracy::SpinNees& n) {
  if (!n.estimates) return;
  double lo = 0.0, hi = 0.0, lo2 = 0.0, hi2 = 0.0;
  accuracy::chiSquareMeanBounds(3, n.shots, &lo, &hi);
  accuracy::chiSquareMeanBounds(2, n.shots, &lo2, &hi2);
  std::printf("  %s ours spin NEES (rule %s): mean %.2f over %zu estimates of %zu shots (95 %% "
              "bounds of the mean of %zu chi2(3): %.2f - %.2f); the 2 components ⊥ the "
              "velocity: %.2f (chi2(2): %.2f - %.2f); median %.2f (chi2(3): 2.37), %.0f %% at "
              "or below chi2(3, 0.95) = 7.81; the true spins against the world's population: "
              "mean %.2f\n",
              protocol, estimation::toString(n.rule), n.mean(), n.estimates, n.shots, n.shots,
              lo, hi, n.meanSeen(), lo2, hi2, n.median(), 100.0 * n.fractionWithin95(),
              n.meanTruth());
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  const int cases = a.integer("cases002", 84, 1, 84);
  const double noise = a.num("noise002", 0.002, 0.0, 0.05);
  const int shots000 = a.integer("shots000", 20, 1, 1000);
  const double rate000 = a.num("rate000", 150.0, 30.0, 2000.0);
  const double noise000 = a.num("noise000", 0.002, 0.0, 0.05);
  const size_t points000 = static_cast<size_t>(a.integer("points000", 25, 5, 200));
  const bool sweep = a.flag("sweep000");
  accuracy::Options001 o1;
  o1.shots = a.integer("shots001", 15, 1, 1000);
  o1.seed = static_cast<std::uint64_t>(a.integer("seed", 1, 0, 1 << 30));
  accuracy::Settings settings;
  settings.spin_prior_sigma = a.num("spin-prior-sigma", 0.0, 0.0, 1e4);
  settings.spin_evidence = !a.flag("no-spin-evidence");
  const std::string population = a.str("spin-population", "world");
  if (population != "world" && population != "prior")
    throw UsageError("--spin-population must be world or prior, not '" + population + "'");
  settings.world_population = population == "world";
  if (!estimation::parseSpinRule(a.str("spin-rule", "hard"), &settings.spin_rule))
    throw UsageError("--spin-rule must be hard, soft, soft-laplace or free, not '" +
                     a.str("spin-rule") + "'");
  accuracy::SpinNees nees;
  settings.nees = &nees;
  settings.ekf_accel_noise = a.num("ekf-accel-noise", 0.05, 1e-6, 100.0);
  o1.noise = a.num("noise001", 0.009, 0.0, 0.1);
  const std::string reading = a.str("noise001-reading", "rms");
  if (reading != "rms" && reading != "mean")
    throw UsageError("--noise001-reading must be rms or mean, not " + reading);
  o1.noise_is_mean = reading == "mean";
  const std::string cut = a.str("cut001", "table");
  if (cut != "table" && cut != "start")
    throw UsageError("--cut001 must be table or start, not " + cut);
  o1.cut_from_start = cut == "start";
  o1.detail = a.flag("detail");
  const std::string only = a.str("only", "");
  if (!only.empty() && only != "002" && only != "001" && only != "000")
    throw UsageError("--only must be 002, 001 or 000, not " + only);
  a.finish();
  std::printf("topspin bench accuracy (seed %llu): measured (paper)\n\n",
              static_cast<unsigned long long>(o1.seed));
  if (only.empty() || only == "002") {
    nees = accuracy::SpinNees();
    nees.rule = settings.spin_evidence ? settings.spin_rule : estimation::SpinRule::kFree;
    print002(protocol002(cases, noise, o1.seed, settings), noise, o1.detail);
    printNees("002", nees);
  }
  if (only.empty() || only == "001") {
    nees = accuracy::SpinNees();
    nees.rule = settings.spin_evidence ? settings.spin_rule : estimation::SpinRule::kFree;
    accuracy::runProtocol001(o1, settings);
    printNees("001", nees);
    std::printf("\n");
  }
  if (only.empty() || only == "000") {
    nees = accuracy::SpinNees();
    nees.rule = settings.spin_evidence ? settings.spin_rule : estimation::SpinRule::kFree;
    print000(protocol000(shots000, o1.seed, rate000, noise000, points000, settings));
    printNees("000", nees);
    settings.nees = nullptr;
    if (sweep) sweep000(shots000, o1.seed, rate000, points000, settings);
  }
  return 0;
}

BenchRegistrar reg("accuracy", "the papers' protocols (002, 001, 000) side by side", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
