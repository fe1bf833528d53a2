#include "topspin/audit/audit.h"

#include <algorithm>
#include <array>
#include <functional>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "topspin/audit/stats.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/effects.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/SVD>

namespace topspin {
namespace audit {

namespace {

/// Runs job(0..n-1) on `threads` workers.
void parallelFor(int n, int threads, const std::function<void(int)>& job) {
  std::atomic<int> next{0};
  auto worker = [&]() {
    for (int i = next++; i < n; i = next++) job(i);
  };
  const int w = std::max(1, std::min(threads, n));
  std::vector<std::thread> pool;
  for (int k = 1; k < w; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

/// Cross-validated fit of one spec: each trajectory held out once.
struct CvOut {
  std::vector<double> ssr;                  ///< per trajectory, held out [m^2]
  std::vector<std::vector<double>> theta;   ///< per fold
  std::vector<Latent> latent;               ///< per trajectory, held-out latent
  double rmse = 0.0;
};

struct Context {
  std::vector<FitData> data;
  std::vector<int> fold_of;
  int folds = 3;
  int samples = 0;
  double sigma = 0.0;
};

double pooledRmse(const Context& c, const std::vector<double>& ssr) {
  double s = 0.0;
  for (double x : ssr) s += x;
  return std::sqrt(s / std::max(1, c.samples));
}

/// The fold jobs of one spec (fills out->theta[f] and the held-out entries of fold f).
void cvFold(const Context& c, const ModelSpec& spec, int f, const std::vector<double>& theta0,
            const std::vector<Latent>& warm, CvOut* out) {
  std::vector<int> train, held;
  for (size_t i = 0; i < c.data.size(); ++i)
    (c.fold_of[i] == f ? held : train).push_back(static_cast<int>(i));
  std::vector<Latent> lat = warm;
  std::vector<double> th = theta0;
  // A latent new to this spec (the spin, when magnus enters with unknown spin) is grown in
  // over a widening window first: the flight before the bounce fixes it before the bounce.
  auto grow = [&](int i, Latent* x) {
    if (x->size() < static_cast<size_t>(spec.latentDim()))
      fitLatentProgressive(spec, th, c.data[static_cast<size_t>(i)], x, false);
  };
  for (int i : train) grow(i, &lat[static_cast<size_t>(i)]);
  fitJoint(spec, c.data, train, &lat, &th, c.sigma);
  out->theta[static_cast<size_t>(f)] = th;
  for (int i : held) {
    Latent x = warm[static_cast<size_t>(i)];
    grow(i, &x);
    const FitData& d = c.data[static_cast<size_t>(i)];
    double ssr = fitLatent(spec, th, d, d.size(), &x);
    // A fit far above the noise may sit in a wrong basin (a missed or extra bounce): try the
    // progressive start too and keep the better.
    const double bad = 9.0 * 3.0 * static_cast<double>(d.size()) * c.sigma * c.sigma;
    if (ssr > bad) {
      Latent y;
      const double s2 = fitLatentProgressive(spec, th, d, &y);
      if (s2 < ssr) {
        ssr = s2;
        x = y;
      }
    }
    // A latent spin still far off: restart it along each axis (±250 rad/s).
    for (int axis = 0; axis < 6 && ssr > bad && spec.latentSpin(); ++axis) {
      Latent y = initialLatent(spec, d);
      y[static_cast<size_t>(6 + axis / 2)] = axis % 2 ? -250.0 : 250.0;
      const double s2 = fitLatentProgressive(spec, th, d, &y, false);
      if (s2 < ssr) {
        ssr = s2;
        x = y;
      }
    }
    out->ssr[static_cast<size_t>(i)] = ssr;
    out->latent[static_cast<size_t>(i)] = x;
  }
}

CvOut emptyCv(const Context& c) {
  CvOut o;
  o.ssr.assign(c.data.size(), 0.0);
  o.theta.assign(static_cast<size_t>(c.folds), {});
  o.latent.assign(c.data.size(), {});
  return o;
}

/// θ of `spec` starting from the previous spec's θ plus the new effect's initial values.
std::vector<double> extendTheta(const ModelSpec& spec, const std::vector<double>& prev) {
  std::vector<double> th = spec.initialShared();
  for (size_t k = 0; k < prev.size() && k < th.size(); ++k) th[k] = prev[k];
  return th;
}

const char* kAxis[3] = {"x", "y", "z"};

/// Held-out residuals, errors per axis and phase, whiteness, bounce and hit predictions.
StageErrors stageErrors(const Context& c, const ModelSpec& spec, const CvOut& cv, int threads,
                        const std::string& stage, std::vector<ResidualRow>* rows) {
  StageErrors e;
  e.rmse_m = cv.rmse;
  const size_t n = c.data.size();
  std::vector<std::vector<Eigen::Vector3d>> res(n);
  std::vector<double> bounce_err(n, -1.0), hit_err(n, -1.0);
  parallelFor(static_cast<int>(n), threads, [&](int ii) {
    const size_t i = static_cast<size_t>(ii);
    const FitData& d = c.data[i];
    const auto& th = cv.theta[static_cast<size_t>(c.fold_of[i])];
    const physics::Model m = spec.model(th.data());
    const auto pred = predictPositions(spec, m, cv.latent[i].data(), d, d.size(), th.data());
    res[i].resize(d.size());
    for (size_t k = 0; k < d.size(); ++k) res[i][k] = pred[k] - d.p[k];
    // Prediction from the samples before the bounce only (the robot's use of the model).
    double tb;
    Eigen::Vector3d pb;
    if (d.bounce_index < 10 || !measuredBouncePoint(d.t, d.p, d.bounce_index, &tb, &pb)) return;
    const size_t n_obs = static_cast<size_t>(d.bounce_index - 2);
    Latent x = cv.latent[i];
    fitLatent(spec, th, d, n_obs, &x);
    physics::BallState s0;
    s0.t = d.t[0];
    s0.p = Eigen::Vector3d(x[0], x[1], x[2]);
    s0.v = Eigen::Vector3d(x[3], x[4], x[5]);
    if (spec.latentSpin()) s0.w = Eigen::Vector3d(x[6], x[7], x[8]);
    else if (spec.spin_known) s0.w = spec.spinMap(th.data()) * d.spin;
    physics::FlyOptions fo;
    fo.dt = 0.005;
    fo.horizon = d.t.back() - d.t[0] + 0.3;
    fo.record = false;
    fo.hit_plane.value = d.p.back().x();
    const physics::FlightResult fr = physics::Propagator(m).fly(s0, fo);
    for (const auto& ev : fr.events) {
      if (ev.type == physics::EventType::kTableBounce && ev.before.t > d.t[n_obs - 1] &&
          bounce_err[i] < 0)
        bounce_err[i] = (ev.before.p.head<2>() - pb.head<2>()).norm();
      if (ev.type == physics::EventType::kHitPlane && hit_err[i] < 0)
        hit_err[i] = (ev.before.p.tail<2>() - d.p.back().tail<2>()).norm();
    }
  });
  Eigen::Vector3d s_pre = Eigen::Vector3d::Zero(), s_post = Eigen::Vector3d::Zero();
  int n_pre = 0, n_post = 0;
  std::vector<std::vector<double>> series;
  std::vector<double> be, he;
  for (size_t i = 0; i < n; ++i) {
    const FitData& d = c.data[i];
    double ss = 0.0;
    for (int a = 0; a < 3; ++a) {
      std::vector<double> s;
      for (size_t k = 0; k < d.size(); ++k) s.push_back(res[i][k][a]);
      series.push_back(s);
    }
    for (size_t k = 0; k < d.size(); ++k) {
      const Eigen::Vector3d& r = res[i][k];
      ss += r.squaredNorm();
      const bool post = d.bounce_index >= 0 && static_cast<int>(k) > d.bounce_index;
      if (post) {
        s_post += r.cwiseProduct(r);
        ++n_post;
      } else {
        s_pre += r.cwiseProduct(r);
        ++n_pre;
      }
      if (rows) {
        ResidualRow row;
        row.stage = stage;
        row.trajectory = d.id;
        row.t = d.t[k] - d.t[0];
        row.t_bounce_rel = d.bounce_index >= 0
                               ? d.t[k] - d.t[static_cast<size_t>(d.bounce_index)]
                               : std::numeric_limits<double>::quiet_NaN();
        row.r = r;
        rows->push_back(row);
      }
    }
    e.traj_rmse_m.push_back(std::sqrt(ss / std::max<size_t>(1, d.size())));
    if (bounce_err[i] >= 0) be.push_back(bounce_err[i]);
    if (hit_err[i] >= 0) he.push_back(hit_err[i]);
  }
  if (n_pre) e.rmse_pre = (s_pre / n_pre).cwiseSqrt();
  if (n_post) e.rmse_post = (s_post / n_post).cwiseSqrt();
  e.rho1 = lag1Autocorrelation(series);
  auto med = [](std::vector<double> v) {
    if (v.empty()) return -1.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  e.bounce_err_median_m = med(be);
  e.hit_err_median_m = med(he);
  e.predicted = static_cast<int>(std::max(be.size(), he.size()));
  return e;
}

std::string mm(double m) {
  std::ostringstream os;
  os.precision(3);
  os << m * 1000.0 << " mm";
  return os.str();
}

std::string evidenceFor(const Finding& f, int improved, int total) {
  // The axis and flight phase whose held-out RMSE changed most.
  double best = -1e300;
  int axis = 0;
  bool post = false;
  for (int a = 0; a < 3; ++a) {
    const double dpre = f.before.rmse_pre[a] - f.after.rmse_pre[a];
    const double dpost = f.before.rmse_post[a] - f.after.rmse_post[a];
    if (dpre > best) {
      best = dpre;
      axis = a;
      post = false;
    }
    if (dpost > best) {
      best = dpost;
      axis = a;
      post = true;
    }
  }
  const Eigen::Vector3d& b = post ? f.before.rmse_post : f.before.rmse_pre;
  const Eigen::Vector3d& a = post ? f.after.rmse_post : f.after.rmse_pre;
  std::ostringstream os;
  os.precision(2);
  os << "Adding " << f.effect << " lowers the held-out RMSE from " << mm(f.rmse_before_m)
     << " to " << mm(f.rmse_after_m) << " (" << improved << " of " << total
     << " trajectories better, Wilcoxon p = " << f.p_value << "), most in " << kAxis[axis]
     << (post ? " after" : " before") << " the bounce (" << mm(b[axis]) << " to " << mm(a[axis])
     << ", see residuals_" << kAxis[axis] << ".png).";
  return os.str();
}

/// Per-trajectory penalised AIC gain of `o` over `ref` (Gaussian, per-trajectory variance):
/// n ln(SSR ratio) minus 2 per added parameter (latent ones count fully, shared ones shared
/// out over the trajectories).
std::vector<double> penalisedGains(const Context& c, const CvOut& ref, const CvOut& o,
                                   double k_shared, double k_latent) {
  const double n_traj = static_cast<double>(c.data.size());
  std::vector<double> d;
  for (size_t i = 0; i < c.data.size(); ++i) {
    const double n3 = 3.0 * static_cast<double>(c.data[i].size());
    const double a = std::max(ref.ssr[i], 1e-300), b = std::max(o.ssr[i], 1e-300);
    d.push_back(n3 * std::log(a / b) - 2.0 * k_latent - 2.0 * k_shared / n_traj);
  }
  return d;
}

/// Penalised per-trajectory AIC gain of `o` over `ref`, its Wilcoxon p and pooled gain.
CandidateScore scoreAgainst(const Context& c, const CvOut& ref, const CvOut& o,
                            const std::string& name, double k_shared, double k_latent,
                            const AuditOptions& opt, std::vector<double>* gains = nullptr) {
  CandidateScore s;
  s.effect = name;
  s.rmse_m = o.rmse;
  const std::vector<double> d = penalisedGains(c, ref, o, k_shared, k_latent);
  if (gains) *gains = d;
  for (double x : d) {
    if (x > 0) ++s.improved;
    s.score += x;
  }
  s.p_value = wilcoxonGreater(d);
  // Pooled gain over the trajectories the reference fits at all: one whose held-out mean
  // square is 25 x the median (a fit in a wrong basin) would decide it alone.
  std::vector<double> ms;
  for (size_t i = 0; i < c.data.size(); ++i)
    ms.push_back(ref.ssr[i] / static_cast<double>(c.data[i].size()));
  std::vector<double> sorted = ms;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  const double cut = 25.0 * sorted[sorted.size() / 2];
  double sb = 0.0, sc = 0.0;
  for (size_t i = 0; i < c.data.size(); ++i)
    if (ms[i] <= cut) {
      sb += ref.ssr[i];
      sc += o.ssr[i];
    }
  const double gain = 1.0 - std::sqrt(sc / std::max(sb, 1e-300));
  s.significant = s.p_value < opt.alpha && gain >= opt.min_gain && s.score > 0;
  return s;
}

/// The chi^2(3) quantile: Q(x) = erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2) solved by bisection.
double chi2Quantile3(double prob) {
  double lo = 0.0, hi = 200.0;
  for (int it = 0; it < 200; ++it) {
    const double x = 0.5 * (lo + hi);
    const double sf = std::erfc(std::sqrt(x / 2.0)) +
                      std::sqrt(2.0 * x / 3.14159265358979323846) * std::exp(-x / 2.0);
    (sf > 1.0 - prob ? lo : hi) = x;
  }
  return 0.5 * (lo + hi);
}

/// P(K >= k) for K ~ Binomial(n, p).
double binomialTail(int n, int k, double p) {
  if (k <= 0) return 1.0;
  double sum = 0.0;
  for (int j = k; j <= n; ++j)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) +
                    j * std::log(p) + (n - j) * std::log1p(-p));
  return std::min(1.0, sum);
}

/// Cross-validates every spec (specs x folds jobs on the workers), each fold starting from
/// theta0[s][f] and the latents `warm`.
std::vector<CvOut> cvMany(const Context& c, const std::vector<ModelSpec>& specs,
                          const std::vector<std::vector<std::vector<double>>>& theta0,
                          const std::vector<Latent>& warm, int threads) {
  std::vector<CvOut> outs(specs.size(), emptyCv(c));
  parallelFor(static_cast<int>(specs.size()) * c.folds, threads, [&](int j) {
    const size_t si = static_cast<size_t>(j / c.folds);
    const int f = j % c.folds;
    cvFold(c, specs[si], f, theta0[si][static_cast<size_t>(f)], warm, &outs[si]);
  });
  for (auto& o : outs) o.rmse = pooledRmse(c, o.ssr);
  return outs;
}

/// Held-out latents are local fits, and one that ends in a wrong basin (seen: a held-out
/// flight at 40 mm with table_offset that fits to 12.6 mm from the latent drag's fit found)
/// decides the pooled gain alone. So where another spec's held-out latent of a trajectory
/// fits it better (by more than 10 %), each spec's fit starts once more from that latent,
/// its fold's θ fixed (the held-out trajectory still never enters θ), and keeps the better.
void crossStart(const Context& c, const std::vector<const ModelSpec*>& specs,
                const std::vector<CvOut*>& outs, int threads) {
  struct Job {
    size_t k, i, from;
  };
  std::vector<Job> jobs;
  for (size_t i = 0; i < c.data.size(); ++i) {
    size_t best = 0;
    for (size_t k = 1; k < outs.size(); ++k)
      if (outs[k]->ssr[i] < outs[best]->ssr[i]) best = k;
    for (size_t k = 0; k < outs.size(); ++k)
      if (k != best && outs[k]->ssr[i] > 1.1 * outs[best]->ssr[i]) jobs.push_back({k, i, best});
  }
  std::vector<double> ssr(jobs.size());
  std::vector<Latent> lat(jobs.size());
  parallelFor(static_cast<int>(jobs.size()), threads, [&](int jj) {
    const Job& j = jobs[static_cast<size_t>(jj)];
    const FitData& d = c.data[j.i];
    lat[static_cast<size_t>(jj)] = outs[j.from]->latent[j.i];
    ssr[static_cast<size_t>(jj)] =
        fitLatent(*specs[j.k], outs[j.k]->theta[static_cast<size_t>(c.fold_of[j.i])], d,
                  d.size(), &lat[static_cast<size_t>(jj)]);
  });
  for (size_t jj = 0; jj < jobs.size(); ++jj) {
    CvOut& o = *outs[jobs[jj].k];
    if (ssr[jj] < o.ssr[jobs[jj].i]) {
      o.ssr[jobs[jj].i] = ssr[jj];
      o.latent[jobs[jj].i] = lat[jj];
    }
  }
  for (CvOut* o : outs) o->rmse = pooledRmse(c, o->ssr);
}

/// crossStart over a vector of specs and their cross-validations.
void crossStart(const Context& c, const std::vector<ModelSpec>& specs, std::vector<CvOut>* outs,
                int threads, const ModelSpec* ref_spec = nullptr, CvOut* ref = nullptr) {
  std::vector<const ModelSpec*> s;
  std::vector<CvOut*> o;
  if (ref_spec && ref) {
    s.push_back(ref_spec);
    o.push_back(ref);
  }
  for (size_t k = 0; k < specs.size(); ++k) {
    s.push_back(&specs[k]);
    o.push_back(&(*outs)[k]);
  }
  crossStart(c, s, o, threads);
}

std::vector<std::vector<double>> sameForFolds(const Context& c, const std::vector<double>& th) {
  return std::vector<std::vector<double>>(static_cast<size_t>(c.folds), th);
}

/// Latents of every trajectory fitted progressively for θ = spec.initialShared(). With
/// `progress`, about ten lines on inputs of 20 trajectories or more.
std::vector<Latent> startLatents(const Context& c, const ModelSpec& spec, int threads,
                                 const std::function<void(const std::string&)>& progress = {}) {
  std::vector<Latent> warm(c.data.size());
  const std::vector<double> th0 = spec.initialShared();
  const int n = static_cast<int>(c.data.size());
  const int every = std::max(1, n / 10);
  std::atomic<int> fitted{0};
  std::mutex progress_mutex;
  parallelFor(n, threads, [&](int i) {
    Latent x;
    fitLatentProgressive(spec, th0, c.data[static_cast<size_t>(i)], &x);
    warm[static_cast<size_t>(i)] = x;
    const int k = ++fitted;
    if (progress && n >= 20 && (k % every == 0 || k == n)) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress("  " + std::to_string(k) + "/" + std::to_string(n) + " trajectories fitted");
    }
  });
  return warm;
}

/// The trajectories' flights before their first bounce (2 samples clear of it; the whole
/// trajectory when no bounce was seen), those of 10 samples or more.
Context preBounce(const Context& c) {
  Context p;
  p.folds = c.folds;
  p.sigma = c.sigma;
  for (size_t i = 0; i < c.data.size(); ++i) {
    FitData d = c.data[i];
    if (d.bounce_index >= 0) {
      const size_t n = static_cast<size_t>(std::max(0, d.bounce_index - 2));
      d.t.resize(n);
      d.p.resize(n);
      d.bounce_index = -1;
    }
    if (d.size() < 10) continue;
    p.samples += static_cast<int>(d.size());
    p.fold_of.push_back(c.fold_of[i]);
    p.data.push_back(std::move(d));
  }
  return p;
}

/// The cheap pre-bounce test of a latent spin (spin unknown): on the flights before the bounce
/// alone, a per-trajectory latent spin against the shared flight effects that can imitate it
/// (drag, wind, gravity_bias), both cross-validated. Supported when the latent spin's
/// held-out gain is significant.
bool latentSpinSupported(const Context& c, const physics::Model& base, const AuditOptions& opt,
                         AuditReport* rep) {
  const Context p = preBounce(c);
  if (static_cast<int>(p.data.size()) < 2 * p.folds) {
    rep->spin_evidence = "spin unknown and too few flights before the bounce (" +
                         std::to_string(p.data.size()) + ") to test a latent spin";
    return false;
  }
  ModelSpec a;
  a.base = base;
  a.derivatives = opt.derivatives;
  a.spin_known = false;
  a.effects = {"drag", "wind", "gravity_bias"};
  ModelSpec b = a;
  b.latent_spin = true;
  const std::vector<Latent> warm = startLatents(p, a, opt.threads);
  const auto outs = cvMany(p, {a, b}, {sameForFolds(p, a.initialShared()),
                                        sameForFolds(p, b.initialShared())},
                           warm, opt.threads);
  // Spin differs per shot (a ball without spin gains nothing), so the test is per trajectory:
  // the likelihood ratio of its held-out pre-bounce fit with and without its latent spin,
  // LR = 3n ln(SSR_a / SSR_b) ~ chi^2(3) when it has no spin; supported when more trajectories
  // pass LR > chi^2_3(1 - alpha) than chance allows (binomial tail < alpha) and the pooled
  // held-out gain is at least min_gain.
  const double q = chi2Quantile3(1.0 - opt.alpha);
  int passed = 0;
  const int n = static_cast<int>(p.data.size());
  for (size_t i = 0; i < p.data.size(); ++i) {
    const double n3 = 3.0 * static_cast<double>(p.data[i].size());
    const double lr = n3 * std::log(std::max(outs[0].ssr[i], 1e-300) / std::max(outs[1].ssr[i], 1e-300));
    passed += lr > q;
  }
  const double pv = binomialTail(n, passed, opt.alpha);
  rep->spin_evidence_p = pv;
  rep->spin_evidence_gain = 1.0 - outs[1].rmse / std::max(outs[0].rmse, 1e-300);
  const bool supported = pv < opt.alpha && rep->spin_evidence_gain >= opt.min_gain;
  std::vector<double> mag;
  for (const auto& x : outs[1].latent)
    if (x.size() >= 9) mag.push_back(std::sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8]));
  std::sort(mag.begin(), mag.end());
  std::ostringstream os;
  os.precision(3);
  os << "spin unknown; on the flights before the bounce (" << n
     << " trajectories) a per-trajectory latent spin (held-out median |w| "
     << (mag.empty() ? 0.0 : mag[mag.size() / 2]) << " rad/s) against shared drag, wind and "
     << "gravity: held-out RMSE " << mm(outs[0].rmse) << " -> " << mm(outs[1].rmse) << "; "
     << passed << " of " << n << " trajectories' spins significant alone (LR > " << q
     << "), binomial p = " << pv
     << (supported ? ": the flight supports a spin" : ": not supported, no spin effect is tried");
  rep->spin_evidence = os.str();
  return supported;
}

/// Measured spin -> flight spin: N = sign * scale * R (the inverse of the sensor's frame).
struct SpinFrame {
  double sign = 1.0, scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d matrix() const { return sign * scale * rotation; }
};

struct SpinPair {
  Eigen::Vector3d measured, flight;
  Eigen::Matrix3d proj;  ///< onto the plane normal to the velocity (what Magnus sees)
};

struct FrameCost {
  const SpinPair* pair;
  double sign;
  template <typename T>
  bool operator()(const T* q, const T* ls, T* r) const {
    T m[3] = {T(pair->measured.x()), T(pair->measured.y()), T(pair->measured.z())}, o[3];
    ceres::AngleAxisRotatePoint(q, m, o);
    const T s = T(sign) * ceres::exp(ls[0]);
    T e[3];
    for (int i = 0; i < 3; ++i) e[i] = s * o[i] - T(pair->flight[i]);
    for (int i = 0; i < 3; ++i)
      r[i] = T(pair->proj(i, 0)) * e[0] + T(pair->proj(i, 1)) * e[1] + T(pair->proj(i, 2)) * e[2];
    return true;
  }
};

double frameError(const SpinPair& p, const Eigen::Matrix3d& n) {
  return (p.proj * (n * p.measured - p.flight)).squaredNorm();
}

/// Best similarity (±, scale, rotation) over the pairs `which`; several starts, since a sign
/// convention or a half turn is far from the identity.
SpinFrame fitFrame(const std::vector<SpinPair>& pairs, const std::vector<int>& which) {
  // Start from the ridge least-squares linear map projected onto the similarities.
  Eigen::Matrix<double, 9, 9> A = 1e-3 * Eigen::Matrix<double, 9, 9>::Identity();
  Eigen::Matrix<double, 9, 1> bvec = Eigen::Matrix<double, 9, 1>::Zero();
  for (int i : which) {
    const SpinPair& p = pairs[static_cast<size_t>(i)];
    Eigen::Matrix<double, 3, 9> J;  // P (m^T kron I) vec(N), column-major vec
    for (int col = 0; col < 3; ++col) J.block<3, 3>(0, 3 * col) = p.proj * p.measured[col];
    A += J.transpose() * J;
    bvec += J.transpose() * (p.proj * p.flight);
  }
  const Eigen::Matrix3d eye = Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 9, 1> v =
      A.ldlt().solve(bvec + 1e-3 * Eigen::Map<const Eigen::Matrix<double, 9, 1>>(eye.data()));
  const Eigen::Matrix3d lin = Eigen::Map<const Eigen::Matrix3d>(v.data());
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(lin, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r_svd = svd.matrixU() * svd.matrixV().transpose();
  const double sign_svd = r_svd.determinant() < 0 ? -1.0 : 1.0;
  r_svd *= sign_svd;
  std::vector<std::pair<double, Eigen::Matrix3d>> starts;
  for (double sg : {1.0, -1.0}) {
    starts.emplace_back(sg, Eigen::Matrix3d::Identity());
    for (int ax = 0; ax < 3; ++ax)
      starts.emplace_back(sg, Eigen::AngleAxisd(3.14159265358979323846,
                                                Eigen::Vector3d::Unit(ax)).toRotationMatrix());
  }
  starts.emplace_back(sign_svd, r_svd);
  SpinFrame best;
  double best_cost = 1e300;
  for (const auto& st : starts) {
    const Eigen::AngleAxisd aa(st.second);
    double q[3] = {aa.angle() * aa.axis().x(), aa.angle() * aa.axis().y(),
                   aa.angle() * aa.axis().z()};
    double ls = 0.0;
    ceres::Problem problem;
    for (int i : which)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FrameCost, 3, 3, 1>(
                                   new FrameCost{&pairs[static_cast<size_t>(i)], st.first}),
                               nullptr, q, &ls);
    problem.SetParameterLowerBound(&ls, 0, -1.5);
    problem.SetParameterUpperBound(&ls, 0, 1.5);
    ceres::Solver::Options o;
    o.max_num_iterations = 50;
    o.logging_type = ceres::SILENT;
    ceres::Solver::Summary sum;
    ceres::Solve(o, &problem, &sum);
    if (sum.final_cost < best_cost) {
      best_cost = sum.final_cost;
      best.sign = st.first;
      best.scale = std::exp(ls);
      const Eigen::Vector3d qv(q[0], q[1], q[2]);
      best.rotation = qv.norm() < 1e-12
                          ? Eigen::Matrix3d::Identity()
                          : Eigen::AngleAxisd(qv.norm(), qv.normalized()).toRotationMatrix();
    }
  }
  return best;
}

/// θ entries of a spin frame: rotation vector of R, then the signed scale (sign * scale).
std::array<double, 4> frameTheta(const SpinFrame& f) {
  const Eigen::AngleAxisd aa(f.rotation);
  const Eigen::Vector3d r = aa.angle() * aa.axis();
  return {r.x(), r.y(), r.z(), f.sign * f.scale};
}

/// spin_measurement_frame fitted on the positions, when the pre-bounce spins are too poor to
/// show it (a short flight before the bounce fixes a spin to ~50 rad/s; the bounce, through
/// the friction law, sees it far better): the measured spin mapped by N = s R (3 angles and a
/// signed scale, shared by all trajectories) through the whole flight, the bounce included,
/// each spec with the drag level and the table height fitted too. Cross-validated against
/// the spins as measured, a scale alone (a C_M mismatch, `magnus`'s business) and
/// `spin_decay` (a decaying spin looks like a scale below 1): the frame is found only when
/// it is significant against the spins as measured AND significantly better, trajectory by
/// trajectory, than each of the other two (the same exact signed-rank test, α). Each fold
/// starts from the frame and the scale its training trajectories' pre-bounce spins give.
bool positionFrameTest(Context* c, const physics::Model& base, const AuditOptions& opt,
                       const std::vector<SpinPair>& pairs, const std::vector<double>& fold_scale,
                       const std::vector<SpinFrame>& fold_frame, Finding* finding) {
  ModelSpec ref;
  ref.base = base;
  ref.spin_known = true;
  ref.effects = {"drag", "table_offset"};
  const std::vector<ModelSpec> specs = {ref, ref.with("spin_scale"), ref.with("spin_decay"),
                                        ref.with("spin_measurement_frame")};
  std::vector<std::vector<std::vector<double>>> th0;
  for (size_t k = 0; k < specs.size(); ++k) {
    std::vector<std::vector<double>> th = sameForFolds(*c, specs[k].initialShared());
    for (int f = 0; f < c->folds; ++f) {
      std::vector<double>& t = th[static_cast<size_t>(f)];
      if (k == 1) t.back() = std::max(0.05, fold_scale[static_cast<size_t>(f)]);
      if (k == 3) {
        const std::array<double, 4> q = frameTheta(fold_frame[static_cast<size_t>(f)]);
        std::copy(q.begin(), q.end(), t.end() - 4);
      }
    }
    th0.push_back(th);
  }
  const std::vector<Latent> warm = startLatents(*c, ref, opt.threads);
  std::vector<CvOut> outs = cvMany(*c, specs, th0, warm, opt.threads);
  crossStart(*c, specs, &outs, opt.threads);
  std::vector<std::vector<double>> gains(specs.size());
  std::vector<CandidateScore> sc(specs.size());
  for (size_t k = 1; k < specs.size(); ++k)
    sc[k] = scoreAgainst(*c, outs[0], outs[k], specs[k].effects.back(),
                         effectSharedDim(specs[k].effects.back(), true), 0.0, opt, &gains[k]);
  auto pairedP = [&](size_t other) {
    std::vector<double> diff(gains[3].size());
    for (size_t i = 0; i < diff.size(); ++i) diff[i] = gains[3][i] - gains[other][i];
    return wilcoxonGreater(diff);
  };
  const double p_scale = pairedP(1), p_decay = pairedP(2);
  std::ostringstream os;
  os.precision(3);
  os << "spin frame on positions: held-out RMSE as measured " << mm(outs[0].rmse)
     << ", scale alone " << mm(outs[1].rmse) << ", spin_decay " << mm(outs[2].rmse)
     << ", frame " << mm(outs[3].rmse) << " (" << sc[3].improved << " of " << c->data.size()
     << " better, p " << sc[3].p_value << "); frame against scale p " << p_scale
     << ", against spin_decay p " << p_decay;
  if (opt.progress) opt.progress(os.str());
  if (!(sc[3].significant && p_scale < opt.alpha && p_decay < opt.alpha)) return false;
  // The frame on all trajectories, from fold 0's result.
  std::vector<int> all;
  for (size_t i = 0; i < c->data.size(); ++i) all.push_back(static_cast<int>(i));
  std::vector<double> th = outs[3].theta[0];
  std::vector<Latent> lat = outs[3].latent;
  fitJoint(specs[3], c->data, all, &lat, &th, c->sigma);
  const Eigen::Matrix3d nmat = specs[3].spinMap(th.data());
  const int fo = specs[3].offsetOf("spin_measurement_frame");
  const Eigen::Vector3d rv(th[static_cast<size_t>(fo)], th[static_cast<size_t>(fo + 1)],
                           th[static_cast<size_t>(fo + 2)]);
  const double s = th[static_cast<size_t>(fo + 3)];
  const Eigen::AngleAxisd aa(rv.norm(), rv.norm() > 1e-12 ? Eigen::Vector3d(rv.normalized())
                                                          : Eigen::Vector3d::UnitZ());
  for (auto& dd : c->data) dd.spin = nmat * dd.spin;
  double e_id = 0.0, e_n = 0.0;
  for (const SpinPair& q : pairs) {
    e_id += frameError(q, Eigen::Matrix3d::Identity());
    e_n += frameError(q, nmat);
  }
  const double np = static_cast<double>(std::max<size_t>(1, pairs.size()));
  finding->effect = "spin_measurement_frame";
  finding->stage = "spin";
  finding->p_value = sc[3].p_value;
  finding->parameters["spin_measurement_frame.angle_deg"] = aa.angle() * 180.0 / 3.14159265358979323846;
  finding->parameters["spin_measurement_frame.axis_x"] = aa.axis().x();
  finding->parameters["spin_measurement_frame.axis_y"] = aa.axis().y();
  finding->parameters["spin_measurement_frame.axis_z"] = aa.axis().z();
  finding->parameters["spin_measurement_frame.scale"] = std::abs(s);
  finding->parameters["spin_measurement_frame.sign"] = s < 0 ? -1.0 : 1.0;
  finding->parameters["spin_measurement_frame.spin_rms_before_rad_s"] = std::sqrt(e_id / np);
  finding->parameters["spin_measurement_frame.spin_rms_after_rad_s"] = std::sqrt(e_n / np);
  std::ostringstream ev;
  ev.precision(3);
  ev << "The measured spin columns are in another frame than the positions: fitted on the "
        "positions through the whole flight (bounce included), the spin mapped by a "
     << (s < 0 ? "sign convention (-1) and a " : "") << "rotation of "
     << aa.angle() * 180.0 / 3.14159265358979323846 << " deg (scale " << std::abs(s)
     << ") gives held-out RMSE " << mm(outs[3].rmse) << " against " << mm(outs[0].rmse)
     << " as measured (" << sc[3].improved << " of " << c->data.size()
     << " trajectories better, Wilcoxon p = " << sc[3].p_value << "), " << mm(outs[1].rmse)
     << " with a scale alone (p = " << p_scale << ") and " << mm(outs[2].rmse)
     << " with spin_decay (p = " << p_decay << "); the pre-bounce spins alone were too poor to "
        "show it (spin residual normal to the velocity "
     << std::sqrt(e_id / np) << " -> " << std::sqrt(e_n / np)
     << " rad/s). The measured spins are corrected by it (flight spin = N measured).";
  finding->evidence = ev.str();
  return true;
}

/// spin_measurement_frame: the spins the flights before the bounce imply against the
/// measured ones. A similarity (rotation or sign convention, and scale) must beat a scale
/// alone on held-out trajectories (a scale alone is a k_m mismatch: `magnus`). On a finding
/// the measured spins are corrected in `c`.
bool spinFrameTest(Context* c, const physics::Model& base, const AuditOptions& opt,
                   Finding* finding) {
  const Context p = preBounce(*c);
  if (static_cast<int>(p.data.size()) < 2 * p.folds) return false;
  ModelSpec fs;
  fs.base = base;
  fs.derivatives = opt.derivatives;
  fs.spin_known = false;
  fs.latent_spin = true;
  const std::vector<double> th = fs.initialShared();
  std::vector<SpinPair> pairs(p.data.size());
  parallelFor(static_cast<int>(p.data.size()), opt.threads, [&](int ii) {
    const size_t i = static_cast<size_t>(ii);
    const FitData& d = p.data[i];
    Latent best;
    double best_ssr = 1e300;
    // A weak prior at zero (σ 200 rad/s) pins the spin along the velocity, which the flight
    // does not show; fitted over a growing window from three starts (0, ± the measured spin).
    const double wprior = std::max(c->sigma, 1e-3) / 200.0;
    for (double start : {0.0, 1.0, -1.0}) {
      Latent x = initialLatent(fs, d);
      x.resize(9, 0.0);
      for (int k = 0; k < 3; ++k) x[static_cast<size_t>(6 + k)] = start * d.spin[k];
      for (size_t w = std::min<size_t>(8, d.size()); w < d.size();
           w = static_cast<size_t>(1.6 * static_cast<double>(w)))
        fitLatentWithSpinPrior(fs, th, d, w, Eigen::Vector3d::Zero(), wprior, &x);
      const double ssr =
          fitLatentWithSpinPrior(fs, th, d, d.size(), Eigen::Vector3d::Zero(), wprior, &x);
      if (ssr < best_ssr) {
        best_ssr = ssr;
        best = x;
      }
    }
    // The spin along the mean velocity moves nothing (constant aero: Magnus ω × v only) and
    // may run to its bound: compare what the flight sees, normal to the chord.
    const Eigen::Vector3d v = (d.p.back() - d.p.front()).normalized();
    pairs[i].measured = d.spin;
    pairs[i].flight = Eigen::Vector3d(best[6], best[7], best[8]);
    pairs[i].proj = Eigen::Matrix3d::Identity() - v * v.transpose();
  });
  // Held out: the frame and the scale from the other folds.
  const size_t n = pairs.size();
  std::vector<double> e_id(n), e_scale(n), e_full(n);
  std::vector<double> fold_scale(static_cast<size_t>(p.folds));
  std::vector<SpinFrame> fold_frame(static_cast<size_t>(p.folds));
  for (int f = 0; f < p.folds; ++f) {
    std::vector<int> train;
    for (size_t i = 0; i < n; ++i)
      if (p.fold_of[i] != f) train.push_back(static_cast<int>(i));
    double num = 0, den = 0;
    for (int i : train) {
      const SpinPair& q = pairs[static_cast<size_t>(i)];
      num += (q.proj * q.measured).dot(q.proj * q.flight);
      den += (q.proj * q.measured).squaredNorm();
    }
    // A scale alone is a k_m mismatch (magnus); a negative one is a sign convention (frame).
    const double s = den > 0 ? std::max(0.0, num / den) : 1.0;
    fold_scale[static_cast<size_t>(f)] = s;
    fold_frame[static_cast<size_t>(f)] = fitFrame(pairs, train);
    const Eigen::Matrix3d nf = fold_frame[static_cast<size_t>(f)].matrix();
    for (size_t i = 0; i < n; ++i) {
      if (p.fold_of[i] != f) continue;
      e_id[i] = frameError(pairs[i], Eigen::Matrix3d::Identity());
      e_scale[i] = frameError(pairs[i], s * Eigen::Matrix3d::Identity());
      e_full[i] = frameError(pairs[i], nf);
    }
  }
  std::vector<double> d;
  double s_scale = 0, s_full = 0, s_id = 0;
  for (size_t i = 0; i < n; ++i) {
    // The difference itself, not its log ratio: a frame error shows in proportion to the
    // spin, so the fast-spinning trajectories carry the evidence.
    d.push_back(e_scale[i] - e_full[i]);
    s_scale += e_scale[i];
    s_full += e_full[i];
    s_id += e_id[i];
  }
  const double pv = wilcoxonGreater(d);
  const double gain = 1.0 - std::sqrt(s_full / std::max(s_scale, 1e-300));
  if (opt.progress) {
    std::ostringstream os;
    os.precision(3);
    os << "spin frame: held-out spin residual rms identity " << std::sqrt(s_id / n) << ", scale "
       << std::sqrt(s_scale / n) << ", similarity " << std::sqrt(s_full / n)
       << " rad/s, Wilcoxon p " << pv;
    opt.progress(os.str());
  }
  if (!(pv < opt.alpha && gain >= opt.min_gain))
    return positionFrameTest(c, base, opt, pairs, fold_scale, fold_frame, finding);
  std::vector<int> all;
  for (size_t i = 0; i < n; ++i) all.push_back(static_cast<int>(i));
  const SpinFrame fr = fitFrame(pairs, all);
  const Eigen::AngleAxisd aa(fr.rotation);
  for (auto& dd : c->data) dd.spin = fr.matrix() * dd.spin;
  finding->effect = "spin_measurement_frame";
  finding->stage = "spin";
  finding->p_value = pv;
  finding->parameters["spin_measurement_frame.angle_deg"] = aa.angle() * 180.0 / 3.14159265358979323846;
  finding->parameters["spin_measurement_frame.axis_x"] = aa.axis().x();
  finding->parameters["spin_measurement_frame.axis_y"] = aa.axis().y();
  finding->parameters["spin_measurement_frame.axis_z"] = aa.axis().z();
  finding->parameters["spin_measurement_frame.scale"] = fr.scale;
  finding->parameters["spin_measurement_frame.sign"] = fr.sign;
  const double rms_id = std::sqrt(s_id / static_cast<double>(n));
  const double rms_full = std::sqrt(s_full / static_cast<double>(n));
  finding->parameters["spin_measurement_frame.spin_rms_before_rad_s"] = rms_id;
  finding->parameters["spin_measurement_frame.spin_rms_after_rad_s"] = rms_full;
  std::ostringstream os;
  os.precision(3);
  os << "The spins the flights before the bounce imply differ from the measured spin columns "
        "by a "
     << (fr.sign < 0 ? "sign convention (-1) and a " : "") << "rotation of "
     << aa.angle() * 180.0 / 3.14159265358979323846 << " deg (scale " << fr.scale
     << "): held-out spin residual (normal to the velocity) " << rms_id << " -> " << rms_full
     << " rad/s, against a scale alone " << std::sqrt(s_scale / static_cast<double>(n))
     << " rad/s (Wilcoxon p = " << pv << "); the measured spins are corrected by it "
        "(flight spin = N measured).";
  finding->evidence = os.str();
  return true;
}

const char* lawOf(const physics::Model& m) {
  switch (m.rebound.kind) {
    case rebound::ReboundKind::kChenLinear:
      return "per_axis_restitution";
    case rebound::ReboundKind::kZhangLinear:
      return "linear_001";
    default:
      return "sliding_rolling";
  }
}

}  // namespace

const std::vector<std::string>& vocabulary() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> n = sim::effectNames();
    n.push_back("rebound_law");
    n.push_back("spin_measurement_frame");
    return n;
  }();
  return v;
}

namespace {

/// One audit, its state shared by the steps runAudit() takes in order.
class AuditRun {
 public:
  explicit AuditRun(const AuditOptions& options) : opt(options) {
    vocab = opt.candidates.empty() ? vocabulary() : opt.candidates;
  }
  /// The trajectories long enough to judge, the noise level, the folds, the report's header.
  void readData(const std::vector<io::Trajectory>& trajectories, const physics::Model& base);
  /// 0. What the measured spin (or the flight before the bounce) supports.
  void weighSpinEvidence();
  /// 1. The current model, k-fold (with a spin frame found, first with the spins as measured).
  void fitCurrentModel();
  /// 2. Every rebound law of the family against the base's own.
  void tryReboundLaws();
  /// 3. One round of the greedy forward selection; false when it found nothing (stop).
  bool selectionRound(int round);
  /// 3b. A round without a significant candidate: the pairs of its best candidates jointly.
  bool pairStep(int round, const std::vector<std::string>& cands,
                const std::vector<ModelSpec>& specs, const std::vector<CvOut>& outs,
                const std::vector<std::vector<double>>& gains,
                std::vector<CandidateScore> scores);
  /// 4. The extended model on all trajectories, its parameters, the verdict.
  void fitExtendedModel(const physics::Model& base);
  AuditReport rep;

 private:
  void say(const std::string& s) const {
    if (opt.progress) opt.progress(s);
  }
  bool inVocab(const std::string& e) const {
    return std::find(vocab.begin(), vocab.end(), e) != vocab.end();
  }
  const AuditOptions& opt;
  std::vector<std::string> vocab;
  Context c;
  bool all_spin = true;
  ModelSpec cur;
  CvOut cv;
  StageErrors cur_err;
  Finding frame_finding;
  bool frame_found = false;
  std::vector<Eigen::Vector3d> raw_spin;
};

void AuditRun::readData(const std::vector<io::Trajectory>& trajectories,
                        const physics::Model& base) {
  c.folds = opt.folds;
  c.sigma = estimateNoise(trajectories);
  all_spin = true;
  for (const auto& tr : trajectories) {
    if (tr.size() < 12) continue;  // too short to tell a model from another
    FitData d;
    d.id = tr.id;
    d.t = tr.t;
    d.p = tr.p;
    d.spin = tr.spin;
    d.bounce_index = detectBounce(d.t, d.p, c.sigma);
    all_spin = all_spin && tr.has_spin;
    c.samples += static_cast<int>(d.size());
    c.data.push_back(std::move(d));
  }
  if (static_cast<int>(c.data.size()) < 2 * opt.folds)
    throw AuditError("the audit needs at least " + std::to_string(2 * opt.folds) +
                     " trajectories of 12 samples or more (got " +
                     std::to_string(c.data.size()) + ")");
  for (size_t i = 0; i < c.data.size(); ++i) c.fold_of.push_back(static_cast<int>(i) % c.folds);

  rep.noise_sigma_m = c.sigma;
  rep.samples = c.samples;
  rep.folds = c.folds;
  rep.spin_known = all_spin;
  for (const auto& d : c.data) rep.trajectory_ids.push_back(d.id);

  cur.base = base;
  cur.derivatives = opt.derivatives;
  // The model flight meets the net only where the data end at it: a recording goes on past
  // x = 0 only when the ball cleared the net, so the fit flies without it.
  cur.base.table.net = false;
  cur.spin_known = all_spin;
  rep.base_parameter_names = cur.sharedNames();
  say("audit of " + std::to_string(c.data.size()) + " trajectories (" +
      std::to_string(c.samples) + " samples, noise " + mm(c.sigma) + ")");
}

void AuditRun::weighSpinEvidence() {
  // 0. Spin evidence: what the flight before the bounce supports.
  if (all_spin) {
    std::vector<double> mag;
    for (const auto& d : c.data) mag.push_back(d.spin.norm());
    std::sort(mag.begin(), mag.end());
    const double med = mag[mag.size() / 2];
    const double floor = std::max(5.0, 3.0 * std::sqrt(3.0) * opt.spin_noise);
    rep.spin_supported = med > floor;
    std::ostringstream os;
    os.precision(3);
    os << "measured spin columns (stated noise " << opt.spin_noise << " rad/s per axis): median |w| "
       << med << " rad/s " << (rep.spin_supported ? "above" : "not above") << " " << floor
       << " rad/s";
    rep.spin_evidence = os.str();
    if (rep.spin_supported && inVocab("spin_measurement_frame")) {
      say("spin check: measured spin against the spin the flights imply");
      for (const auto& d : c.data) raw_spin.push_back(d.spin);
      frame_found = spinFrameTest(&c, cur.base, opt, &frame_finding);
    }
  } else {
    say("spin unknown: pre-bounce test of a latent spin");
    rep.spin_supported = latentSpinSupported(c, cur.base, opt, &rep);
    cur.latent_spin = rep.spin_supported;
  }
  rep.latent_spin = cur.latent_spin;
  say(rep.spin_evidence);
}

void AuditRun::fitCurrentModel() {
  // 1. The current model: per-trajectory initial state (and latent spin), shared
  // restitution, k-fold. With a spin frame found, first with the spins as measured.
  if (frame_found) {
    Context raw = c;
    for (size_t i = 0; i < raw.data.size(); ++i) raw.data[i].spin = raw_spin[i];
    const std::vector<Latent> w0 = startLatents(raw, cur, opt.threads);
    const CvOut cv_raw =
        cvMany(raw, {cur}, {sameForFolds(raw, cur.initialShared())}, w0, opt.threads)[0];
    rep.base = stageErrors(raw, cur, cv_raw, opt.threads, "base", &rep.residuals);
    rep.base_rmse_m = cv_raw.rmse;
    frame_finding.rmse_before_m = cv_raw.rmse;
    frame_finding.before = rep.base;
    cv = cvMany(c, {cur}, {sameForFolds(c, cur.initialShared())}, cv_raw.latent,
                opt.threads)[0];
    frame_finding.rmse_after_m = cv.rmse;
    frame_finding.after = stageErrors(c, cur, cv, opt.threads, "", nullptr);
    frame_finding.evidence += " Held-out position RMSE with the spins as measured " +
                              mm(cv_raw.rmse) + ", corrected " + mm(cv.rmse) + ".";
    rep.findings.push_back(frame_finding);
    say("found spin_measurement_frame: held-out RMSE " + mm(cv_raw.rmse) + " -> " + mm(cv.rmse));
  } else {
    const std::vector<Latent> w0 =
        startLatents(c, cur, opt.threads, [this](const std::string& s) { say(s); });
    cv = cvMany(c, {cur}, {sameForFolds(c, cur.initialShared())}, w0, opt.threads)[0];
    rep.base = stageErrors(c, cur, cv, opt.threads, "base", &rep.residuals);
    rep.base_rmse_m = cv.rmse;
  }
  say("current model: held-out RMSE " + mm(cv.rmse));
  cur_err = frame_found ? frame_finding.after : rep.base;
}

void AuditRun::tryReboundLaws() {
  // 2. The base's rebound law: every law of the family, each with its coefficients, the drag
  // level and the table height fitted, against the base's own law fitted the same way.
  if (inVocab("rebound_law")) {
    say("rebound law: " + std::to_string(lawNames().size()) + " laws x " +
        std::to_string(c.folds) + " folds");
    std::vector<ModelSpec> specs;
    std::vector<std::vector<std::vector<double>>> th0;
    const std::string own = lawOf(cur.base);
    size_t ref = 0;
    for (const auto& l : lawNames()) {
      ModelSpec s = cur;
      s.law = l;
      s.effects = {"drag", "table_offset"};
      if (l == own) ref = specs.size();
      specs.push_back(s);
      th0.push_back(sameForFolds(c, s.initialShared()));
    }
    std::vector<CvOut> outs = cvMany(c, specs, th0, cv.latent, opt.threads);
    crossStart(c, specs, &outs, opt.threads);
    int best = -1;
    for (size_t i = 0; i < specs.size(); ++i) {
      if (i == ref) continue;
      const double dk = specs[i].lawDim() - specs[ref].lawDim();
      CandidateScore s = scoreAgainst(c, outs[ref], outs[i], "rebound_law:" + specs[i].law,
                                      dk, 0.0, opt);
      if (s.significant &&
          (best < 0 || s.score > rep.law_candidates[static_cast<size_t>(best)].score))
        best = static_cast<int>(rep.law_candidates.size());
      rep.law_candidates.push_back(s);
    }
    if (best >= 0) {
      const std::string law = rep.law_candidates[static_cast<size_t>(best)].effect.substr(12);
      size_t si = 0;
      while (specs[si].law != law) ++si;
      Finding f;
      f.effect = "rebound_law";
      f.stage = "base";
      f.labels["law"] = law;
      f.labels["replaces"] = own;
      f.rmse_before_m = outs[ref].rmse;
      f.rmse_after_m = outs[si].rmse;
      f.p_value = rep.law_candidates[static_cast<size_t>(best)].p_value;
      f.before = cur_err;
      // The effect stage starts from the new law alone (drag and table are effects again).
      ModelSpec next = cur;
      next.law = law;
      std::vector<std::vector<double>> th(static_cast<size_t>(c.folds));
      for (int k = 0; k < c.folds; ++k)
        th[static_cast<size_t>(k)] = std::vector<double>(
            outs[si].theta[static_cast<size_t>(k)].begin(),
            outs[si].theta[static_cast<size_t>(k)].begin() + next.lawDim());
      cur = next;
      cv = cvMany(c, {cur}, {th}, outs[si].latent, opt.threads)[0];
      cur_err = stageErrors(c, cur, cv, opt.threads, "", nullptr);
      f.after = cur_err;
      std::ostringstream os;
      os.precision(3);
      os << "The " << law << " rebound law fits the bounces better than the base's " << own
         << " (each with its coefficients, the drag level and the table height fitted): "
            "held-out RMSE "
         << mm(f.rmse_before_m) << " -> " << mm(f.rmse_after_m) << " ("
         << rep.law_candidates[static_cast<size_t>(best)].improved << " of " << c.data.size()
         << " trajectories better, Wilcoxon p = " << f.p_value << "); the base with this law "
         << "alone: " << mm(cv.rmse) << ".";
      f.evidence = os.str();
      rep.findings.push_back(f);
      say("found rebound_law " + law + ": held-out RMSE " + mm(f.rmse_before_m) + " -> " +
          mm(f.rmse_after_m));
    }
  }
}

bool AuditRun::selectionRound(int round) {
  // 3. Greedy forward selection over the effects; spin effects only with spin support.
  std::vector<std::string> cands;
  for (const auto& e : vocab) {
    if (e == "rebound_law" || e == "spin_measurement_frame") continue;
    if (isSpinEffect(e) && !rep.spin_supported) continue;
    if (effectApplicable(cur, e)) cands.push_back(e);
  }
  if (cands.empty()) return false;
  say("round " + std::to_string(round + 1) + ": scoring " + std::to_string(cands.size()) +
      " candidates x " + std::to_string(c.folds) + " folds");
  std::vector<ModelSpec> specs;
  std::vector<std::vector<std::vector<double>>> th0;
  for (const auto& e : cands) {
    specs.push_back(cur.with(e));
    std::vector<std::vector<double>> th;
    for (int f = 0; f < c.folds; ++f)
      th.push_back(extendTheta(specs.back(), cv.theta[static_cast<size_t>(f)]));
    th0.push_back(th);
  }
  std::vector<CvOut> outs = cvMany(c, specs, th0, cv.latent, opt.threads);
  crossStart(c, specs, &outs, opt.threads, &cur, &cv);
  // Polish: the two best candidates by held-out SSR are fitted once more, starting from
  // their own results (a fit that started in a poor basin gets a second chance).
  {
    std::vector<size_t> order(cands.size());
    for (size_t ci = 0; ci < order.size(); ++ci) order[ci] = ci;
    auto total = [&](size_t ci) {
      double s = 0;
      for (double x : outs[ci].ssr) s += x;
      return s;
    };
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return total(a) < total(b); });
    order.resize(std::min<size_t>(2, order.size()));
    std::vector<CvOut> first;
    for (size_t ci : order) first.push_back(outs[ci]);
    parallelFor(static_cast<int>(order.size()) * c.folds, opt.threads, [&](int j) {
      const size_t k = static_cast<size_t>(j / c.folds);
      const int f = j % c.folds;
      cvFold(c, specs[order[k]], f, first[k].theta[static_cast<size_t>(f)], first[k].latent,
             &outs[order[k]]);
    });
    for (size_t k = 0; k < order.size(); ++k) {
      for (size_t i = 0; i < c.data.size(); ++i)
        if (first[k].ssr[i] < outs[order[k]].ssr[i]) {
          outs[order[k]].ssr[i] = first[k].ssr[i];
          outs[order[k]].latent[i] = first[k].latent[i];
        }
      outs[order[k]].rmse = pooledRmse(c, outs[order[k]].ssr);
    }
  }
  std::vector<CandidateScore> scores;
  std::vector<std::vector<double>> gains(cands.size());  // per trajectory, per candidate
  std::vector<int> dims(cands.size());                   // parameters each candidate adds
  int best = -1;
  for (size_t ci = 0; ci < cands.size(); ++ci) {
    const int k_shared = effectSharedDim(cands[ci], cur.spin_known);
    const int k_latent = effectLatentDim(cands[ci], cur.spin_known);
    dims[ci] = k_shared + k_latent;
    const CandidateScore s =
        scoreAgainst(c, cv, outs[ci], cands[ci], k_shared, k_latent, opt, &gains[ci]);
    if (s.significant && (best < 0 || s.score > scores[static_cast<size_t>(best)].score))
      best = static_cast<int>(scores.size());
    scores.push_back(s);
  }
  if (best < 0) {
    say("round " + std::to_string(round + 1) + ": no significant candidate");
    return pairStep(round, cands, specs, outs, gains, scores);
  }
  rep.rounds.push_back(scores);
  // Parsimony: a candidate with more parameters (wind: two) wins over a significant one
  // with fewer only if it is significantly better than it, trajectory by trajectory (the
  // same Wilcoxon test on the paired gains). Balls that all fly one way see a head wind as
  // more drag; without this rule the larger family took what the smaller one explains.
  {
    const size_t b0 = static_cast<size_t>(best);
    const std::vector<double>& db = gains[b0];
    int simpler = -1;
    for (size_t ci = 0; ci < cands.size(); ++ci) {
      if (!scores[ci].significant || dims[ci] >= dims[b0]) continue;
      std::vector<double> diff(db.size());
      for (size_t i = 0; i < db.size(); ++i) diff[i] = db[i] - gains[ci][i];
      if (wilcoxonGreater(diff) < opt.alpha) continue;  // the larger one is really better
      if (simpler < 0 || scores[ci].score > scores[static_cast<size_t>(simpler)].score)
        simpler = static_cast<int>(ci);
    }
    if (simpler >= 0) {
      say("round " + std::to_string(round + 1) + ": " + cands[b0] + " is not significantly " +
          "better than the simpler " + cands[static_cast<size_t>(simpler)] + "; kept the simpler");
      best = simpler;
    }
  }
  const size_t bi = static_cast<size_t>(best);
  Finding f;
  f.effect = cands[bi];
  f.rmse_before_m = cv.rmse;
  f.rmse_after_m = outs[bi].rmse;
  f.p_value = scores[bi].p_value;
  f.before = cur_err;
  cur = specs[bi];
  cv = outs[bi];
  cur_err = stageErrors(c, cur, cv, opt.threads, "", nullptr);
  f.after = cur_err;
  f.evidence = evidenceFor(f, scores[bi].improved, static_cast<int>(c.data.size()));
  say("found " + f.effect + ": held-out RMSE " + mm(f.rmse_before_m) + " -> " +
      mm(f.rmse_after_m));
  rep.findings.push_back(f);
  return true;
}

bool AuditRun::pairStep(int round, const std::vector<std::string>& cands,
                        const std::vector<ModelSpec>& specs, const std::vector<CvOut>& outs,
                        const std::vector<std::vector<double>>& gains,
                        std::vector<CandidateScore> scores) {
  // Two effects may both be needed while neither passes alone (world 40033: gravity_bias
  // p 0.004 and restitution_speed_dependence p 0.012 in its third round; each alone leaves
  // the other's residual, which the first then partly absorbs). Greedy one-at-a-time
  // selection stops there, so the pairs of the round's best candidates (by summed penalised
  // gain, those with a positive one) are fitted jointly. A pair is a finding when it is
  // significant against the current model at alpha n / M, M = n (n - 1) / 2 the pairs of
  // all n candidates of the round: Bonferroni over every pair that could have been tried
  // (so choosing the tried ones by the data costs nothing), with the pair family given the
  // error budget n alpha that the round's n single tests at alpha have (at most alpha per
  // pair, for n <= 3). It must pass the 3 % gain too, and each member must improve on the
  // other alone (the paired gains of the pair over the other member, summed > 0 and the
  // same test at pair_member_alpha: a check that neither is a passenger; the joint test
  // carries the finding). Both are named, the larger own gain first.
  const std::string tag = "round " + std::to_string(round + 1) + ": ";
  const size_t n = cands.size();
  std::vector<size_t> top;
  for (size_t ci = 0; ci < n; ++ci)
    if (scores[ci].score > 0) top.push_back(ci);
  std::sort(top.begin(), top.end(),
            [&](size_t a, size_t b) { return scores[a].score > scores[b].score; });
  if (top.size() > static_cast<size_t>(std::max(0, opt.pair_candidates)))
    top.resize(static_cast<size_t>(std::max(0, opt.pair_candidates)));
  struct Pair {
    size_t a, b;  ///< a: the larger own gain
  };
  std::vector<Pair> pairs;
  std::vector<ModelSpec> pspecs;
  for (size_t i = 0; i < top.size(); ++i)
    for (size_t j = i + 1; j < top.size(); ++j) {
      if (!effectApplicable(specs[top[i]], cands[top[j]])) continue;
      pairs.push_back({top[i], top[j]});
      pspecs.push_back(specs[top[i]].with(cands[top[j]]));
    }
  if (pairs.empty()) {
    rep.rounds.push_back(scores);
    return false;
  }
  const double family = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1);
  AuditOptions po = opt;
  po.alpha = opt.alpha * std::min(1.0, static_cast<double>(n) / family);  // never above alpha
  {
    std::ostringstream os;
    os.precision(3);
    os << tag << "no single candidate; " << pairs.size() << " pairs of its best " << top.size()
       << " jointly (alpha x " << n << " / " << family << " = " << po.alpha << ")";
    say(os.str());
  }
  auto total = [](const CvOut& o) {
    double s = 0;
    for (double x : o.ssr) s += x;
    return s;
  };
  // Each pair starts nested in the member that fits better: its fitted θ per fold and its
  // held-out latents, the other member's parameters at their initial values (so the joint
  // fit starts where that member ended; both members' fitted values together started the
  // pair wind + drag of world 50010 in a basin worse than either alone).
  std::vector<CvOut> pouts(pairs.size(), emptyCv(c));
  parallelFor(static_cast<int>(pairs.size()) * c.folds, opt.threads, [&](int j) {
    const size_t k = static_cast<size_t>(j / c.folds);
    const size_t f = static_cast<size_t>(j % c.folds);
    const Pair& pr = pairs[k];
    const ModelSpec& ps = pspecs[k];
    const bool from_a = total(outs[pr.a]) <= total(outs[pr.b]);
    const size_t m = from_a ? pr.a : pr.b;  // the member it starts in
    std::vector<double> th = extendTheta(ps, outs[pr.a].theta[f]);
    if (!from_a) {
      // θ = current, then a's, then b's: the current's and b's from b's fit, a's initial.
      const std::vector<double> init = ps.initialShared();
      const std::vector<double>& tb = outs[pr.b].theta[f];
      th = init;
      for (int q = 0; q < cur.sharedDim() && static_cast<size_t>(q) < tb.size(); ++q)
        th[static_cast<size_t>(q)] = tb[static_cast<size_t>(q)];
      const std::string& eb = cands[pr.b];
      const int ob = ps.offsetOf(eb), sb = specs[pr.b].offsetOf(eb);
      for (int q = 0; q < effectSharedDim(eb, cur.spin_known); ++q)
        if (ob >= 0 && sb >= 0 && static_cast<size_t>(sb + q) < tb.size())
          th[static_cast<size_t>(ob + q)] = tb[static_cast<size_t>(sb + q)];
    }
    cvFold(c, ps, static_cast<int>(f), th, outs[m].latent, &pouts[k]);
  });
  for (auto& o : pouts) o.rmse = pooledRmse(c, o.ssr);
  {
    // Cross-started against copies of the reference and the members (only the pairs' fits
    // are kept: the single candidates stay as scored).
    CvOut ref = cv;
    std::vector<CvOut> member_copy;
    std::vector<size_t> members;
    for (const Pair& pr : pairs)
      for (size_t m : {pr.a, pr.b})
        if (std::find(members.begin(), members.end(), m) == members.end()) members.push_back(m);
    for (size_t m : members) member_copy.push_back(outs[m]);
    std::vector<const ModelSpec*> cs = {&cur};
    std::vector<CvOut*> co = {&ref};
    for (size_t q = 0; q < members.size(); ++q) {
      cs.push_back(&specs[members[q]]);
      co.push_back(&member_copy[q]);
    }
    for (size_t k = 0; k < pairs.size(); ++k) {
      cs.push_back(&pspecs[k]);
      co.push_back(&pouts[k]);
    }
    crossStart(c, cs, co, opt.threads);
  }
  int best = -1;
  std::vector<double> p_given(2 * pairs.size(), 1.0);
  for (size_t k = 0; k < pairs.size(); ++k) {
    const Pair& pr = pairs[k];
    const std::string& ea = cands[pr.a];
    const std::string& eb = cands[pr.b];
    const double ks = effectSharedDim(ea, cur.spin_known) + effectSharedDim(eb, cur.spin_known);
    const double kl = effectLatentDim(ea, cur.spin_known) + effectLatentDim(eb, cur.spin_known);
    std::vector<double> pg;
    CandidateScore s = scoreAgainst(c, cv, pouts[k], ea + "+" + eb, ks, kl, po, &pg);
    // Each member given the other: the pair's gains over the other member's alone.
    std::vector<double> da(pg.size()), db(pg.size());
    double sa = 0, sb = 0;
    for (size_t i = 0; i < pg.size(); ++i) {
      da[i] = pg[i] - gains[pr.b][i];
      db[i] = pg[i] - gains[pr.a][i];
      sa += da[i];
      sb += db[i];
    }
    p_given[2 * k] = sa > 0 ? wilcoxonGreater(da) : 1.0;
    p_given[2 * k + 1] = sb > 0 ? wilcoxonGreater(db) : 1.0;
    const bool both =
        p_given[2 * k] < opt.pair_member_alpha && p_given[2 * k + 1] < opt.pair_member_alpha;
    std::ostringstream os;
    os.precision(3);
    os << tag << "pair " << s.effect << ": held-out RMSE " << mm(cv.rmse) << " -> "
       << mm(pouts[k].rmse) << ", " << s.improved << " of " << c.data.size()
       << " better, p " << s.p_value << " (threshold " << po.alpha << "); " << ea
       << " given " << eb << " p " << p_given[2 * k] << ", " << eb << " given " << ea << " p "
       << p_given[2 * k + 1] << (s.significant && both ? " *" : "");
    say(os.str());
    s.significant = s.significant && both;
    if (s.significant && (best < 0 || s.score > scores[n + static_cast<size_t>(best)].score))
      best = static_cast<int>(k);
    scores.push_back(s);
  }
  rep.rounds.push_back(scores);
  if (best < 0) {
    say(tag + "no significant pair");
    return false;
  }
  const size_t k = static_cast<size_t>(best);
  const Pair& pr = pairs[k];
  const CandidateScore& ps = scores[n + k];
  const std::string& ea = cands[pr.a];
  const std::string& eb = cands[pr.b];
  std::ostringstream joint;
  joint.precision(3);
  joint << " Named jointly with " << "%s" << ": neither " << ea << " (p " << scores[pr.a].p_value
        << ") nor " << eb << " (p " << scores[pr.b].p_value << ") was significant alone; "
        << "together held-out RMSE " << mm(cv.rmse) << " -> " << mm(pouts[k].rmse) << " ("
        << ps.improved << " of " << c.data.size() << " trajectories better, Wilcoxon p = "
        << ps.p_value << " < " << po.alpha << " = alpha x " << n << " / " << family
        << ", the pairs of this round's candidates), " << ea << " given " << eb << " p = "
        << p_given[2 * k] << ", " << eb << " given " << ea << " p = " << p_given[2 * k + 1]
        << ".";
  auto jointText = [&](const std::string& other) {
    std::string t = joint.str();
    t.replace(t.find("%s"), 2, other);
    return t;
  };
  Finding f1;
  f1.effect = ea;
  f1.labels["jointly_with"] = eb;
  f1.rmse_before_m = cv.rmse;
  f1.rmse_after_m = outs[pr.a].rmse;
  f1.p_value = ps.p_value;
  f1.before = cur_err;
  f1.after = stageErrors(c, specs[pr.a], outs[pr.a], opt.threads, "", nullptr);
  f1.evidence = evidenceFor(f1, scores[pr.a].improved, static_cast<int>(c.data.size())) +
                jointText(eb);
  Finding f2;
  f2.effect = eb;
  f2.labels["jointly_with"] = ea;
  f2.rmse_before_m = outs[pr.a].rmse;
  f2.rmse_after_m = pouts[k].rmse;
  f2.p_value = ps.p_value;
  f2.before = f1.after;
  cur = pspecs[k];
  cv = pouts[k];
  cur_err = stageErrors(c, cur, cv, opt.threads, "", nullptr);
  f2.after = cur_err;
  f2.evidence = evidenceFor(f2, ps.improved, static_cast<int>(c.data.size())) + jointText(ea);
  say("found " + ea + " and " + eb + " jointly: held-out RMSE " + mm(f1.rmse_before_m) +
      " -> " + mm(f2.rmse_after_m));
  rep.findings.push_back(f1);
  rep.findings.push_back(f2);
  return true;
}

void AuditRun::fitExtendedModel(const physics::Model& base) {
  // 4. The extended model: shared parameters on all trajectories.
  say("fitting the extended model on all trajectories");
  std::vector<double> theta = cv.theta[0];
  {
    std::vector<int> all;
    for (size_t i = 0; i < c.data.size(); ++i) all.push_back(static_cast<int>(i));
    std::vector<Latent> lat = cv.latent;
    fitJoint(cur, c.data, all, &lat, &theta, c.sigma);
  }
  rep.final_theta = theta;
  rep.final_parameter_names = cur.sharedNames();
  rep.rebound_law = cur.law;
  for (auto& f : rep.findings) {
    if (f.effect == "rebound_law") {
      for (int k = 0; k < cur.lawDim(); ++k)
        f.parameters[rep.final_parameter_names[static_cast<size_t>(k)]] =
            theta[static_cast<size_t>(k)];
      continue;
    }
    if (f.stage != "effect") continue;
    const int off = cur.offsetOf(f.effect);
    if (off < 0) continue;
    for (int k = 0; k < effectSharedDim(f.effect, cur.spin_known); ++k)
      f.parameters[rep.final_parameter_names[static_cast<size_t>(off + k)]] =
          theta[static_cast<size_t>(off + k)];
  }
  rep.final_model = cur.model(theta.data());
  rep.final_model.table.net = base.table.net;
  rep.final_model.name = base.name + "+audit";
  rep.final_errors = stageErrors(c, cur, cv, opt.threads, "final", &rep.residuals);
  rep.final_rmse_m = cv.rmse;

  // Verdict: structure left when the residuals are well above the noise or not white.
  const double ratio = rep.final_rmse_m / std::max(std::sqrt(3.0) * c.sigma, 1e-12);
  const bool structure = ratio > opt.structure_ratio || rep.final_errors.rho1 > opt.structure_rho;
  std::ostringstream why;
  why.precision(3);
  why << "held-out RMSE " << mm(rep.final_rmse_m) << " = " << ratio
      << " x the noise level (sqrt(3) sigma, sigma = " << mm(c.sigma)
      << " from third differences); lag-1 residual autocorrelation " << rep.final_errors.rho1
      << " (limits " << opt.structure_ratio << " and " << opt.structure_rho << ")";
  if (structure) {
    rep.verdict = "unexplained";
    rep.verdict_reason = "structure remains that no candidate explains: " + why.str();
  } else if (rep.findings.empty()) {
    rep.verdict = "none";
    rep.verdict_reason = "the current model explains the data to the noise level: " + why.str();
  } else {
    rep.verdict = "explained";
    rep.verdict_reason = "the extended model explains the data to the noise level: " + why.str();
  }
}

}  // namespace

AuditReport runAudit(const std::vector<io::Trajectory>& trajectories, const physics::Model& base,
                     const AuditOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::string err = physics::validate(base);
  if (!err.empty()) throw AuditError("base model: " + err);
  if (opt.folds < 2) throw AuditError("folds must be >= 2");
  AuditRun run(opt);
  run.readData(trajectories, base);
  run.weighSpinEvidence();
  run.fitCurrentModel();
  run.tryReboundLaws();
  for (int round = 0; round < opt.max_findings; ++round)
    if (!run.selectionRound(round)) break;
  run.fitExtendedModel(base);
  AuditReport& rep = run.rep;
  rep.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (opt.progress) opt.progress("verdict " + rep.verdict + " (" + std::to_string(rep.seconds) + " s)");
  return rep;
}

}  // namespace audit
}  // namespace topspin
