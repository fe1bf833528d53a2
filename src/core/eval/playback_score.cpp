#include "topspin/eval/playback_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Dense>

#include "topspin/eval/prediction_score.h"
#include "topspin/io/json_number.h"

namespace topspin {
namespace eval {

namespace {

double eval(const Eigen::Vector3d& c, double s) { return c[0] + s * (c[1] + s * c[2]); }

std::string mm(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 1e3 * v);
  return b;
}


std::string stats(const std::vector<double>& v) {
  return "{\"median\": " + io::jsonNumber(eval::quantile(v, 0.5)) + ", \"p90\": " +
         io::jsonNumber(eval::quantile(v, 0.9)) + ", \"n\": " + std::to_string(v.size()) + "}";
}

}  // namespace

Eigen::Vector3d fitQuadratic(const std::vector<double>& t, const std::vector<double>& v, size_t a,
                             size_t b, double t0) {
  Eigen::MatrixXd A(b - a, 3);
  Eigen::VectorXd y(b - a);
  for (size_t i = a; i < b; ++i) {
    const double s = t[i] - t0;
    A.row(i - a) << 1.0, s, s * s;
    y[i - a] = v[i];
  }
  return A.colPivHouseholderQr().solve(y);
}

bool measuredBounce(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                    double radius, double* t_bounce, Eigen::Vector3d* p_bounce) {
  const int k = tune::findBounce(t, p, radius);
  const size_t side = 8;  // samples fitted on each side of the lowest one
  if (k < 0 || static_cast<size_t>(k) < 3 || static_cast<size_t>(k) + 4 > p.size()) return false;
  const size_t ku = static_cast<size_t>(k);
  const size_t a = ku > side ? ku - side : 0, b = std::min(p.size(), ku + 1 + side);
  std::vector<double> x, y, z;
  for (const auto& q : p) {
    x.push_back(q.x());
    y.push_back(q.y());
    z.push_back(q.z());
  }
  const double t0 = t[ku];
  // The lowest sample is on one side of the contact: try both assignments, keep the one whose
  // meeting time lies between the neighbouring samples.
  for (int lowest_before = 1; lowest_before >= 0; --lowest_before) {
    const size_t pre_end = lowest_before ? ku + 1 : ku, post_begin = pre_end;
    if (pre_end < a + 3 || b < post_begin + 3) continue;
    const Eigen::Vector3d zi = fitQuadratic(t, z, a, pre_end, t0);
    const Eigen::Vector3d zo = fitQuadratic(t, z, post_begin, b, t0);
    const Eigen::Vector3d d = zi - zo;  // d0 + d1 s + d2 s^2 = 0
    double roots[2];
    int n = 0;
    if (std::fabs(d[2]) < 1e-12) {
      if (std::fabs(d[1]) > 1e-12) roots[n++] = -d[0] / d[1];
    } else {
      const double disc = d[1] * d[1] - 4 * d[2] * d[0];
      if (disc >= 0) {
        roots[n++] = (-d[1] - std::sqrt(disc)) / (2 * d[2]);
        roots[n++] = (-d[1] + std::sqrt(disc)) / (2 * d[2]);
      }
    }
    const double lo = t[pre_end - 1] - t0, hi = t[post_begin] - t0;
    for (int i = 0; i < n; ++i) {
      const double s = roots[i];
      if (s < lo - 1e-9 || s > hi + 1e-9) continue;
      *t_bounce = t0 + s;
      *p_bounce = Eigen::Vector3d(eval(fitQuadratic(t, x, a, pre_end, t0), s),
                                  eval(fitQuadratic(t, y, a, pre_end, t0), s), eval(zi, s));
      return true;
    }
  }
  return false;
}

bool arcPosition(const RecordedPrediction& pred, double t, Eigen::Vector3d* p) {
  const std::vector<double>& ts = pred.times;
  if (ts.empty() || t < ts.front() || t > ts.back()) return false;
  if (pred.has_bounce) {
    // Interpolate on the side of the predicted contact where t lies.
    const auto it = std::upper_bound(ts.begin(), ts.end(), t);
    const size_t j = static_cast<size_t>(it - ts.begin());
    if (j > 0 && j < ts.size() && ts[j - 1] < pred.t_bounce && pred.t_bounce < ts[j]) {
      const bool before = t <= pred.t_bounce;
      const double ta = before ? ts[j - 1] : pred.t_bounce, tb = before ? pred.t_bounce : ts[j];
      const Eigen::Vector3d pa = before ? pred.positions[j - 1] : pred.bounce_p;
      const Eigen::Vector3d pb = before ? pred.bounce_p : pred.positions[j];
      const double w = tb > ta ? (t - ta) / (tb - ta) : 0.0;
      *p = (1 - w) * pa + w * pb;
      return true;
    }
  }
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  if (it == ts.end()) {
    *p = pred.positions.back();
    return true;
  }
  const size_t j = static_cast<size_t>(it - ts.begin());
  if (j == 0) return false;
  const double w = (t - ts[j - 1]) / (ts[j] - ts[j - 1]);
  *p = (1 - w) * pred.positions[j - 1] + w * pred.positions[j];
  return true;
}

PlaybackScore scorePlayback(const io::Trajectory& obs,
                            const std::vector<RecordedPrediction>& predictions,
                            const physics::Model& model, const PlaybackScoreOptions& opt) {
  PlaybackScore s;
  s.observations = static_cast<int>(obs.size());
  s.predictions = static_cast<int>(predictions.size());
  for (size_t i = 0; i + 1 < opt.bin_edges.size(); ++i) {
    HorizonBin b;
    b.lo = opt.bin_edges[i];
    b.hi = opt.bin_edges[i + 1];
    s.bins.push_back(b);
  }
  if (s.bins.empty() || obs.size() == 0) return s;
  const double max_h = opt.bin_edges.back();
  auto binOf = [&](double h) -> HorizonBin* {
    for (HorizonBin& b : s.bins)
      if (h > b.lo && h <= b.hi) return &b;
    return nullptr;
  };
  const std::vector<tune::Flight> flights = tune::segmentFlights({obs}, model, opt.segment);
  s.flights = static_cast<int>(flights.size());
  struct Measured {
    bool ok = false;
    double t = 0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
  };
  std::vector<Measured> bounces(flights.size());
  for (size_t f = 0; f < flights.size(); ++f) {
    Measured& m = bounces[f];
    m.ok = measuredBounce(flights[f].data.t, flights[f].data.p, model.rebound.radius, &m.t, &m.p);
    s.measured_bounces += m.ok;
  }
  for (const RecordedPrediction& pr : predictions) {
    size_t f = 0;
    while (f < flights.size() &&
           !(pr.t_start >= flights[f].data.t.front() && pr.t_start <= flights[f].data.t.back()))
      ++f;
    if (f == flights.size()) continue;
    const audit::FitData& d = flights[f].data;
    const long seen = std::upper_bound(d.t.begin(), d.t.end(), pr.t_start) - d.t.begin();
    if (seen < opt.min_observed) {
      ++s.too_early;
      continue;
    }
    bool any = false;
    for (size_t i = 0; i < d.size(); ++i) {
      const double h = d.t[i] - pr.t_start;
      if (h <= 0 || h > max_h) continue;
      Eigen::Vector3d q;
      if (!arcPosition(pr, d.t[i], &q)) continue;
      HorizonBin* b = binOf(h);
      if (!b) continue;
      b->position_errors.push_back((d.p[i] - q).norm());
      any = true;
    }
    s.scored += any;
    const Measured& m = bounces[f];
    if (pr.has_bounce && m.ok && m.t > pr.t_start &&
        std::fabs(pr.t_bounce - m.t) <= opt.bounce_match_dt) {
      const double e = (pr.bounce_p - m.p).head<2>().norm();
      s.bounce_errors.push_back(e);
      if (HorizonBin* b = binOf(m.t - pr.t_start)) b->bounce_errors.push_back(e);
    }
  }
  return s;
}

std::string PlaybackScore::table() const {
  std::ostringstream o;
  o << "observations " << observations << ", flights " << flights << " (" << measured_bounces
    << " with a measured bounce), predictions " << predictions << " (" << scored
    << " scored, " << too_early << " too early)\n";
  char line[200];
  std::snprintf(line, sizeof line, "%-13s | %9s %9s %7s | %9s %9s %5s\n", "horizon [s]",
                "pos med", "pos p90", "n", "bnc med", "bnc p90", "n");
  o << line;
  std::snprintf(line, sizeof line, "%-13s | %9s %9s %7s | %9s %9s %5s\n", "", "[mm]", "[mm]", "",
                "[mm]", "[mm]", "");
  o << line;
  auto row = [&](const std::string& name, const std::vector<double>& p,
                 const std::vector<double>& b) {
    std::snprintf(line, sizeof line, "%-13s | %9s %9s %7zu | %9s %9s %5zu\n", name.c_str(),
                  mm(eval::quantile(p, 0.5)).c_str(), mm(eval::quantile(p, 0.9)).c_str(), p.size(),
                  mm(eval::quantile(b, 0.5)).c_str(), mm(eval::quantile(b, 0.9)).c_str(), b.size());
    o << line;
  };
  for (const HorizonBin& b : bins) {
    char name[40];
    std::snprintf(name, sizeof name, "%.2f - %.2f", b.lo, b.hi);
    row(name, b.position_errors, b.bounce_errors);
  }
  std::vector<double> all;
  for (const HorizonBin& b : bins)
    all.insert(all.end(), b.position_errors.begin(), b.position_errors.end());
  row("all", all, bounce_errors);
  return o.str();
}

std::string PlaybackScore::toJson() const {
  std::ostringstream o;
  o << "{\"observations\": " << observations << ", \"flights\": " << flights
    << ", \"measured_bounces\": " << measured_bounces << ", \"predictions\": " << predictions
    << ", \"scored\": " << scored << ", \"too_early\": " << too_early
    << ", \"bounce_error_m\": " << stats(bounce_errors)
    << ", \"bins\": [";
  for (size_t i = 0; i < bins.size(); ++i) {
    o << (i ? ", " : "") << "{\"lo_s\": " << io::jsonNumber(bins[i].lo) << ", \"hi_s\": " << io::jsonNumber(bins[i].hi)
      << ", \"position_error_m\": " << stats(bins[i].position_errors)
      << ", \"bounce_error_m\": " << stats(bins[i].bounce_errors) << "}";
  }
  o << "]}\n";
  return o.str();
}

}  // namespace eval
}  // namespace topspin
