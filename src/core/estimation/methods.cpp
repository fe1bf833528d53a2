#include "topspin/estimation/methods.h"

#include "topspin/estimation/ekf.h"
#include "topspin/estimation/flight_dynamics.h"
#include "topspin/estimation/nakashima.h"
#include "topspin/estimation/polynomial_fit.h"
#include "topspin/estimation/spin_evidence.h"
#include "topspin/estimation/trajectory_fit.h"

namespace topspin {
namespace estimation {

const char* toString(Method m) {
  switch (m) {
    case Method::kOurs:
      return "ours";
    case Method::kEkf:
      return "ekf";
    case Method::kChen:
      return "chen";
    case Method::kNakashima:
      return "nakashima";
  }
  return "?";
}

const char* toString(SpinSource s) {
  switch (s) {
    case SpinSource::kNone:
      return "none";
    case SpinSource::kGiven:
      return "given";
    case SpinSource::kEstimate:
      return "estimate";
  }
  return "?";
}

bool parseMethod(const std::string& s, Method* m) {
  for (Method k : {Method::kOurs, Method::kEkf, Method::kChen, Method::kNakashima})
    if (s == toString(k)) {
      *m = k;
      return true;
    }
  return false;
}

bool parseSpinSource(const std::string& s, SpinSource* out) {
  for (SpinSource k : {SpinSource::kNone, SpinSource::kGiven, SpinSource::kEstimate})
    if (s == toString(k)) {
      *out = k;
      return true;
    }
  return false;
}

size_t minimumSamples(const MethodOptions& o) {
  switch (o.method) {
    case Method::kOurs:
      return o.spin == SpinSource::kEstimate ? 5 : 3;
    case Method::kEkf:
      return 3;
    case Method::kChen:
      return 5;
    case Method::kNakashima:
      return 5;
  }
  return 5;
}

TrajectoryEstimate estimateWith(const Observations& obs, const physics::Model& model,
                                const MethodOptions& o) {
  TrajectoryEstimate e;
  const std::string bad = obs.validate();
  if (!bad.empty()) {
    e.message = bad;
    return e;
  }
  if (obs.size() < minimumSamples(o)) {
    e.message = "needs at least " + std::to_string(minimumSamples(o)) + " samples, has " +
                std::to_string(obs.size());
    return e;
  }
  const Eigen::Vector3d fixed =
      o.spin == SpinSource::kGiven ? o.given_spin : Eigen::Vector3d::Zero();
  switch (o.method) {
    case Method::kOurs: {
      TrajectoryFitConfig cfg;
      cfg.noise_sigma = o.noise_sigma;
      cfg.estimate_spin = o.spin == SpinSource::kEstimate;
      cfg.spin_prior = fixed;
      if (o.use_spin_prior && cfg.estimate_spin) {
        cfg.spin_prior = o.spin_prior_mean;
        cfg.spin_prior_full = true;
        cfg.spin_prior_covariance = o.spin_prior_covariance;
      }
      if (cfg.estimate_spin && o.spin_evidence) {
        SpinEvidenceConfig ev;
        ev.rule = o.spin_rule;
        ev.null_at_zero = o.spin_null_at_zero;
        return fitTrajectoryWithSpinEvidence(obs, model, cfg, ev);
      }
      return fitTrajectory(obs, model, cfg);
    }
    case Method::kEkf: {
      EkfConfig cfg;
      cfg.spin_as_state = o.spin == SpinSource::kEstimate;
      BallEkf ekf(model, cfg);
      ekf.setSpin(fixed, Eigen::Matrix3d::Zero());
      const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * o.noise_sigma * o.noise_sigma;
      int restarts = 0;
      for (size_t i = 0; i < obs.size(); ++i)
        if (ekf.addObservation(obs.t[i], obs.p[i], R) == UpdateResult::kRestarted) ++restarts;
      e.state = ekf.state();
      e.cov = ekf.covariance();
      if (e.state.t < obs.t.back()) {  // the last observations were gated: carry the state
        Matrix9 F;
        const State9 x = flowWithBounces(model, dynamicsConstants(model.flight),
                                         toState9(e.state), obs.t.back() - e.state.t, 0.005, &F);
        e.state = fromState9(x, obs.t.back());
        e.cov = F * e.cov * F.transpose();
      }
      e.has_cov = true;
      e.ok = ekf.initialized() && restarts == 0;
      if (!e.ok) e.message = "the filter restarted (observations inconsistent with the model)";
      return e;
    }
    case Method::kChen:
      e = chenEstimate(obs, model);
      break;
    case Method::kNakashima:
      e = nakashimaEstimate(obs, model);
      break;
  }
  if (e.ok && o.spin != SpinSource::kEstimate) e.state.w = fixed;
  return e;
}

}  // namespace estimation
}  // namespace topspin
