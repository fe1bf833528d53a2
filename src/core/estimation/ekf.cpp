#include "topspin/estimation/ekf.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <vector>

#include <Eigen/Cholesky>

#include "topspin/estimation/bounce_hypothesis.h"
#include "topspin/estimation/ekf_step.h"

namespace topspin {
namespace estimation {

const char* toString(UpdateResult r) {
  switch (r) {
    case UpdateResult::kInitialized:
      return "initialized";
    case UpdateResult::kAccepted:
      return "accepted";
    case UpdateResult::kGated:
      return "gated";
    case UpdateResult::kBounce:
      return "bounce";
    case UpdateResult::kRestarted:
      return "restarted";
    case UpdateResult::kInvalid:
      return "invalid";
    case UpdateResult::kHypothesis:
      return "bounce hypothesis";
  }
  return "?";
}

namespace {

/// Upper bound of the observation buffer kept for re-filtering (001 section V.A) [samples].
constexpr size_t kMaxReplay = 2000;
/// Upper bound of the snapshots kept for bounce hypotheses [-].
constexpr size_t kMaxHistory = 64;

}  // namespace

struct BallEkf::Impl {
  EkfModel m;
  const EkfConfig& config;
  bool initialized = false;
  EkfPoint f;  // t, x̂, P
  SpinInput spin;
  int trajectory_id = 0;
  int bounces = 0;
  int rejections = 0;
  double nis = 0.0;
  std::vector<EkfObservation> flight;  // observations of the current flight (re-filtering)
  std::deque<EkfSnapshot> history;     // accepted updates of the last hypothesis_window
  EkfCounters counters;

  Impl(const physics::Model& model, const EkfConfig& cfg) : m(model, cfg), config(m.config) {}

  void start(double t0, const Eigen::Vector3d& z, const Eigen::Matrix3d& R) {
    initialized = true;
    f.t = t0;
    StateVector& x = f.x;
    StateCovariance& P = f.P;
    x.setZero();
    x.segment<3>(kPx) = z;
    P.setZero();
    P.block<3, 3>(kPx, kPx) = R;
    P.block<3, 3>(kVx, kVx) =
        Eigen::Matrix3d::Identity() * config.init_velocity_sigma * config.init_velocity_sigma;
    x.segment<3>(kWx) = spin.w;
    if (config.spin_as_state) {
      P.block<3, 3>(kWx, kWx) =
          Eigen::Matrix3d::Identity() * config.init_spin_sigma * config.init_spin_sigma;
    } else {
      P.block<3, 3>(kWx, kWx) = spin.cov;
    }
    bounces = 0;
    rejections = 0;
    nis = 0.0;
    history.clear();
    remember();
  }

  /// Keeps the current point for bounce hypotheses (the last hypothesis_window of them).
  void remember() {
    EkfSnapshot s;
    s.point = f;
    s.bounces = bounces;
    s.nis = nis;
    history.push_back(s);
    while (history.size() > 1 && (history.size() > kMaxHistory ||
                                  f.t - history.front().point.t > config.hypothesis_window + 0.05))
      history.pop_front();
  }

  /// The gated observations since the last accepted update may be a bounce the prediction got
  /// wrong (bounce_hypothesis.h): true when a hypothesis now holds the filter.
  /// `alternative`: the observation was accepted without a bounce; a hypothesis must then beat
  /// that path by hypothesis_margin.
  bool tryHypothesis(double t_obs, bool live, bool alternative) {
    if (!config.bounce_hypotheses) return false;
    if (!alternative && rejections + 1 < config.hypothesis_min_gated) return false;
    const std::vector<EkfSnapshot> recent(history.begin(), history.end());
    if (!nearBounce(m, recent, t_obs)) return false;
    // Observations of the window up to t_obs (a replay holds later ones too).
    auto hi = std::upper_bound(flight.begin(), flight.end(), t_obs,
                               [](double t, const EkfObservation& o) { return t < o.t; });
    auto lo = hi;
    const double t_from = t_obs - config.hypothesis_window - 0.05;
    while (lo != flight.begin() && (lo - 1)->t > t_from) --lo;
    if (hi == flight.begin() || (hi - 1)->t != t_obs) return false;
    const std::vector<EkfObservation> obs(lo, hi);
    if (live) ++counters.hypothesis_searches;
    const BounceHypothesis h = searchBounceHypotheses(m, spin, recent, obs);
    if (!h.accepted || h.snapshots.empty()) return false;
    if (alternative && !(h.cost + config.hypothesis_margin < h.baseline)) return false;
    history.resize(h.anchor + 1);
    for (const EkfSnapshot& s : h.snapshots) history.push_back(s);
    f = h.snapshots.back().point;
    bounces = h.snapshots.back().bounces;
    nis = h.snapshots.back().nis;
    rejections = 0;
    if (live) ++counters.bounces_by_hypothesis;
    return true;
  }

  UpdateResult add(double t_obs, const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                   bool record) {
    auto restart = [&](UpdateResult result) {
      if (initialized) ++trajectory_id;
      start(t_obs, z, R);
      // A replay keeps the flight it replays (refilter() restores it at the end).
      if (record) {
        flight.clear();
        flight.push_back({t_obs, z, R});
      }
      return result;
    };
    if (record) ++counters.observations;
    if (!initialized) return restart(UpdateResult::kInitialized);
    if (t_obs - f.t > config.max_gap) {
      if (record) ++counters.restarts_gap;
      return restart(UpdateResult::kRestarted);
    }
    const EkfPoint saved = f;
    const bool bounced = predictStep(m, spin, t_obs, true, &f);
    const double d2 = updateStep(m, z, R, true, &f);
    if (record) {
      // Every valid observation is kept, gated ones included: a re-filter with a new spin
      // judges them again.
      if (flight.size() >= kMaxReplay) flight.erase(flight.begin());
      flight.push_back({t_obs, z, R});
    }
    if (d2 < 0.0) {
      // Gated: the observation is not used; the filter keeps its earlier estimate, unless a
      // bounce hypothesis explains it and the ones gated before it.
      f = saved;
      if (tryHypothesis(t_obs, record, false)) return UpdateResult::kHypothesis;
      if (record) ++counters.gated;
      if (++rejections >= config.max_consecutive_rejections) {
        if (record) ++counters.restarts_rejected;
        return restart(UpdateResult::kRestarted);
      }
      return UpdateResult::kGated;
    }
    if (bounced) {
      ++bounces;
      if (record) ++counters.bounces_predicted;
    }
    rejections = 0;
    nis = d2;
    remember();
    if (!bounced && d2 > config.hypothesis_nis && tryHypothesis(t_obs, record, true))
      return UpdateResult::kHypothesis;
    return bounced ? UpdateResult::kBounce : UpdateResult::kAccepted;
  }

  /// Re-filters the current flight from its first observation (001 section V.A).
  void refilter() {
    if (flight.empty()) return;
    const std::vector<EkfObservation> obs = flight;
    const int id = trajectory_id;
    start(obs.front().t, obs.front().z, obs.front().R);
    for (size_t i = 1; i < obs.size(); ++i) add(obs[i].t, obs[i].z, obs[i].R, false);
    trajectory_id = id;
    flight = obs;
  }
};

BallEkf::BallEkf(const physics::Model& model, const EkfConfig& config)
    : impl_(std::make_shared<Impl>(model, config)) {}

UpdateResult BallEkf::addObservation(double t, const Eigen::Vector3d& z,
                                     const Eigen::Matrix3d& R) {
  if (!std::isfinite(t) || !z.allFinite() || !R.allFinite()) return UpdateResult::kInvalid;
  if (!(R.diagonal().array() > 0.0).all() || (R - R.transpose()).cwiseAbs().maxCoeff() > 1e-12)
    return UpdateResult::kInvalid;
  if (impl_->initialized && !(t > impl_->f.t)) return UpdateResult::kInvalid;
  return impl_->add(t, z, R, true);
}

void BallEkf::setSpin(const Eigen::Vector3d& w, const Eigen::Matrix3d& cov) {
  if (!w.allFinite() || !cov.allFinite()) return;
  Impl& m = *impl_;
  if (m.config.spin_as_state) {
    // Spin as state: a measurement of ω (H = [0 0 I]).
    if (!m.initialized) {
      m.spin.w = w;
      return;
    }
    StateVector& x = m.f.x;
    StateCovariance& P = m.f.P;
    const Eigen::Vector3d y = w - x.segment<3>(kWx);
    const Eigen::Matrix3d S = P.block<3, 3>(kWx, kWx) + cov;
    const Eigen::LDLT<Eigen::Matrix3d> Sf(S);
    const Eigen::Matrix<double, kStateSize, 3> K =
        Sf.solve(P.block<kStateSize, 3>(0, kWx).transpose()).transpose();
    x += K * y;
    StateCovariance IKH = StateCovariance::Identity();
    IKH.block<kStateSize, 3>(0, kWx) -= K;
    P = IKH * P * IKH.transpose() + K * cov * K.transpose();
    return;
  }
  m.spin.w = w;
  m.spin.cov = cov;
  if (m.initialized) m.refilter();
}

bool BallEkf::initialized() const { return impl_->initialized; }

physics::BallState BallEkf::state() const { return fromState9(impl_->f.x, impl_->f.t); }

StateCovariance BallEkf::covariance() const { return impl_->f.P; }

int BallEkf::trajectoryId() const { return impl_->trajectory_id; }

int BallEkf::bounces() const { return impl_->bounces; }

double BallEkf::lastNis() const { return impl_->nis; }

const EkfCounters& BallEkf::counters() const { return impl_->counters; }

void BallEkf::reset() {
  impl_->initialized = false;
  impl_->flight.clear();
  impl_->history.clear();
  impl_->bounces = 0;
  impl_->rejections = 0;
}

}  // namespace estimation
}  // namespace topspin
