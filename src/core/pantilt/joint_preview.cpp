#include "topspin/pantilt/joint_preview.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace topspin {
namespace pantilt {

namespace {

/// Moves (q [rad], v [rad/s]) on by s [s] under command c [rad/s]: v toward c at a [rad/s^2],
/// then held.
void advance(double* q, double* v, double c, double s, double a) {
  const double d = c - *v;
  const double tau = std::abs(d) / a;  // time to reach c [s]
  if (tau >= s) {
    const double dv = (d > 0 ? a : -a) * s;
    *q += (*v + 0.5 * dv) * s;
    *v += dv;
  } else {
    *q += (*v + 0.5 * d) * tau + c * (s - tau);
    *v = c;
  }
}

}  // namespace

std::string JointPreviewConfig::validate() const {
  if (!(period > 0 && std::isfinite(period))) return "period must be positive [s]";
  if (!(acceleration_max > 0 && std::isfinite(acceleration_max)))
    return "acceleration_max must be positive [rad/s^2]";
  if (!(velocity_max > 0 && std::isfinite(velocity_max))) return "velocity_max must be positive [rad/s]";
  if (!(frame_offset > 0 && frame_offset <= period)) return "frame_offset must be in (0, period] [s]";
  if (!(sweeps >= 1 && sweeps <= 20)) return "sweeps must be in [1, 20]";
  return "";
}

std::vector<double> previewPositions(double v0, const std::vector<double>& commands,
                                     const std::vector<double>& times, const JointPreviewConfig& cfg) {
  if (commands.empty() || !std::isfinite(v0) || !cfg.validate().empty()) return {};
  const double T = cfg.period, a = cfg.acceleration_max;
  auto command = [&](size_t k) { return std::clamp(commands[k], -cfg.velocity_max, cfg.velocity_max); };
  std::vector<double> q_start(commands.size()), v_start(commands.size());
  double q = 0.0, v = v0;
  for (size_t k = 0; k < commands.size(); ++k) {
    q_start[k] = q;
    v_start[k] = v;
    advance(&q, &v, command(k), T, a);
  }
  std::vector<double> out;
  out.reserve(times.size());
  for (double tau : times) {
    const double slot = std::floor(tau / T - 1e-9);
    const size_t k = std::min(commands.size() - 1, static_cast<size_t>(std::max(0.0, slot)));
    double qk = q_start[k], vk = v_start[k];
    advance(&qk, &vk, command(k), std::max(0.0, tau - static_cast<double>(k) * T), a);
    out.push_back(qk);
  }
  return out;
}

double previewCommand(double v0, const std::vector<double>& nominal, const JointPreviewConfig& cfg) {
  if (nominal.empty()) return 0.0;
  if (nominal.size() < 2 || !cfg.validate().empty() || !std::isfinite(v0)) return nominal[0];
  for (double u : nominal)
    if (!std::isfinite(u)) return nominal[0];
  const double T = cfg.period, a = cfg.acceleration_max;
  // The exposures in the planned periods, and the nominal path there (the nominal velocities
  // reached at once).
  std::vector<double> times, ref;
  for (size_t k = 0; k < nominal.size(); ++k) {
    const double tau = T * static_cast<double>(k) + cfg.frame_offset;
    double r = 0.0;
    for (size_t j = 0; j < nominal.size(); ++j)
      r += nominal[j] * std::clamp(tau - static_cast<double>(j) * T, 0.0, T);
    times.push_back(tau);
    ref.push_back(r);
  }
  auto cost = [&](const std::vector<double>& c) {
    const std::vector<double> q = previewPositions(v0, c, times, cfg);
    double sum = 0.0;
    for (size_t i = 0; i < q.size(); ++i) sum += (q[i] - ref[i]) * (q[i] - ref[i]);
    return sum;
  };
  std::vector<double> c = nominal;
  const double nominal_cost = cost(c);
  const size_t free = nominal.size() - 1;
  constexpr double kGolden = 0.6180339887498949;
  for (int sweep = 0; sweep < cfg.sweeps; ++sweep) {
    double moved = 0.0;  // the largest change of a command in this sweep [rad/s]
    for (size_t k = 0; k < free; ++k) {
      // The joint's velocity when period k starts: a command further than a T from it acts as
      // one at a T, so the search spans what the joint can reach in the period.
      double q = 0.0, v = v0;
      for (size_t j = 0; j < k; ++j)
        advance(&q, &v, std::clamp(c[j], -cfg.velocity_max, cfg.velocity_max), T, a);
      double lo = std::max(v - a * T, -cfg.velocity_max), hi = std::min(v + a * T, cfg.velocity_max);
      if (!(hi > lo)) continue;
      const double before = c[k];
      auto f = [&](double x) {
        c[k] = x;
        return cost(c);
      };
      double x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo);
      double f1 = f(x1), f2 = f(x2);
      for (int it = 0; it < 40 && hi - lo > 1e-7; ++it) {
        if (f1 <= f2) {
          hi = x2;
          x2 = x1;
          f2 = f1;
          x1 = hi - kGolden * (hi - lo);
          f1 = f(x1);
        } else {
          lo = x1;
          x1 = x2;
          f1 = f2;
          x2 = lo + kGolden * (hi - lo);
          f2 = f(x2);
        }
      }
      c[k] = 0.5 * (lo + hi);
      moved = std::max(moved, std::abs(c[k] - before));
    }
    if (moved < 1e-6) break;  // converged
  }
  if (!(cost(c) < nominal_cost)) return nominal[0];
  return c[0];
}

}  // namespace pantilt
}  // namespace topspin
