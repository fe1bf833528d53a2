#include "topspin/estimation/bounce_hypothesis.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace topspin {
namespace estimation {

namespace {

/// Ballistic time from the state to the contact height (drag neglected; 0 when already below).
double ballisticTimeToContact(const EkfModel& m, const StateVector& x) {
  const double h = x[kPz] - m.contactZ(), vz = x[kVz], g = m.c.gravity;
  const double disc = vz * vz + 2.0 * g * h;
  if (h <= 0.0 || disc <= 0.0) return 0.0;
  return std::max(0.0, (vz + std::sqrt(disc)) / g);  // h + vz τ - g τ²/2 = 0
}

/// Indices of the latest descending snapshots within the window before t_obs, newest first.
std::vector<int> anchors(const EkfModel& m, const std::vector<EkfSnapshot>& history,
                         double t_obs, size_t max_anchors) {
  std::vector<int> out;
  for (int i = static_cast<int>(history.size()) - 1; i >= 0 && out.size() < max_anchors; --i) {
    const EkfSnapshot& s = history[i];
    if (t_obs - s.point.t > m.config.hypothesis_window) break;
    if (s.point.x[kVz] < 0.0 && s.point.x[kPz] > m.contactZ() - 0.05) out.push_back(i);
  }
  return out;
}

struct Evaluation {
  bool ok = false;
  double cost = std::numeric_limits<double>::infinity();
  std::vector<EkfSnapshot> snapshots;
};

/// Runs one hypothesis: from `start` (bounces b0), contact at t_c, then every observation after
/// start.t. Acceptance: the contact possible, the newest observation and at least two after the
/// contact (or all of them when fewer were seen) pass the gate, and fewer after it are gated
/// (outliers among them) than pass.
Evaluation evaluate(const EkfModel& m, const SpinInput& spin, const EkfSnapshot& start,
                    const std::vector<EkfObservation>& obs, size_t first, double t_c) {
  Evaluation e;
  EkfPoint f = start.point;
  double cost = 0.0;
  bool bounced = false;
  int after = 0, accepted_after = 0, gated_after = 0;
  bool last_ok = false;
  for (size_t i = first; i < obs.size(); ++i) {
    const EkfObservation& o = obs[i];
    if (!bounced && o.t > t_c) {
      if (t_c > f.t) predictStep(m, spin, t_c, false, &f);
      const double d2c = applyContact(m, spin, &f);
      if (d2c < 0.0) return e;
      cost += d2c;
      bounced = true;
    }
    predictStep(m, spin, o.t, bounced, &f);
    const double d2 = updateStep(m, o.z, o.R, true, &f);
    last_ok = d2 >= 0.0;
    if (bounced) ++after;
    if (!last_ok) {
      cost += m.config.gate_chi2;
      if (bounced) ++gated_after;
      continue;
    }
    cost += d2;
    if (bounced) ++accepted_after;
    EkfSnapshot s;
    s.point = f;
    s.bounces = start.bounces + (bounced ? 1 : 0);
    s.nis = d2;
    e.snapshots.push_back(s);
  }
  if (!bounced || !last_ok || gated_after >= accepted_after || accepted_after < std::min(2, after))
    return e;
  e.ok = true;
  e.cost = cost;
  return e;
}

}  // namespace

bool nearBounce(const EkfModel& m, const std::vector<EkfSnapshot>& history, double t_obs) {
  for (int i : anchors(m, history, t_obs, 4)) {
    const EkfSnapshot& s = history[i];
    if (s.point.t + ballisticTimeToContact(m, s.point.x) <=
        t_obs + 0.5 * m.config.hypothesis_window)
      return true;
  }
  return false;
}

double applyContact(const EkfModel& m, const SpinInput& spin, EkfPoint* f) {
  const EkfConfig& cfg = m.config;
  StateVector& x = f->x;
  StateCovariance& P = f->P;
  const physics::TableGeometry& table = m.model.table;
  if (!(x[kVz] < 0.0)) return -1.0;
  if (std::abs(x[kPx]) > table.halfLength() + cfg.hypothesis_table_margin ||
      std::abs(x[kPy]) > table.halfWidth() + cfg.hypothesis_table_margin)
    return -1.0;
  // Contact pseudo-measurement p_z = surface + r (H = e_zᵀ, σ_c).
  const double zc = m.contactZ();
  const double rc = cfg.hypothesis_contact_sigma * cfg.hypothesis_contact_sigma;
  const double s = P(kPz, kPz) + rc;
  const double y = zc - x[kPz];
  const double d2 = y * y / s;
  StateVector K = P.col(kPz) / s;
  if (!cfg.spinInState()) K.segment<3>(kWx).setZero();
  x += K * y;
  StateCovariance IKH = StateCovariance::Identity();
  IKH.col(kPz) -= K;
  P = IKH * P * IKH.transpose() + K * rc * K.transpose();
  // Rebound (the filter's model) with its saltation matrix, then the model's error.
  State9 plus;
  const Matrix9 S = bounceSaltation(m.model, m.c, x, &plus);
  plus[kPz] = zc;
  x = plus;
  P = S * P * S.transpose();
  const double sv = cfg.hypothesis_velocity_sigma, sw = cfg.hypothesis_spin_sigma;
  for (int i = 0; i < 3; ++i) {
    P(kVx + i, kVx + i) += sv * sv;
    if (cfg.spinInState()) P(kWx + i, kWx + i) += sw * sw;
  }
  if (!cfg.spinInState()) {
    P.block<3, 6>(kWx, kPx).setZero();
    P.block<6, 3>(kPx, kWx).setZero();
    P.block<3, 3>(kWx, kWx) = spin.cov;
    x.segment<3>(kWx) = spin.w;
  }
  P = 0.5 * (P + P.transpose());
  return d2;
}

BounceHypothesis searchBounceHypotheses(const EkfModel& m, const SpinInput& spin,
                                        const std::vector<EkfSnapshot>& history,
                                        const std::vector<EkfObservation>& obs) {
  BounceHypothesis best;
  best.cost = std::numeric_limits<double>::infinity();
  if (obs.size() < 2) return best;
  const std::vector<int> idx = anchors(m, history, obs.back().t, 2);
  if (idx.empty()) return best;
  const double t_oldest = history[idx.back()].point.t;
  {
    int after = 0, updates = 0;
    for (const EkfObservation& o : obs) after += o.t > t_oldest;
    for (size_t k = idx.back() + 1; k < history.size(); ++k) {
      best.baseline += history[k].nis;
      ++updates;
    }
    best.baseline += m.config.gate_chi2 * std::max(0, after - updates);
  }
  for (int a : idx) {
    const EkfSnapshot& start = history[a];
    // Costs are compared over the same observations: those after the oldest anchor. Updates
    // between it and this anchor count with their NIS, observations gated there with the gate.
    double offset = 0.0;
    int counted = 0;
    for (int k = idx.back() + 1; k <= a; ++k) {
      offset += history[k].nis;
      ++counted;
    }
    size_t first = 0;
    while (first < obs.size() && obs[first].t <= start.point.t) ++first;
    const int between = static_cast<int>(first) - static_cast<int>(
        std::count_if(obs.begin(), obs.end(), [&](const EkfObservation& o) {
          return o.t <= t_oldest;
        }));
    offset += m.config.gate_chi2 * std::max(0, between - counted);
    if (obs.size() - first < 1) continue;
    // Contact times from just after the anchor to just before the newest observation, on a
    // grid, then refined around the best.
    const double lo = start.point.t + 1e-4, hi = obs.back().t - 1e-4;
    if (!(hi > lo)) continue;
    const int n = std::max(2, std::min(40, static_cast<int>(std::ceil(
                                               (hi - lo) / m.config.hypothesis_step)) + 1));
    const double step = (hi - lo) / (n - 1);
    auto consider = [&](double t_c) {
      ++best.candidates;
      Evaluation e = evaluate(m, spin, start, obs, first, t_c);
      if (!e.ok) return false;
      e.cost += offset;
      if (e.cost < best.cost) {
        best.accepted = true;
        best.cost = e.cost;
        best.t_contact = t_c;
        best.anchor = a;
        best.snapshots = std::move(e.snapshots);
      }
      return true;
    };
    double t_best = -1.0, c_before = best.cost;
    for (int k = 0; k < n; ++k) {
      const double t_c = lo + k * step;
      consider(t_c);
      if (best.cost < c_before) {
        c_before = best.cost;
        t_best = t_c;
      }
    }
    if (t_best < 0.0) continue;
    // Refinement: a finer grid of ±one step around this anchor's best.
    for (int k = -3; k <= 3; ++k) {
      if (k == 0) continue;
      const double t_c = t_best + k * step / 4.0;
      if (t_c > lo && t_c < hi) consider(t_c);
    }
  }
  return best;
}

}  // namespace estimation
}  // namespace topspin
