#include "topspin/eval/accuracy_common.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "topspin/estimation/methods.h"
#include "topspin/estimation/polynomial_fit.h"

namespace topspin {
namespace eval {
namespace accuracy {

const char* const kMethodNames[kMethods] = {"no spin", "Chen 000",       "Nakashima 002",
                                            "ours",    "ours true spin", "EKF true spin"};

double SpinNees::median() const {
  if (values.empty()) return 0.0;
  std::vector<double> v = values;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double SpinNees::fractionWithin95() const {
  if (values.empty()) return 0.0;
  const double q95 = 7.815;  // χ²(3) 95 % quantile
  return static_cast<double>(std::count_if(values.begin(), values.end(),
                                           [&](double q) { return q <= q95; })) /
         static_cast<double>(values.size());
}

void chiSquareMeanBounds(int dof, size_t samples, double* lo, double* hi) {
  const double n = static_cast<double>(std::max<size_t>(samples, 1));
  const double k = static_cast<double>(dof) * n;
  const double a = 2.0 / (9.0 * k), z = 1.959964;  // z: the two-sided 95 % normal quantile
  *lo = k * std::pow(1.0 - a - z * std::sqrt(a), 3) / n;
  *hi = k * std::pow(1.0 - a + z * std::sqrt(a), 3) / n;
}

Eigen::Matrix3d randomAxisPopulation(double lo, double hi) {
  const double m2 = hi > lo ? (hi * hi * hi - lo * lo * lo) / (3.0 * (hi - lo)) : lo * lo;
  return Eigen::Matrix3d::Identity() * m2 / 3.0;
}

Eigen::Matrix3d flownPopulation(sim::ShotConfig config, const physics::Model& model, int shots,
                                std::uint64_t seed, bool need_bounce) {
  config.shots = shots;
  config.seed = seed;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  int n = 0;
  for (const physics::BallState& s : sim::generateShots(config, model)) {
    const sim::ShotTruth truth = sim::flyShot("p", s, model);
    if (!truth.has_hit || (need_bounce && !truth.has_bounce)) continue;
    m += s.w * s.w.transpose();
    ++n;
  }
  return n ? Eigen::Matrix3d(m / n) : randomAxisPopulation(config.spin_min, config.spin_max);
}

estimation::Observations measureShot(const sim::ShotTruth& truth, const physics::Model& model,
                                     double rate, double sigma, std::mt19937_64& rng,
                                     double t_end) {
  physics::Propagator prop(model);
  std::vector<double> times;
  for (double t = truth.initial.t; t <= t_end; t += 1.0 / rate) times.push_back(t);
  const auto states = prop.statesAt(truth.initial, times, 0.001);
  std::normal_distribution<double> n(0.0, sigma);
  estimation::Observations o;
  for (size_t i = 0; i < times.size(); ++i) {
    o.t.push_back(times[i]);
    o.p.push_back(states[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  return o;
}

estimation::Prediction predictFrom(const physics::Model& model, const physics::BallState& s,
                                   bool to_table_height) {
  estimation::PredictionRequest req;
  req.with_covariance = false;
  req.integration_dt = 0.005;
  req.horizon = 2.0;
  req.plane.enabled = !to_table_height;
  return estimation::predict(model, s, estimation::StateCovariance::Zero(), req);
}

namespace {

estimation::TrajectoryFitConfig fitConfig(double sigma, bool spin, const Eigen::Vector3d& given,
                                          const Settings& settings) {
  estimation::TrajectoryFitConfig c;
  c.noise_sigma = sigma;
  c.estimate_spin = spin;
  if (!spin) c.spin_prior = given;
  if (settings.spin_prior_sigma > 0) c.spin_prior_sigma = settings.spin_prior_sigma;
  c.spin_population_given = settings.world_population && settings.population_given;
  c.spin_population = settings.spin_population;
  return c;
}

estimation::SpinEvidenceConfig evidenceConfig(const Settings& settings) {
  estimation::SpinEvidenceConfig c;
  c.rule = settings.spin_evidence ? settings.spin_rule : estimation::SpinRule::kFree;
  return c;
}

estimation::EkfConfig ekfConfig(const Settings& settings) {
  estimation::EkfConfig c;
  if (settings.ekf_accel_noise > 0) c.accel_noise = settings.ekf_accel_noise;
  return c;
}

}  // namespace

Online::Online(const physics::Model& m, const Eigen::Vector3d& w, double s,
               const Settings& settings)
    : model(m), true_spin(w), sigma(s),
      ours(m, fitConfig(s, true, Eigen::Vector3d::Zero(), settings), evidenceConfig(settings)),
      ours_true_spin(m, fitConfig(s, false, w, settings)),
      nospin(m, fitConfig(s, false, Eigen::Vector3d::Zero(), settings)), nakashima(m),
      ekf(m, ekfConfig(settings)), nees(settings.nees) {
  ekf.setSpin(w, Eigen::Matrix3d::Zero());
  if (settings.population_given)
    population_pinv = settings.spin_population.completeOrthogonalDecomposition().pseudoInverse();
}

void Online::add(double t, const Eigen::Vector3d& p) {
  obs.t.push_back(t);
  obs.p.push_back(p);
  nakashima.addObservation(t, p);
  ekf.addObservation(t, p, Eigen::Matrix3d::Identity() * sigma * sigma);
}

estimation::TrajectoryEstimate Online::estimate(int m) {
  estimation::TrajectoryEstimate e;
  switch (m) {
    case kNoSpin:
      return obs.size() >= 3 ? nospin.fit(obs) : e;
    case kOurs: {
      if (obs.size() < 5) return e;
      e = ours.fit(obs);
      if (nees && e.ok && e.has_cov) {
        const Eigen::Matrix3d P = e.cov.bottomRightCorner<3, 3>();
        Eigen::Vector3d w = true_spin;  // the true spin at the estimate's time
        for (const physics::Event& ev : events)
          if (ev.type == physics::EventType::kTableBounce && ev.after.t <= e.state.t)
            w = ev.after.w;
        const Eigen::Vector3d d = e.state.w - w;
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(P);
        const double q = d.dot(ldlt.solve(d));
        // The plane ⊥ the velocity: an orthonormal basis B (3x2).
        const Eigen::Vector3d u = e.state.v.normalized();
        Eigen::Vector3d a = u.cross(Eigen::Vector3d::UnitZ());
        if (a.norm() < 1e-6) a = u.cross(Eigen::Vector3d::UnitX());
        a.normalize();
        Eigen::Matrix<double, 3, 2> B;
        B << a, u.cross(a);
        const Eigen::Matrix2d P2 = B.transpose() * P * B;
        const Eigen::Vector2d d2 = B.transpose() * d;
        const double q2 = d2.dot(P2.ldlt().solve(d2));
        if (ldlt.info() == Eigen::Success && std::isfinite(q) && std::isfinite(q2)) {
          nees->sum += q;
          nees->sum_seen += q2;
          nees->values.push_back(q);
          nees->sum_truth += w.dot(population_pinv * w);
          ++nees->estimates;
          if (!counted) ++nees->shots;
          counted = true;
        }
      }
      return e;
    }
    case kOursTrueSpin:
      return obs.size() >= 3 ? ours_true_spin.fit(obs) : e;
    case kChen: {
      const size_t n = obs.size(), w = std::min<size_t>(n, 25);
      estimation::Observations tail;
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

}  // namespace accuracy
}  // namespace eval
}  // namespace topspin
