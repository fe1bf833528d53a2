#include "topspin/estimation/ekf.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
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
  /// The stamp of the spin input [s] (NaN: given without one) and whether one was given.
  double spin_t = std::numeric_limits<double>::quiet_NaN();
  bool spin_given = false;
  int trajectory_id = 0;
  int bounces = 0;
  int rejections = 0;
  double nis = 0.0;
  std::vector<EkfObservation> flight;  // observations of the current flight (re-filtering)
  std::deque<EkfSnapshot> history;     // accepted updates of the last hypothesis_window
  /// spin_input_prior: the filter right after each bounce of the current flight was taken
  /// (the first observation after it), before any spin of the flight after that bounce: a
  /// spin stamped after the bounce enters there, once, as a measurement of ω (setSpin).
  struct Segment {
    double t_before = 0.0;  ///< the last accepted update before the bounce [s]
    size_t first = 0;       ///< index in `flight` of the observation that took the bounce
    EkfPoint point;
    int bounces = 0, rejections = 0;
    double nis = 0.0;
    std::deque<EkfSnapshot> history;
  };
  std::vector<Segment> segments;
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
    } else if (config.spin_input_prior && !spinOfThisFlight(t0)) {
      // The spin input is this flight's prior only if it was measured on it: one stamped
      // before the gap the filter (re)starts on is an earlier flight's (another shot, another
      // spin), and none given is no knowledge. Its mean is kept, its confidence is not: with
      // the earlier flight's covariance the first predictions of a new shot were confidently
      // wrong, 0.44-0.49 m off at 8-9 sigma (issue 19, docs/results/two_machines.md). The
      // flight's own spin re-filters it from this prior as soon as it comes (setSpin).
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

  /// Whether the spin input can be the prior of a flight starting at t0: given, and either
  /// without a stamp (a spin given as known) or stamped no more than max_gap before t0.
  bool spinOfThisFlight(double t0) const {
    return spin_given && (!std::isfinite(spin_t) || spin_t >= t0 - config.max_gap);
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
        segments.clear();
      }
      return result;
    };
    if (record) ++counters.observations;
    if (!initialized) return restart(UpdateResult::kInitialized);
    const int bounces_before = bounces;
    const double t_before = f.t;
    const UpdateResult r = update(t_obs, z, R, record, restart);
    if (record && config.spin_input_prior && r != UpdateResult::kRestarted) {
      if (bounces > bounces_before) {
        Segment seg;
        seg.t_before = t_before;
        segments.push_back(seg);
      }
      // The segment's start is (again) this filter point when it took the bounce now (a
      // hypothesis may replace the one of the frame before: the later one holds).
      if (bounces > bounces_before || (r == UpdateResult::kHypothesis && !segments.empty())) {
        Segment& seg = segments.back();
        seg.first = flight.size() - 1;
        seg.point = f;
        seg.bounces = bounces;
        seg.rejections = rejections;
        seg.nis = nis;
        seg.history = history;
      }
    }
    return r;
  }

  template <class Restart>
  UpdateResult update(double t_obs, const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                      bool record, Restart& restart) {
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
      if (flight.size() >= kMaxReplay) {
        flight.erase(flight.begin());
        // The segments' observation indices move with it; one whose bounce observation is
        // gone cannot be re-filtered from any more.
        for (Segment& seg : segments) seg.first = seg.first > 0 ? seg.first - 1 : 0;
        segments.erase(std::remove_if(segments.begin(), segments.end(),
                                      [](const Segment& g) { return g.first == 0; }),
                       segments.end());
      }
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

  /// spin_input_prior: re-filters the current flight after the bounce `seg` from the filter
  /// when it took that bounce, with the spin (w, cov) as a measurement of ω there (H = [0 0 I]):
  /// the flight before the bounce keeps what it was filtered with.
  void refilterFrom(const Segment& seg, const Eigen::Vector3d& w, const Eigen::Matrix3d& cov) {
    const std::vector<EkfObservation> obs = flight;
    const int id = trajectory_id;
    f = seg.point;
    bounces = seg.bounces;
    rejections = seg.rejections;
    nis = seg.nis;
    history = seg.history;
    StateVector& x = f.x;
    StateCovariance& P = f.P;
    const Eigen::Vector3d y = w - x.segment<3>(kWx);
    const Eigen::LDLT<Eigen::Matrix3d> Sf(P.block<3, 3>(kWx, kWx) + cov);
    const Eigen::Matrix<double, kStateSize, 3> K =
        Sf.solve(P.block<kStateSize, 3>(0, kWx).transpose()).transpose();
    x += K * y;
    StateCovariance IKH = StateCovariance::Identity();
    IKH.block<kStateSize, 3>(0, kWx) -= K;
    P = IKH * P * IKH.transpose() + K * cov * K.transpose();  // Joseph form
    P = 0.5 * (P + P.transpose());
    if (!history.empty()) history.back().point = f;
    for (size_t i = seg.first + 1; i < obs.size(); ++i) add(obs[i].t, obs[i].z, obs[i].R, false);
    trajectory_id = id;
    flight = obs;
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
  setSpin(w, cov, std::numeric_limits<double>::quiet_NaN());
}

void BallEkf::setSpin(const Eigen::Vector3d& w, const Eigen::Matrix3d& cov, double t) {
  if (!w.allFinite() || !cov.allFinite()) return;
  Impl& m = *impl_;
  m.spin_given = true;
  m.spin_t = t;
  if (m.config.spin_input_prior && !m.config.spin_as_state && std::isfinite(t) && m.initialized &&
      !m.segments.empty()) {
    // The flight bounced: a spin of the flight after the last bounce enters there; one of the
    // flight before it (stamped before the bounce, arriving late) is past: the state has left
    // it, so it is kept only as the prior of the next flight.
    m.spin.w = w;
    m.spin.cov = cov;
    const Impl::Segment& seg = m.segments.back();
    if (t > seg.t_before) m.refilterFrom(seg, w, cov);
    return;
  }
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
