#include "topspin/eval/prediction_score.h"
#include "topspin/eval/accuracy_common.h"
#include "topspin/io/json_number.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

#include <Eigen/Cholesky>
#include <limits>
#include <sstream>

namespace topspin {
namespace eval {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(v.size() - 1, i + 1);
  return v[i] + (pos - i) * (v[j] - v[i]);
}

namespace {
/// Arithmetic mean; NaN for an empty sample.
double mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
/// Share of NEES values above χ²(3)'s 95 % point, 7.815 (5 % for an honest covariance); NaN
/// for an empty sample.
double above95(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(std::count_if(v.begin(), v.end(), [](double q) { return q > 7.815; })) /
         static_cast<double>(v.size());
}
}  // namespace

PredictionScorer::PredictionScorer(const ScoringConfig& config) : config_(config) {}

void PredictionScorer::addTruth(const TruthRecord& truth) {
  Shot s;
  s.truth = truth;
  shots_.push_back(s);
}

bool PredictionScorer::addPrediction(const ScoredPrediction& p) {
  for (auto it = shots_.rbegin(); it != shots_.rend(); ++it) {
    Shot& s = *it;
    if (p.t_start < s.truth.t_launch || p.t_start > s.truth.t_end) continue;
    ++s.predictions;
    ++predictions_;
    latencies_.push_back(p.t_received - p.t_start);
    // The decision prediction is the last one made at least `lead` before the true event.
    if (s.truth.has_bounce && p.has_bounce && p.t_start <= s.truth.t_bounce - config_.bounce_lead) {
      s.bounce_decision = p;
      s.bounce_set = true;
    }
    if (s.truth.has_hit && p.has_hit && p.t_start <= s.truth.t_hit - config_.hit_lead) {
      s.hit_decision = p;
      s.hit_set = true;
    }
    if (s.truth.has_bounce && p.t_start > s.truth.t_bounce) {
      if (s.first_after < 0.0) s.first_after = p.t_start;
      if (!s.after_set && p.has_hit && p.t_start >= s.truth.t_bounce + config_.after_bounce &&
          (!s.truth.has_hit || p.t_start < s.truth.t_hit)) {
        s.after_decision = p;
        s.after_set = true;
      }
    }
    if (p.trajectory_id >= 0 &&
        std::find(s.ids.begin(), s.ids.end(), p.trajectory_id) == s.ids.end())
      s.ids.push_back(p.trajectory_id);
    return true;
  }
  return false;
}

void PredictionScorer::addPipelineLatency(double seconds) {
  pipeline_latencies_.push_back(seconds);
}

void PredictionScorer::addWakeLatency(double seconds) {
  if (std::isfinite(seconds) && seconds >= 0 && wake_latencies_.size() < 1000000)
    wake_latencies_.push_back(seconds);
}

namespace {
constexpr std::size_t kMaxUnmatched = 2000;
/// Pairs `p` at `stamp` with an entry of `other` (consumed), else keeps it in `mine`.
bool match(std::int64_t stamp, const Eigen::Vector3d& p,
           std::map<std::int64_t, Eigen::Vector3d>* mine,
           std::map<std::int64_t, Eigen::Vector3d>* other, Eigen::Vector3d* partner) {
  const auto it = other->find(stamp);
  if (it != other->end()) {
    *partner = it->second;
    other->erase(it);
    return true;
  }
  (*mine)[stamp] = p;
  while (mine->size() > kMaxUnmatched) mine->erase(mine->begin());
  return false;
}
}  // namespace

void PredictionScorer::addTruePosition(std::int64_t stamp_key, const Eigen::Vector3d& p) {
  Eigen::Vector3d obs;
  if (match(stamp_key, p, &true_p_, &observed_p_, &obs))
    triangulation_errors_.push_back((obs - p).norm());
}

void PredictionScorer::addObservation(std::int64_t stamp_key, const Eigen::Vector3d& p) {
  Eigen::Vector3d truth;
  if (match(stamp_key, p, &observed_p_, &true_p_, &truth))
    triangulation_errors_.push_back((p - truth).norm());
}

double ScoreSummary::triangulationRmse() const {
  if (triangulation_errors.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sq = 0.0;
  for (double e : triangulation_errors) sq += e * e;
  return std::sqrt(sq / triangulation_errors.size());
}

void PredictionScorer::setRebound(const std::string& model, double restitution,
                                  double friction, int samples) {
  rebound_.has_rebound = true;
  rebound_.rebound_model = model;
  rebound_.rebound_restitution = restitution;
  rebound_.rebound_friction = friction;
  rebound_.rebound_samples = samples;
}

ScoreSummary PredictionScorer::summary() const {
  ScoreSummary out;
  out.has_rebound = rebound_.has_rebound;
  out.rebound_model = rebound_.rebound_model;
  out.rebound_restitution = rebound_.rebound_restitution;
  out.rebound_friction = rebound_.rebound_friction;
  out.rebound_samples = rebound_.rebound_samples;
  out.config = config_;
  out.shots = static_cast<int>(shots_.size());
  out.predictions = predictions_;
  out.latencies = pipeline_latencies_.empty() ? latencies_ : pipeline_latencies_;
  out.latency_from_images = !pipeline_latencies_.empty();
  out.wake_latencies = wake_latencies_;
  out.triangulation_errors = triangulation_errors_;
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  for (const Shot& s : shots_) {
    if (s.predictions > 0) ++out.shots_predicted;
    if (s.bounce_set) {
      // Bounce point on the table: horizontal error (x, y), as 001 Table I.
      out.bounce_errors.push_back((s.bounce_decision.bounce_p - s.truth.bounce_p).head<2>().norm());
      const ScoredPrediction& d = s.bounce_decision;
      const double true_rate = s.truth.spin.norm();
      if (d.spin_valid && true_rate > 1e-6) {
        out.spin_rate_pct.push_back(100.0 * std::abs(d.spin.norm() - true_rate) / true_rate);
        if (true_rate >= config_.min_spin_for_axis && d.spin.norm() > 1e-6) {
          const double c = std::clamp(d.spin.normalized().dot(s.truth.spin.normalized()), -1.0, 1.0);
          out.spin_axis_deg.push_back(std::acos(c) * kRadToDeg);
        }
      }
    }
    if (s.hit_set) out.hit_errors.push_back((s.hit_decision.hit_p - s.truth.hit_p).norm());
    if (s.bounce_set && s.hit_set) ++out.shots_tracked;
    if (s.after_set && s.truth.has_hit)
      out.hit_errors_after_bounce.push_back((s.after_decision.hit_p - s.truth.hit_p).norm());
    if (s.first_after >= 0.0) out.prediction_gaps_after_bounce.push_back(s.first_after - s.truth.t_bounce);
    if (s.ids.size() > 1) out.filter_restarts += static_cast<int>(s.ids.size()) - 1;
  }
  out.tracking_errors_px = tracking_px_;
  out.spin_messages = spin_messages_;
  out.spin_brand_messages = spin_brand_;
  out.tracking_seen_frames = tracking_seen_;
  out.tracking_locked_frames = tracking_locked_;
  out.spin_nees = spin_nees_;
  trackNees(&out);
  return out;
}

void PredictionScorer::trackNees(ScoreSummary* out) const {
  std::vector<ScoredSpin> v = scored_spin_;
  std::stable_sort(v.begin(), v.end(), [](const ScoredSpin& a, const ScoredSpin& b) { return a.t < b.t; });
  // The segment of a stamp: shot index * 2 (+ 1 after its bounce); -1 outside every shot.
  auto segment = [this](double t) {
    for (size_t i = shots_.size(); i-- > 0;) {
      const TruthRecord& r = shots_[i].truth;
      if (t < r.t_launch || t > r.t_end) continue;
      return static_cast<long>(2 * i) + (r.has_bounce && t > r.t_bounce ? 1 : 0);
    }
    return -1L;
  };
  struct Open {
    long segment = -2;
    int trajectory_id = -1;
    double t = 0.0, nees = 0.0;
    bool any = false;
  };
  std::map<int, Open> open;  // per method: the track being collected
  auto close = [out](int method, const Open& o) {
    if (!o.any) return;
    out->spin_track_nees.push_back(o.nees);
    if (method == 0) out->spin_track_nees_brand.push_back(o.nees);
    if (method == 1) out->spin_track_nees_trajectory.push_back(o.nees);
  };
  for (const ScoredSpin& e : v) {
    const long seg = segment(e.t);
    Open& o = open[e.method];
    if (o.any && (seg != o.segment || e.trajectory_id != o.trajectory_id ||
                  e.t - o.t > config_.track_gap)) {
      close(e.method, o);
      o = Open();
    }
    o.any = true;
    o.segment = seg;
    o.trajectory_id = e.trajectory_id;
    o.t = e.t;
    o.nees = e.nees;  // the track's last message so far
  }
  for (const auto& m : open) close(m.first, m.second);
}

double ScoreSummary::spinTrackNeesLo95() const {
  if (spin_track_nees.empty()) return std::numeric_limits<double>::quiet_NaN();
  double lo = 0.0, hi = 0.0;
  accuracy::chiSquareMeanBounds(3, spin_track_nees.size(), &lo, &hi);
  return lo;
}

double ScoreSummary::spinTrackNeesHi95() const {
  if (spin_track_nees.empty()) return std::numeric_limits<double>::quiet_NaN();
  double lo = 0.0, hi = 0.0;
  accuracy::chiSquareMeanBounds(3, spin_track_nees.size(), &lo, &hi);
  return hi;
}

void PredictionScorer::addTrackingFrame(bool locked) {
  ++tracking_seen_;
  if (locked) ++tracking_locked_;
}

double ScoreSummary::trackingLockShare() const {
  return tracking_seen_frames > 0 ? double(tracking_locked_frames) / tracking_seen_frames : NAN;
}

void PredictionScorer::addTrackingError(double px) {
  if (std::isfinite(px) && px >= 0 && tracking_px_.size() < 1000000) tracking_px_.push_back(px);
}

void PredictionScorer::addSpinMessage(bool brand) {
  ++spin_messages_;
  if (brand) ++spin_brand_;
}

void PredictionScorer::scoreSpin(const SpinSample& e, const Eigen::Vector3d& w_true) {
  const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (e.cov + e.cov.transpose()));
  if (llt.info() != Eigen::Success) return;
  const Eigen::Vector3d d = e.w - w_true;
  const double nees = d.dot(llt.solve(d));
  if (std::isfinite(nees) && spin_nees_.size() < 1000000) {
    spin_nees_.push_back(nees);
    scored_spin_.push_back({e.t, nees, e.method, e.trajectory_id});
  }
}

bool PredictionScorer::trueSpinAt(double t, Eigen::Vector3d* w) const {
  const auto hi = true_spin_.lower_bound(t);
  if (hi == true_spin_.end()) return false;
  if (hi->first == t) {
    *w = hi->second;
    return true;
  }
  if (hi == true_spin_.begin()) return false;
  const auto lo = std::prev(hi);
  // A bounce between the frames: the spin jumps, no truth for the instant between.
  const Eigen::Vector3d &w0 = lo->second, &w1 = hi->second;
  if ((w1 - w0).norm() > 0.02 * std::max(w0.norm(), w1.norm()) + 1.0) return false;
  const double u = (t - lo->first) / (hi->first - lo->first);
  *w = (1.0 - u) * w0 + u * w1;
  return true;
}

void PredictionScorer::addTrueSpin(double t, const Eigen::Vector3d& w) {
  if (!std::isfinite(t) || !w.allFinite()) return;
  if (!true_spin_.empty() && !(t > true_spin_.rbegin()->first)) return;
  true_spin_[t] = w;
  while (true_spin_.size() > kMaxUnmatched) true_spin_.erase(true_spin_.begin());
  // Estimates waiting for the frame after them.
  std::vector<SpinSample> waiting;
  for (const SpinSample& e : pending_spin_) {
    Eigen::Vector3d wt;
    if (e.t > t) waiting.push_back(e);
    else if (trueSpinAt(e.t, &wt)) scoreSpin(e, wt);
  }
  pending_spin_.swap(waiting);
}

void PredictionScorer::addSpinEstimate(double t, const Eigen::Vector3d& w, const Eigen::Matrix3d& cov,
                                       int method, int trajectory_id) {
  if (!std::isfinite(t) || !w.allFinite() || !cov.allFinite()) return;
  SpinSample e;
  e.t = t;
  e.w = w;
  e.cov = cov;
  e.method = method;
  e.trajectory_id = trajectory_id;
  Eigen::Vector3d wt;
  if (!true_spin_.empty() && t <= true_spin_.rbegin()->first) {
    if (trueSpinAt(t, &wt)) scoreSpin(e, wt);
    return;
  }
  pending_spin_.push_back(e);
  if (pending_spin_.size() > kMaxUnmatched) pending_spin_.erase(pending_spin_.begin());
}

std::string ScoreSummary::toJson() const {
  std::ostringstream os;
  os << "{\n"
     << "  \"shots\": " << shots << ",\n"
     << "  \"machines\": 1,\n"  // one nodelet manager; scripts/two_machines writes 2
     << "  \"triangulation_rmse_m\": " << io::jsonNumber(triangulationRmse()) << ",\n"
     << "  \"triangulated_observations\": " << triangulation_errors.size() << ",\n"
     << "  \"bounce_error_median_m\": " << io::jsonNumber(quantile(bounce_errors, 0.5)) << ",\n"
     << "  \"bounce_error_p90_m\": " << io::jsonNumber(quantile(bounce_errors, 0.9)) << ",\n"
     << "  \"hit_error_median_m\": " << io::jsonNumber(quantile(hit_errors, 0.5)) << ",\n"
     << "  \"hit_error_p90_m\": " << io::jsonNumber(quantile(hit_errors, 0.9)) << ",\n"
     << "  \"hit_error_after_bounce_median_m\": " << io::jsonNumber(quantile(hit_errors_after_bounce, 0.5)) << ",\n"
     << "  \"hit_error_after_bounce_p90_m\": " << io::jsonNumber(quantile(hit_errors_after_bounce, 0.9)) << ",\n"
     << "  \"prediction_gap_after_bounce_median_s\": " << io::jsonNumber(quantile(prediction_gaps_after_bounce, 0.5)) << ",\n"
     << "  \"prediction_gap_after_bounce_max_s\": " << io::jsonNumber(quantile(prediction_gaps_after_bounce, 1.0)) << ",\n"
     << "  \"filter_restarts\": " << filter_restarts << ",\n"
     << "  \"latency_p50_s\": " << io::jsonNumber(quantile(latencies, 0.5)) << ",\n"
     << "  \"latency_p99_s\": " << io::jsonNumber(quantile(latencies, 0.99)) << ",\n"
     << "  \"wake_latency_p50_s\": " << io::jsonNumber(quantile(wake_latencies, 0.5)) << ",\n"
     << "  \"wake_latency_p99_s\": " << io::jsonNumber(quantile(wake_latencies, 0.99)) << ",\n"
     << "  \"spin_rate_error_median_pct\": " << io::jsonNumber(quantile(spin_rate_pct, 0.5)) << ",\n"
     << "  \"spin_axis_error_median_deg\": " << io::jsonNumber(quantile(spin_axis_deg, 0.5)) << ",\n"
     << "  \"spin_rate_error_p90_pct\": " << io::jsonNumber(quantile(spin_rate_pct, 0.9)) << ",\n"
     << "  \"spin_axis_error_p90_deg\": " << io::jsonNumber(quantile(spin_axis_deg, 0.9)) << ",\n"
     << "  \"spin_nees_mean\": " << io::jsonNumber(mean(spin_nees)) << ",\n"
     << "  \"spin_nees_samples\": " << spin_nees.size() << ",\n"
     << "  \"spin_nees_median\": " << io::jsonNumber(quantile(spin_nees, 0.5)) << ",\n"
     << "  \"spin_nees_above95_fraction\": " << io::jsonNumber(above95(spin_nees)) << ",\n"
     << "  \"spin_track_nees_mean\": " << io::jsonNumber(mean(spin_track_nees)) << ",\n"
     << "  \"spin_track_nees_lo95\": " << io::jsonNumber(spinTrackNeesLo95()) << ",\n"
     << "  \"spin_track_nees_hi95\": " << io::jsonNumber(spinTrackNeesHi95()) << ",\n"
     << "  \"spin_track_nees_median\": " << io::jsonNumber(quantile(spin_track_nees, 0.5)) << ",\n"
     << "  \"spin_track_nees_above95_fraction\": " << io::jsonNumber(above95(spin_track_nees)) << ",\n"
     << "  \"spin_tracks\": " << spin_track_nees.size() << ",\n"
     << "  \"spin_track_nees_brand_mean\": " << io::jsonNumber(mean(spin_track_nees_brand)) << ",\n"
     << "  \"spin_tracks_brand\": " << spin_track_nees_brand.size() << ",\n"
     << "  \"spin_track_nees_trajectory_mean\": " << io::jsonNumber(mean(spin_track_nees_trajectory)) << ",\n"
     << "  \"spin_tracks_trajectory\": " << spin_track_nees_trajectory.size() << ",\n"
     << "  \"tracking_error_median_px\": " << io::jsonNumber(quantile(tracking_errors_px, 0.5)) << ",\n"
     << "  \"tracking_error_p90_px\": " << io::jsonNumber(quantile(tracking_errors_px, 0.9)) << ",\n"
     << "  \"tracking_error_max_px\": " << io::jsonNumber(quantile(tracking_errors_px, 1.0)) << ",\n"
     << "  \"tracking_frames\": " << tracking_errors_px.size() << ",\n"
     << "  \"tracking_lock_share\": " << io::jsonNumber(trackingLockShare()) << ",\n"
     << "  \"spin_brand_share\": "
     << io::jsonNumber(spin_messages > 0 ? double(spin_brand_messages) / spin_messages : NAN) << ",\n"
     << "  \"shots_predicted\": " << shots_predicted << ",\n"
     << "  \"shots_tracked\": " << shots_tracked << ",\n"
     << "  \"predictions\": " << predictions << ",\n"
     << "  \"bounce_lead_s\": " << io::jsonNumber(config.bounce_lead) << ",\n"
     << "  \"hit_lead_s\": " << io::jsonNumber(config.hit_lead) << ",\n"
     << "  \"rebound_restitution_learnt\": "
     << (has_rebound ? io::jsonNumber(rebound_restitution) : std::string("null")) << ",\n"
     << "  \"rebound_friction_learnt\": "
     << (has_rebound ? io::jsonNumber(rebound_friction) : std::string("null")) << ",\n"
     << "  \"rebound_bounces_used\": " << (has_rebound ? rebound_samples : 0) << "\n"
     << "}\n";
  return os.str();
}

std::string ScoreSummary::table() const {
  auto mm = [](double v) {
    char b[32];
    if (!std::isfinite(v)) return std::string("n/a");
    std::snprintf(b, sizeof(b), "%.1f", 1e3 * v);
    return std::string(b);
  };
  auto one = [](double v) {
    char b[32];
    if (!std::isfinite(v)) return std::string("n/a");
    std::snprintf(b, sizeof(b), "%.1f", v);
    return std::string(b);
  };
  std::ostringstream os;
  os << "topspin demo: " << shots << " shots, " << shots_tracked
     << " tracked (bounce and hit predicted), " << shots_predicted << " with predictions, "
     << predictions << " predictions\n";
  char line[256];
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", "metric", "median", "p90");
  os << line;
  char label[80];
  std::snprintf(label, sizeof(label), "bounce point error (x,y), %.0f ms ahead [mm]",
                1e3 * config.bounce_lead);
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", label,
                mm(quantile(bounce_errors, 0.5)).c_str(), mm(quantile(bounce_errors, 0.9)).c_str());
  os << line;
  std::snprintf(label, sizeof(label), "hit point error, %.0f ms ahead [mm]", 1e3 * config.hit_lead);
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", label,
                mm(quantile(hit_errors, 0.5)).c_str(), mm(quantile(hit_errors, 0.9)).c_str());
  os << line;
  std::snprintf(label, sizeof(label), "hit point error, %.0f ms after the bounce [mm]",
                1e3 * config.after_bounce);
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", label,
                mm(quantile(hit_errors_after_bounce, 0.5)).c_str(),
                mm(quantile(hit_errors_after_bounce, 0.9)).c_str());
  os << line;
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s   (max %s; filter restarts in a shot: %d)\n",
                "first prediction after the bounce [ms]",
                mm(quantile(prediction_gaps_after_bounce, 0.5)).c_str(),
                mm(quantile(prediction_gaps_after_bounce, 0.9)).c_str(),
                mm(quantile(prediction_gaps_after_bounce, 1.0)).c_str(), filter_restarts);
  os << line;
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", "spin rate error [%]",
                one(quantile(spin_rate_pct, 0.5)).c_str(), one(quantile(spin_rate_pct, 0.9)).c_str());
  os << line;
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", "spin axis error (spin >= 50 rad/s) [deg]",
                one(quantile(spin_axis_deg, 0.5)).c_str(), one(quantile(spin_axis_deg, 0.9)).c_str());
  os << line;
  if (!tracking_errors_px.empty()) {
    std::snprintf(line, sizeof(line), "  %-46s %10s %10s   (max %s; %zu locked frames)\n",
                  "pan-tilt tracking error [px]", one(quantile(tracking_errors_px, 0.5)).c_str(),
                  one(quantile(tracking_errors_px, 0.9)).c_str(),
                  one(quantile(tracking_errors_px, 1.0)).c_str(), tracking_errors_px.size());
    os << line;
  }
  if (tracking_seen_frames > 0) {
    std::snprintf(line, sizeof(line), "  pan-tilt lock: %d of the %d cycles that saw the ball (%.0f %%)\n",
                  tracking_locked_frames, tracking_seen_frames, 100.0 * trackingLockShare());
    os << line;
  }
  if (spin_messages > 0) {
    std::snprintf(line, sizeof(line), "  spin messages from the brand: %d of %d (%.0f %%)\n",
                  spin_brand_messages, spin_messages, 100.0 * spin_brand_messages / spin_messages);
    os << line;
  }
  if (!spin_nees.empty()) {
    std::snprintf(line, sizeof(line), "  spin NEES over %zu spin messages: mean %.2f, median %.2f (3 expected)\n",
                  spin_nees.size(), mean(spin_nees), quantile(spin_nees, 0.5));
    os << line;
  }
  if (!spin_track_nees.empty()) {
    std::snprintf(line, sizeof(line),
                  "  spin NEES per track (%zu: %zu brand, %zu trajectory; last message): mean %.2f "
                  "(95 %% interval %.2f-%.2f), median %.2f, above 7.81: %.0f %%\n",
                  spin_track_nees.size(), spin_track_nees_brand.size(),
                  spin_track_nees_trajectory.size(), mean(spin_track_nees), spinTrackNeesLo95(),
                  spinTrackNeesHi95(), quantile(spin_track_nees, 0.5), 100.0 * above95(spin_track_nees));
    os << line;
  }
  if (!triangulation_errors.empty()) {
    std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", "", "rmse", "p90");
    os << line;
    char rm[32];
    std::snprintf(rm, sizeof(rm), "%.2f", 1e3 * triangulationRmse());
    std::snprintf(label, sizeof(label), "triangulation error, %zu observations [mm]",
                  triangulation_errors.size());
    std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", label, rm,
                  mm(quantile(triangulation_errors, 0.9)).c_str());
    os << line;
  }
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", "", "p50", "p99");
  os << line;
  char lat[2][32];
  std::snprintf(lat[0], sizeof(lat[0]), "%.3f", 1e3 * quantile(latencies, 0.5));
  std::snprintf(lat[1], sizeof(lat[1]), "%.3f", 1e3 * quantile(latencies, 0.99));
  std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", 
                latency_from_images ? "latency images -> prediction, wall [ms]"
                                    : "latency observation -> prediction [ms]",
                latencies.empty() ? "n/a" : lat[0], latencies.empty() ? "n/a" : lat[1]);
  os << line;
  if (!wake_latencies.empty()) {
    std::snprintf(lat[0], sizeof(lat[0]), "%.3f", 1e3 * quantile(wake_latencies, 0.5));
    std::snprintf(lat[1], sizeof(lat[1]), "%.3f", 1e3 * quantile(wake_latencies, 0.99));
    std::snprintf(line, sizeof(line), "  %-46s %10s %10s\n", "bare thread wake-up (probe), wall [ms]",
                  lat[0], lat[1]);
    os << line;
  }
  if (has_rebound) {
    std::snprintf(line, sizeof(line), "  rebound learnt online (%s): e %.3f, mu %.3f from %d bounces\n",
                  rebound_model.c_str(), rebound_restitution, rebound_friction, rebound_samples);
    os << line;
  }
  return os.str();
}

}  // namespace eval
}  // namespace topspin
