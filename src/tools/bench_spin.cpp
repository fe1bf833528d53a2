// `topspin bench spin`: spin from the brand (001 sections III-IV) against truth. Random shots
// with spins 60-600 rad/s about random axes are filmed at 120 fps by the two simulated pan-tilt
// long-lens heads; the same shot is measured by the position vision system (150 Hz stereo) and
// the project's trajectory estimator (Ceres window fit, `estimation::estimateWith`, method
// "ours") gives the spin prior at each frame, which picks the brand rate's 2π/T alias. After
// k = 3..K frames the brand estimate's rate and axis errors, its valid and confidently-wrong
// shares (with the wrong ones' mechanism) and the refusals' reasons are tabulated, with the
// trajectory fallback's errors. 001 Table I in our scene: the bounce point predicted at the last
// frame before the ball has flown 1/4 of the table with no spin (Method 1), the trajectory
// spin (Method 2) and the brand spin (Method 3, the trajectory spin where refused).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include "bench.h"
#include "topspin/estimation/methods.h"
#include "topspin/estimation/trajectory_fit.h"
#include "topspin/io/json_number.h"
#include "topspin/io/number_list.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/brand_scene.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin bench spin [--shots N] [--seed S] [--frames K] [--trigger-offset F]\n"
    "                         [--trigger-jitter J,...]\n"
    "                         [--spin-min R] [--spin-max R] [--json FILE]\n"
    "Spin from the brand on simulated pan-tilt long-lens views at 120 fps, with the trajectory\n"
    "estimator's spin (150 Hz stereo, 2 mm) as the prior that resolves the rate's alias: rate\n"
    "and axis error (median, p90), valid and confidently-wrong (> 20 % or > 20 deg) shares after\n"
    "k frames, spins 60-600 rad/s about random axes; over all shots, the spin the system reports\n"
    "(brand where valid, else the trajectory fallback); refusal reasons; where the per-head\n"
    "readings are lost (by the brand's true view angle); bounce-point error at 1/4\n"
    "table with no / trajectory / brand spin (001 Table I Methods 1-3). --json writes\n"
    "spin_rate_error_median_pct, spin_axis_error_median_deg, spin_valid_fraction,\n"
    "spin_confidently_wrong_fraction (k = 10), the table and the bounce errors.\n\n"
    "  --shots N      random shots (default 100)\n"
    "  --seed S       random seed (default 1)\n"
    "  --frames K     largest k (default 20, at least 10)\n"
    "  --prior-scale F  inflation of the trajectory prior's covariance (σ factor; default the\n"
    "                 estimator's prior_cov_scale)\n"
    "  --trigger-offset F  head 1's hardware-trigger delay after head 0 as a share of the frame\n"
    "                 period, in [0, 1) (default 0.5: interleaved brand readings; 0: both at\n"
    "                 once). k frames = each head's first k frames\n"
    "  --trigger-jitter J,..  every head's frame i exposed J[i mod n] of the frame period\n"
    "                 earlier (default 0,0.1: spacings 0.9 T / 1.1 T, no rate alias in range even\n"
    "                 with one head; 0: uniform frames)\n"
    "  --alias-margin X  χ² margin by which the chosen alias must beat the others (default\n"
    "                 the estimator's alias_margin)\n"
    "  --min-confidence C  smallest brand reading confidence, recognition and estimator\n"
    "                 (default the recognition's)\n"
    "  --rim-radius R  printed disc's half-angle for the rim fit of brands cut by the limb\n"
    "                 [rad] (default the recognition's; 0: no rim fit)\n"
    "  --min-rim-arc A  shortest rim arc of a brand cut by the limb [rad] (default the\n"
    "                 recognition's)\n"
    "  --max-axis-sigma S  refuse a track whose axis sigma exceeds S [rad] (default the\n"
    "                 estimator's)\n"
    "  --spin-min R   smallest spin rate [rad/s] (default 60)\n"
    "  --spin-max R   largest spin rate [rad/s] (default 600; 001's own range: 200)\n"
    "  --json FILE    summary JSON\n";

constexpr double kWrongPct = 20.0, kWrongDeg = 20.0;  // "confidently wrong" thresholds

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}
double median(const std::vector<double>& v) { return quantile(v, 0.5); }
double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

struct Row {
  std::vector<double> rate, axis;          // brand estimate, when valid
  std::vector<double> fb_rate, fb_axis;    // trajectory fallback, where the brand refused
  std::vector<double> prior_z;             // |prior error| / σ along the true axis
  std::vector<double> prior_m2;            // its Mahalanobis² in 3-D (χ²₃: median 2.37)
  std::vector<double> all_rate, all_axis;  // what the system reports: brand, else the fallback
  int total = 0, valid = 0, wrong = 0, prior = 0, fallback = 0, alone_valid = 0;
};

/// Refusal reason without its numbers ("too few brand frames (2 of 3)" -> "too few brand frames").
std::string reasonClass(const std::string& r) { return r.substr(0, r.find(" (")); }

/// Why a valid brand estimate is wrong: rate alias, axis sign, a misread brand in the track
/// (direction > 15 deg from the truth), or the plane fit.
std::string wrongMechanism(const vision::BrandSpinEstimate& e, const Eigen::Vector3d& w_true,
                           const std::vector<sim::BrandFrame>& frames, size_t k, double T) {
  const double ae = sim::axisErrorDeg(e.w, w_true);
  for (int m : {-2, -1, 1, 2}) {
    const Eigen::Vector3d alias = e.w + m * (2 * M_PI / T) * e.axis;
    if (sim::rateErrorPct(alias, w_true) < 20 && sim::axisErrorDeg(alias, w_true) < 20)
      return "rate alias (2 pi / T)";
  }
  if (ae > 160) return "axis sign";
  int misread = 0;
  size_t first = 0;
  for (size_t i = 0; i <= k; ++i)
    if (frames[i].restarted) first = i;
  for (size_t i = first; i <= k; ++i)
    for (size_t j = 0; j < frames[i].samples.size(); ++j)
      if (std::acos(std::clamp(frames[i].samples[j].dir.dot(frames[i].sample_truth[j]), -1.0,
                               1.0)) > 15 * M_PI / 180)
        ++misread;
  if (misread > 0) return "misread brand in the track";
  return ae > kWrongDeg ? "plane fit (axis)" : "rate fit";
}

/// Per-head frames grouped by the true brand centre's view cosine (brand direction . line of
/// sight): where the readings are lost.
struct ViewBin {
  int frames = 0;
  std::map<std::string, int> notes;   // recognition result per frame
  std::vector<double> dir_err, conf;  // the readings' direction error [deg] and confidence
};
// Bin edges of cos(view): far hemisphere; the disc (half-angle 0.35 rad) partly beyond the limb
// (view > 70 deg); the whole disc visible below / above the recognition's confidence floor 0.55.
constexpr double kViewEdges[] = {-1.0, 0.0, 0.34, 0.55, 0.75, 1.0};
constexpr int kViewBins = 5;
int viewBin(double c) {
  if (!std::isfinite(c)) return kViewBins;  // not filmed
  for (int b = 0; b < kViewBins; ++b)
    if (c < kViewEdges[b + 1]) return b;
  return kViewBins - 1;
}
std::string viewBinName(int b) {
  if (b >= kViewBins) return "not filmed (bounce between triggers)";
  char buf[64];
  std::snprintf(buf, sizeof buf, "cos(view) %.2f..%.2f (%2.0f-%2.0f deg)", kViewEdges[b],
                kViewEdges[b + 1], std::acos(std::min(1.0, kViewEdges[b + 1])) * 180 / M_PI,
                std::acos(kViewEdges[b]) * 180 / M_PI);
  return buf;
}

/// The bench's command line: the shots and the scene's configuration.
struct SpinBenchOptions {
  int shots = 100, seed = 1, K = 20;
  double trigger = 0.5, spin_min = 60.0, spin_max = 600.0;
  std::string json;
  sim::BrandSceneConfig cfg;
};

SpinBenchOptions parseOptions(Args* a) {
  SpinBenchOptions o;
  sim::BrandSceneConfig& cfg = o.cfg;
  o.shots = a->integer("shots", 100, 1, 100000);
  o.seed = a->integer("seed", 1, 0, 2147483647);
  o.K = a->integer("frames", 20, 10, 200);
  const double prior_scale = a->num("prior-scale", cfg.spin.prior_cov_scale, 0.01, 100.0);
  const double alias_margin = a->num("alias-margin", cfg.spin.alias_margin, 0.0, 1000.0);
  o.trigger = a->num("trigger-offset", cfg.trigger_offset.at(1), 0.0, 0.999);
  const double min_conf = a->num("min-confidence", cfg.recognition.min_confidence, 0.0, 0.99);
  const double rim = a->num("rim-radius", cfg.recognition.brand_angular_radius, 0.0, 1.19);
  const double rim_arc = a->num("min-rim-arc", cfg.recognition.min_rim_arc, 0.01, 2 * M_PI);
  const double axis_sigma = a->num("max-axis-sigma", cfg.spin.max_axis_sigma, 1e-3, 3.0);
  o.spin_min = a->num("spin-min", 60.0, 0.0, 2000.0);
  o.spin_max = a->num("spin-max", 600.0, 0.0, 2000.0);
  const std::string jitter = a->str("trigger-jitter");
  o.json = a->str("json");
  a->finish();
  if (o.spin_max < o.spin_min) throw UsageError("--spin-max must not be below --spin-min");
  cfg.trigger_offset = {0.0, o.trigger};
  if (a->has("trigger-jitter"))
    if (const std::string bad = io::parseNumberList(jitter, &cfg.trigger_jitter); !bad.empty())
      throw UsageError("--trigger-jitter: " + bad);
  cfg.spin.prior_cov_scale = prior_scale;
  cfg.spin.alias_margin = alias_margin;
  cfg.recognition.min_confidence = min_conf;
  cfg.spin.min_confidence = std::min(cfg.spin.min_confidence, min_conf);
  cfg.recognition.brand_angular_radius = rim;
  cfg.recognition.min_rim_arc = rim_arc;
  cfg.spin.max_axis_sigma = axis_sigma;
  if (const std::string bad = cfg.validate(); !bad.empty()) throw UsageError(bad);
  return o;
}

/// The scene every shot shares: the model, the position vision and the trajectory estimators.
struct SpinBench {
  SpinBenchOptions o;
  physics::Model model = physics::preset("topspin");
  physics::Propagator prop{model};
  double T = 0.0;                 ///< brand frame period [s]
  sim::MeasurementConfig meas;    ///< the stereo position vision: 150 Hz, 2 mm
  estimation::MethodOptions traj;
  estimation::TrajectoryFitConfig flat_cfg;  ///< the trajectory fit with a flat spin prior

  explicit SpinBench(const SpinBenchOptions& opt) : o(opt), T(1.0 / opt.cfg.rate_hz) {
    traj.method = estimation::Method::kOurs;
    traj.spin = estimation::SpinSource::kEstimate;
    traj.noise_sigma = meas.noise_sigma;
    flat_cfg.noise_sigma = meas.noise_sigma;
    flat_cfg.spin_prior_sigma = 3000.0;
    flat_cfg.spin_parallel_sigma = 3000.0;
    flat_cfg.warm_start = false;  // cold: one warm LM step leaves a flat-prior spin unconverged
  }

  std::vector<physics::BallState> shots() const {
    sim::ShotConfig sc;
    sc.shots = o.shots;
    sc.seed = static_cast<std::uint64_t>(o.seed);
    sc.spin_min = o.spin_min;
    sc.spin_max = o.spin_max;
    sc.spin_axes = "any";
    sc.speed_min = 4;
    sc.speed_max = 12;
    sc.serve_fraction = 0.0;  // 001 Table I: balls flying straight to the robot's half
    return sim::generateShots(sc, model);
  }
};

/// What the shots add up to.
struct Tally {
  std::vector<double> dir_err;  ///< brand direction error of every reading [deg]
  std::vector<Row> rows;        ///< by k
  std::map<std::string, int> refusals10, wrong_all, notes;
  std::map<int, ViewBin> view_bins;  ///< per-head frames 1-10 by the brand's true view angle
  /// 001 Table I in our scene: bounce-point error [m] of Methods 1-3 (and the true spin).
  std::vector<double> b_none, b_traj, b_brand, b_true, b_brand_valid_only, b_traj_same;
  int bounce_brand_valid = 0;
  std::vector<int> kq_list;
};

/// One shot as the position vision sees it: the trajectory estimator's spin at any time, and
/// the brand's prior (the same Ceres fit with a flat spin prior, so that its mean and
/// covariance say what the trajectory data alone say about ω; see BrandSpinEstimator).
struct ShotEstimates {
  const SpinBench& b;
  estimation::Observations obs;
  estimation::TrajectoryFitter flat;

  ShotEstimates(const SpinBench& bench, const io::Trajectory& m)
      : b(bench), obs{m.t, m.p}, flat(bench.model, bench.flat_cfg) {}
  size_t samplesUpTo(double t) const {
    size_t n = 0;
    while (n < obs.size() && obs.t[n] <= t + 1e-9) ++n;
    return n;
  }
  estimation::TrajectoryEstimate at(double t, estimation::SpinSource spin,
                                    const Eigen::Vector3d& given) const {
    const size_t n = samplesUpTo(t);
    estimation::MethodOptions o = b.traj;
    o.spin = spin;
    o.given_spin = given;
    if (n < estimation::minimumSamples(o)) return estimation::TrajectoryEstimate{};
    return estimation::estimateWith(obs.head(n), b.model, o);
  }
  estimation::TrajectoryEstimate flatAt(double t) {
    const size_t n = samplesUpTo(t);
    if (n < estimation::minimumSamples(b.traj)) return estimation::TrajectoryEstimate{};
    return flat.fit(obs.head(n));
  }
};

double dirErrorDeg(const sim::BrandFrame& fr, size_t j) {
  return std::acos(std::clamp(fr.samples[j].dir.dot(fr.sample_truth[j]), -1.0, 1.0)) * 180 / M_PI;
}

/// The recognition per camera in frames 1-10 by view angle, and every reading's direction error.
void tallyViews(const std::vector<sim::BrandFrame>& frames, int K, Tally* t) {
  for (int k = 0; k < std::min(10, K); ++k) {
    const sim::BrandFrame& fr = frames[k];
    for (size_t h = 0; h < fr.notes.size(); ++h) {
      ++t->notes[fr.notes[h]];
      const double c = h < fr.head_cos_view.size() ? fr.head_cos_view[h] : std::nan("");
      ViewBin& b = t->view_bins[viewBin(c)];
      ++b.frames;
      ++b.notes[fr.notes[h]];
      for (size_t j = 0; j < fr.samples.size(); ++j)
        if (j < fr.sample_head.size() && fr.sample_head[j] == static_cast<int>(h)) {
          b.dir_err.push_back(dirErrorDeg(fr, j));
          b.conf.push_back(fr.samples[j].confidence);
        }
    }
  }
  for (const sim::BrandFrame& fr : frames)
    for (size_t j = 0; j < fr.samples.size(); ++j) t->dir_err.push_back(dirErrorDeg(fr, j));
}

/// A refused estimate at k = 10: its reason class, and whether both sampling phases were read
/// since the last restart (with staggered triggers an alias must fit both; with one phase only
/// it stays 2π/T away).
std::string refusalKey(const vision::BrandSpinEstimate& e,
                       const std::vector<sim::BrandFrame>& frames, size_t f) {
  std::string key = reasonClass(e.reason);
  if (key.rfind("rate ambiguous", 0) != 0) return key;
  size_t first = 0;
  for (size_t j = 0; j <= f; ++j)
    if (frames[j].restarted) first = j;
  bool ph0 = false, ph1 = false;
  for (size_t j = first; j <= f; ++j)
    for (int h : frames[j].sample_head) (h == 0 ? ph0 : ph1) = true;
  return key + (ph0 && ph1 ? " [both heads read]" : " [one head read]");
}

/// The brand estimate after k frames with the trajectory prior, against the truth.
void tallyFrame(const SpinBench& b, int k, const std::vector<sim::BrandFrame>& frames,
                const std::vector<physics::BallState>& truth, ShotEstimates* est, Tally* t) {
  const size_t f = static_cast<size_t>(k - 1);
  Row& row = t->rows[k];
  ++row.total;
  const estimation::TrajectoryEstimate te =
      est->at(frames[f].t, estimation::SpinSource::kEstimate, Eigen::Vector3d::Zero());
  const estimation::TrajectoryEstimate tf = est->flatAt(frames[f].t);
  std::optional<Eigen::Vector3d> prior;
  std::optional<Eigen::Matrix3d> prior_cov;
  if (tf.ok && tf.has_cov) {
    prior = tf.state.w;
    prior_cov = Eigen::Matrix3d(tf.cov.block<3, 3>(6, 6));
    ++row.prior;
    // Calibration of the prior: its error along the true axis in units of its σ there.
    const Eigen::Vector3d u = truth[f].w.normalized();
    row.prior_z.push_back(std::abs(u.dot(tf.state.w - truth[f].w)) /
                          std::sqrt(std::max(1e-12, u.dot(*prior_cov * u))));
    const Eigen::Vector3d dw = tf.state.w - truth[f].w;
    row.prior_m2.push_back(dw.dot(prior_cov->ldlt().solve(dw)));
  }
  const vision::BrandSpinEstimate e = sim::reestimate(b.o.cfg.spin, frames, f, prior, prior_cov);
  if (sim::reestimate(b.o.cfg.spin, frames, f, std::nullopt, std::nullopt).valid) ++row.alone_valid;
  const Eigen::Vector3d& w_true = truth[f].w;
  if (!e.valid) {
    if (k == 10) ++t->refusals10[refusalKey(e, frames, f)];
    if (te.ok) {
      ++row.fallback;
      row.fb_rate.push_back(sim::rateErrorPct(te.state.w, w_true));
      row.fb_axis.push_back(sim::axisErrorDeg(te.state.w, w_true));
      row.all_rate.push_back(row.fb_rate.back());
      row.all_axis.push_back(row.fb_axis.back());
    }
    return;
  }
  ++row.valid;
  const double re = sim::rateErrorPct(e.w, w_true), ae = sim::axisErrorDeg(e.w, w_true);
  row.rate.push_back(re);
  row.axis.push_back(ae);
  row.all_rate.push_back(re);
  row.all_axis.push_back(ae);
  if (re > kWrongPct || ae > kWrongDeg) {
    ++row.wrong;
    ++t->wrong_all["k=" + std::to_string(k) + ": " + wrongMechanism(e, w_true, frames, f, b.T)];
  }
}

/// 001 Table I: the bounce point predicted at the last frame before the ball has flown 1/4 of
/// the table, with no spin, the trajectory spin, the brand spin and the true spin.
void tallyTableI(const SpinBench& b, const physics::BallState& s0, const sim::ShotTruth& st,
                 const std::vector<physics::BallState>& truth,
                 const std::vector<sim::BrandFrame>& frames, ShotEstimates* est, Tally* t) {
  if (!st.has_bounce) return;
  size_t kq = 0;
  while (kq + 1 < truth.size() && s0.p.x() - truth[kq + 1].p.x() < 0.25 * b.model.table.length &&
         !frames[kq + 1].restarted)
    ++kq;
  if (kq < 2) return;
  t->kq_list.push_back(static_cast<int>(kq) + 1);
  const double tq = frames[kq].t;
  const estimation::TrajectoryEstimate te =
      est->at(tq, estimation::SpinSource::kEstimate, Eigen::Vector3d::Zero());
  est->flat.reset();
  const estimation::TrajectoryEstimate tf = est->flatAt(tq);
  if (!te.ok || !tf.ok || !tf.has_cov) return;
  const vision::BrandSpinEstimate e =
      sim::reestimate(b.o.cfg.spin, frames, kq, tf.state.w,
                      Eigen::Matrix3d(tf.cov.block<3, 3>(6, 6)));
  physics::FlyOptions opt;
  opt.max_bounces = 1;
  opt.record = false;
  auto bounceErr = [&](const estimation::TrajectoryEstimate& x) {
    if (!x.ok) return std::nan("");
    const physics::FlightResult r = b.prop.fly(x.state, opt);
    const physics::Event* bo = r.firstBounce();
    return bo ? (bo->before.p.head<2>() - st.bounce.before.p.head<2>()).norm() : std::nan("");
  };
  const double en = bounceErr(est->at(tq, estimation::SpinSource::kNone, Eigen::Vector3d::Zero()));
  const double et = bounceErr(te);
  const double eb = e.valid ? bounceErr(est->at(tq, estimation::SpinSource::kGiven, e.w)) : et;
  const double eo = bounceErr(est->at(tq, estimation::SpinSource::kGiven, truth[kq].w));
  if (!std::isfinite(en) || !std::isfinite(et) || !std::isfinite(eb) || !std::isfinite(eo))
    return;
  t->b_none.push_back(en);
  t->b_traj.push_back(et);
  t->b_brand.push_back(eb);
  t->b_true.push_back(eo);
  if (e.valid) {
    ++t->bounce_brand_valid;
    t->b_brand_valid_only.push_back(eb);
    t->b_traj_same.push_back(et);
  }
}

/// Films one shot (brand frames of its first K states, the position vision's measurement) and
/// tallies it.
void runShot(const SpinBench& b, size_t i, const physics::BallState& s0, std::mt19937_64* rng,
             Tally* t) {
  const int K = b.o.K;
  std::vector<double> times;
  for (int k = 0; k < K; ++k) times.push_back(s0.t + k * b.T);
  const std::vector<physics::BallState> truth = b.prop.statesAt(s0, times);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(
      std::uniform_real_distribution<double>(0, 2 * M_PI)(*rng),
      Eigen::Vector3d::Random().normalized()));
  std::mt19937_64 film_rng = *rng;
  const std::vector<sim::BrandFrame> frames =
      sim::filmBrandSpin(b.o.cfg, truth, q0, std::nullopt, film_rng);
  rng->discard(1000);
  // The same shot seen by the position vision system.
  const sim::ShotTruth st = sim::flyShot("b", s0, b.model);
  std::mt19937_64 meas_rng(static_cast<std::uint64_t>(b.o.seed) * 104729 + i);
  ShotEstimates est(b, sim::measure(st, b.model, b.meas, meas_rng));
  tallyViews(frames, K, t);
  for (int k = 3; k <= K; ++k) tallyFrame(b, k, frames, truth, &est, t);
  tallyTableI(b, s0, st, truth, frames, &est, t);
}

std::string jitterText(const sim::BrandSceneConfig& cfg) {
  std::string s;
  for (double j : cfg.trigger_jitter) s += (s.empty() ? "" : ",") + io::jsonNumber(j);
  return s;
}

/// The brand's table by k, the prior's calibration and the all-shots table.
void printByK(const SpinBench& b, const Tally& t) {
  const int K = b.o.K;
  std::printf("%3s | %6s | %6s %8s %8s %8s %8s %6s | %6s %8s %8s | %6s\n", "k", "prior%",
              "brand%", "rate50%", "rate90%", "axis50", "axis90", "wrong%", "fallb%", "rate50%",
              "axis50", "alone%");
  for (int k = 3; k <= K; ++k) {
    const Row& r = t.rows[k];
    const double n = r.total;
    std::printf("%3d | %6.1f | %6.1f %8.2f %8.2f %8.2f %8.2f %6.1f | %6.1f %8.1f %8.1f | %6.1f\n",
                k, 100 * r.prior / n, 100 * r.valid / n, median(r.rate), quantile(r.rate, 0.9),
                median(r.axis), quantile(r.axis, 0.9), 100 * r.wrong / n, 100 * r.fallback / n,
                median(r.fb_rate), median(r.fb_axis), 100 * r.alone_valid / n);
  }
  std::printf("prior calibration |error| / sigma along the true axis, median / p90:");
  for (int k : {5, 10, 20})
    if (k <= K)
      std::printf(" k=%d %.2f / %.2f (3-D Mahalanobis² %.2f / %.2f);", k,
                  median(t.rows[k].prior_z), quantile(t.rows[k].prior_z, 0.9),
                  median(t.rows[k].prior_m2), quantile(t.rows[k].prior_m2, 0.9));
  std::printf("\n");
  std::printf("(prior%%: trajectory spin available; brand%%: valid BRAND spin, its rate and axis "
              "error median/p90 [%%, deg];\n fallb%%: brand refused, trajectory spin reported, its "
              "errors; alone%%: brand valid without any prior)\n");
  std::printf("\nall shots: the spin the system reports (BRAND where valid, else the trajectory "
              "fallback)\n%3s | %6s %6s | %8s %8s %8s %8s\n", "k", "brand%", "spin%", "rate50%",
              "rate90%", "axis50", "axis90");
  for (int k = 3; k <= K; ++k) {
    const Row& r = t.rows[k];
    std::printf("%3d | %6.1f %6.1f | %8.2f %8.2f %8.2f %8.2f\n", k, 100.0 * r.valid / r.total,
                100.0 * r.all_rate.size() / r.total, median(r.all_rate), quantile(r.all_rate, 0.9),
                median(r.all_axis), quantile(r.all_axis, 0.9));
  }
  std::printf("(spin%%: shots with any spin reported; no trajectory spin before 5 stereo samples)\n");
}

/// Where the readings are lost, the refusals, the wrong estimates and the readings' error.
void printReadings(const Tally& t) {
  std::printf("\nper-head frames 1-10 by the true brand centre's view angle (where readings are lost):\n");
  for (const auto& kv : t.view_bins) {
    const ViewBin& b = kv.second;
    const int read = b.notes.count("brand read") ? b.notes.at("brand read") : 0;
    std::printf("  %-40s %5d frames, read %5.1f %%", viewBinName(kv.first).c_str(), b.frames,
                100.0 * read / std::max(1, b.frames));
    if (!b.dir_err.empty())
      std::printf(" (direction error median %.1f p90 %.1f deg, confidence median %.2f)",
                  median(b.dir_err), quantile(b.dir_err, 0.9), median(b.conf));
    std::printf(";");
    for (const auto& n : b.notes)
      if (n.first != "brand read") std::printf(" [%s] %d", n.first.c_str(), n.second);
    std::printf("\n");
  }
  std::printf("\nk = 10 refusals:");
  for (const auto& kv : t.refusals10) std::printf(" [%s] %d;", kv.first.c_str(), kv.second);
  std::printf("\nconfidently wrong, by mechanism:");
  if (t.wrong_all.empty()) std::printf(" none");
  for (const auto& kv : t.wrong_all) std::printf(" [%s] %d;", kv.first.c_str(), kv.second);
  std::printf("\nper-camera recognition, frames 1-10:");
  for (const auto& kv : t.notes) std::printf(" [%s] %d;", kv.first.c_str(), kv.second);
  std::printf("\nbrand direction error per reading [deg]: median %.2f, p90 %.2f, p99 %.2f, max %.1f (%zu readings)",
              median(t.dir_err), quantile(t.dir_err, 0.9), quantile(t.dir_err, 0.99),
              quantile(t.dir_err, 1.0), t.dir_err.size());
}

/// 001 Table I in our scene and the k = 10 summary.
void printTableI(const Tally& t) {
  std::printf("\n\n001 Table I in our scene: bounce-point error [mm] predicted at the last frame "
              "before 1/4 of the table\n(k = %.0f median, %zu shots; brand valid in %d):\n",
              median(std::vector<double>(t.kq_list.begin(), t.kq_list.end())), t.b_none.size(),
              t.bounce_brand_valid);
  std::printf("  Method 1 no spin          mean %6.1f median %6.1f\n", mean(t.b_none) * 1e3,
              median(t.b_none) * 1e3);
  std::printf("  Method 2 trajectory spin  mean %6.1f median %6.1f\n", mean(t.b_traj) * 1e3,
              median(t.b_traj) * 1e3);
  std::printf("  Method 3 brand spin       mean %6.1f median %6.1f   (trajectory where refused)\n",
              mean(t.b_brand) * 1e3, median(t.b_brand) * 1e3);
  std::printf("    on the brand-valid shots: brand %.1f / %.1f, trajectory %.1f / %.1f\n",
              mean(t.b_brand_valid_only) * 1e3, median(t.b_brand_valid_only) * 1e3,
              mean(t.b_traj_same) * 1e3, median(t.b_traj_same) * 1e3);
  std::printf("  true spin (oracle)        mean %6.1f median %6.1f\n", mean(t.b_true) * 1e3,
              median(t.b_true) * 1e3);
  const Row& r10 = t.rows[10];
  std::printf("\nk = 10: valid %.1f %% (aim > 90), confidently wrong %.1f %% (aim 0), rate error "
              "median %.2f %% (target <= 3), axis error median %.2f deg (target <= 5);\n"
              "  all shots (brand, else trajectory): rate error median %.2f %%, axis error median "
              "%.2f deg\n",
              100.0 * r10.valid / r10.total, 100.0 * r10.wrong / r10.total, median(r10.rate),
              median(r10.axis), median(r10.all_rate), median(r10.all_axis));
}

/// --json: the k = 10 summary, the bounce errors and the table by k.
void writeJson(const SpinBench& b, const Tally& t, const std::string& jit_text) {
  const SpinBenchOptions& o = b.o;
  std::ofstream out(o.json);
  if (!out) throw UsageError("cannot write --json " + o.json);
  auto num = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("null"); };
  const Row& r10 = t.rows[10];
  out << "{\"shots\": " << o.shots << ", \"frames\": 10, \"trigger_offset\": " << num(o.trigger)
      << ", \"trigger_jitter\": [" << jit_text << "]"
      << ", \"spin_rate_error_median_pct\": " << num(median(r10.rate))
      << ", \"spin_axis_error_median_deg\": " << num(median(r10.axis))
      << ", \"spin_valid_fraction\": " << num(double(r10.valid) / r10.total)
      << ", \"spin_confidently_wrong_fraction\": " << num(double(r10.wrong) / r10.total)
      << ", \"spin_min\": " << num(o.spin_min) << ", \"spin_max\": " << num(o.spin_max)
      << ", \"all_shots_rate_error_median_pct\": " << num(median(r10.all_rate))
      << ", \"all_shots_axis_error_median_deg\": " << num(median(r10.all_axis))
      << ", \"bounce_error_median_m\": {\"no_spin\": " << num(median(t.b_none))
      << ", \"trajectory_spin\": " << num(median(t.b_traj))
      << ", \"brand_spin\": " << num(median(t.b_brand))
      << ", \"true_spin\": " << num(median(t.b_true))
      << "}, \"bounce_error_mean_m\": {\"no_spin\": " << num(mean(t.b_none))
      << ", \"trajectory_spin\": " << num(mean(t.b_traj))
      << ", \"brand_spin\": " << num(mean(t.b_brand)) << ", \"true_spin\": " << num(mean(t.b_true))
      << "}, \"by_k\": [";
  for (int k = 3; k <= o.K; ++k) {
    const Row& r = t.rows[k];
    out << (k > 3 ? ", " : "") << "{\"k\": " << k << ", \"rate_pct\": " << num(median(r.rate))
        << ", \"rate_pct_p90\": " << num(quantile(r.rate, 0.9))
        << ", \"axis_deg\": " << num(median(r.axis))
        << ", \"axis_deg_p90\": " << num(quantile(r.axis, 0.9))
        << ", \"valid\": " << num(double(r.valid) / r.total)
        << ", \"confidently_wrong\": " << num(double(r.wrong) / r.total)
        << ", \"prior_available\": " << num(double(r.prior) / r.total)
        << ", \"fallback\": " << num(double(r.fallback) / r.total)
        << ", \"fallback_rate_pct\": " << num(median(r.fb_rate))
        << ", \"fallback_axis_deg\": " << num(median(r.fb_axis))
        << ", \"valid_no_prior\": " << num(double(r.alone_valid) / r.total)
        << ", \"all_rate_pct\": " << num(median(r.all_rate))
        << ", \"all_rate_pct_p90\": " << num(quantile(r.all_rate, 0.9))
        << ", \"all_axis_deg\": " << num(median(r.all_axis))
        << ", \"all_axis_deg_p90\": " << num(quantile(r.all_axis, 0.9))
        << ", \"spin_reported\": " << num(double(r.all_rate.size()) / r.total) << "}";
  }
  out << "]}\n";
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  const SpinBench b(parseOptions(&a));
  const std::vector<physics::BallState> starts = b.shots();
  std::mt19937_64 rng(static_cast<std::uint64_t>(b.o.seed) * 7919 + 13);
  Tally t;
  t.rows.resize(static_cast<size_t>(b.o.K) + 1);
  for (size_t i = 0; i < starts.size(); ++i) runShot(b, i, starts[i], &rng, &t);

  const std::string jit_text = jitterText(b.o.cfg);
  std::printf("spin from the brand: %d shots, spin %.0f-%.0f rad/s, random axes, %.0f fps, 2 heads "
              "(head 1 triggered %.2f frame = %.2f ms after head 0; frame jitter %s);\n", b.o.shots,
              b.o.spin_min, b.o.spin_max, b.o.cfg.rate_hz, b.o.trigger, b.o.trigger * b.T * 1e3,
              jit_text.empty() ? "none" : jit_text.c_str());
  std::printf(
              "prior = trajectory estimator (ours, Ceres window) on %.0f Hz stereo positions "
              "(%.0f mm)\n", b.meas.rate_hz, b.meas.noise_sigma * 1e3);
  std::printf("confidently wrong: reported as BRAND with rate error > %.0f %% or axis > %.0f deg\n\n",
              kWrongPct, kWrongDeg);
  printByK(b, t);
  printReadings(t);
  printTableI(t);
  if (!b.o.json.empty()) writeJson(b, t, jit_text);
  return 0;
}

BenchRegistrar reg("spin", "spin from the brand: rate/axis error after k frames, bounce effect", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
