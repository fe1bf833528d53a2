#include "topspin/eval/accuracy_common.h"

#include <algorithm>

#include "topspin/estimation/methods.h"
#include "topspin/estimation/polynomial_fit.h"

namespace topspin {
namespace eval {
namespace accuracy {

const char* const kMethodNames[kMethods] = {"no spin", "Chen 000",       "Nakashima 002",
                                            "ours",    "ours true spin", "EKF true spin"};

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
  return c;
}

estimation::SpinEvidenceConfig evidenceConfig(const Settings& settings) {
  estimation::SpinEvidenceConfig c;
  if (!settings.spin_evidence) c.chi2_threshold = -1e300;  // every free spin kept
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
      ekf(m, ekfConfig(settings)) {
  ekf.setSpin(w, Eigen::Matrix3d::Zero());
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
    case kOurs:
      return obs.size() >= 5 ? ours.fit(obs) : e;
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
