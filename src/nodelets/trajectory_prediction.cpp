/// @file topspin/TrajectoryPrediction: the EKF (estimation::BallEkf) on /topspin/observation with
/// spin from /topspin/spin when available (or from the trajectory, spin as state); publishes
/// /topspin/state, /topspin/prediction and /topspin/markers; serves /topspin/predict_trajectory.
/// Thin: validation in bridge::fromMsg, filtering and prediction in estimation::. While someone
/// subscribes to `frame_timing`, each prediction's wall times (observation callback entry,
/// prediction published) are published there (FrameTiming, keyed by the observation's stamp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <topspin/FrameTiming.h>
#include <topspin/PredictTrajectory.h>
#include <topspin/PredictionConfig.h>

#include "topspin/estimation/ekf.h"
#include "topspin/estimation/plausibility.h"
#include "topspin/estimation/predictor.h"
#include "topspin/io/stamp_gate.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/markers.h"
#include "topspin/ros/node_params.h"
#include "topspin/ros/prediction_params.h"
#include "topspin/ros/prediction_reconfigure.h"

namespace topspin {
namespace nodelets {

class TrajectoryPrediction : public nodelet::Nodelet {
 private:
  void onInit() override;
  bool readParameters(std::string* error);
  void rebuildFilter();
  void onObservation(const topspin::BallObservation::ConstPtr& msg);
  void onSpin(const topspin::BallSpin::ConstPtr& msg);
  void onRebound(const topspin::ReboundParameters::ConstPtr& msg);
  void onReconfigure(topspin::PredictionConfig& config, uint32_t level);
  bool onPredict(topspin::PredictTrajectory::Request& req,
                 topspin::PredictTrajectory::Response& res);
  void onWatchdog(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  /// Transforms an observation into params_.frame; false (with *error) when tf cannot.
  bool toFilterFrame(bridge::Observation* o, std::string* error);
  estimation::PredictionRequest request() const;
  /// A warning throttled per problem (`key`), so distinct problems are each reported [2 s].
  void warnThrottled(const std::string& key, const std::string& text);
  std::map<std::string, ros::WallTime> last_warn_;
  topspin::BallState stateMessage() const;

  bridge::PredictionParams params_;
  physics::Model model_;
  std::unique_ptr<estimation::BallEkf> ekf_;
  std::mutex mutex_;
  bool filter_dirty_ = false;
  int id_base_ = 0;          ///< trajectory ids stay unique across filter rebuilds
  int last_id_ = -1;
  int track_length_ = 0;     ///< observations in the current flight
  double last_t_ = -1.0;     ///< stamp of the last accepted-for-processing observation [s]
  /// Stamp gates of the two live inputs against ros::Time::now() (issue 20: a future stamp
  /// never becomes "last"; a replay or a new clock restarts the order).
  io::StampGate obs_gate_, spin_gate_;
  /// No prediction from an observation more than max_input_lag_s later than the stream's usual
  /// lag (issue 19: the backlog a link outage delivers at once is filtered, its predictions
  /// held back).
  io::FreshnessGate fresh_;
  double held_excess_max_ = 0.0;  ///< largest lateness held back since the last diagnostics [s]
  /// Observations / spins refused by their gate since start; lagging observations.
  long n_nonfinite_ = 0;     ///< states/predictions not published: non-finite (total)
  long n_refused_requests_ = 0;  ///< predict_trajectory requests refused as implausible (total)
  long n_stamp_future_ = 0, n_stamp_order_ = 0, n_lagging_ = 0;
  double max_lag_ = 0.0;     ///< largest observation lag since the last diagnostics [s]
  /// Smallest observation lag (now - stamp) since the last diagnostics [s]: the transport
  /// latency plus this PC's clock minus the sender's; below 0 the sender's clock is ahead
  /// (issue 19: camera PC and control PC; docs/design/two_machines.md).
  double min_lag_ = std::numeric_limits<double>::infinity();
  long n_ahead_ = 0;         ///< accepted observations stamped ahead of this clock (total)
  ros::WallTime last_rx_;    ///< when the last observation arrived
  std::vector<geometry_msgs::Point> recent_;  ///< observations of this flight (rviz)
  bool have_spin_ = false;
  bridge::Spin spin_;
  /// Filter counters (restarts, bounces kept by a hypothesis) since start: totals_ holds those
  /// of the filters before the current one and of the current one up to counted_.
  estimation::EkfCounters totals_, counted_;
  static void addCounters(const estimation::EkfCounters& now, const estimation::EkfCounters& base,
                          estimation::EkfCounters* total);
  // Statistics for diagnostics (since the last diagnostic update).
  int n_obs_ = 0, n_gated_ = 0, n_invalid_ = 0, n_pred_ = 0;
  double max_compute_ = 0.0, sum_compute_ = 0.0;
  ros::WallTime stats_since_;

  ros::Subscriber obs_sub_, spin_sub_, rebound_sub_;
  ros::Publisher state_pub_, pred_pub_, markers_pub_, table_pub_, timing_pub_;
  ros::ServiceServer predict_srv_;
  ros::Timer watchdog_;
  std::unique_ptr<dynamic_reconfigure::Server<topspin::PredictionConfig>> reconfigure_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
};

bool TrajectoryPrediction::readParameters(std::string* error) {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  *error = set.read(getPrivateNodeHandle());
  if (!error->empty()) return false;
  *error = bridge::checkStampGate(params_.stamps);
  if (!error->empty()) return false;
  if (!bridge::loadModelParam(params_.model, params_.setup, &model_, error)) return false;
  obs_gate_.setConfig(params_.stamps);
  spin_gate_.setConfig(params_.stamps);
  fresh_.setMaxLag(params_.max_input_lag_s);
  return true;
}

void TrajectoryPrediction::rebuildFilter() {
  if (ekf_) {
    id_base_ += ekf_->trajectoryId() + 1;
    addCounters(ekf_->counters(), counted_, &totals_);
  }
  counted_ = estimation::EkfCounters{};
  ekf_ = std::make_unique<estimation::BallEkf>(model_, params_.ekf);
  filter_dirty_ = false;
  track_length_ = 0;
  last_id_ = -1;
}

void TrajectoryPrediction::addCounters(const estimation::EkfCounters& now,
                                       const estimation::EkfCounters& base,
                                       estimation::EkfCounters* total) {
  total->observations += now.observations - base.observations;
  total->gated += now.gated - base.gated;
  total->bounces_predicted += now.bounces_predicted - base.bounces_predicted;
  total->bounces_by_hypothesis += now.bounces_by_hypothesis - base.bounces_by_hypothesis;
  total->hypothesis_searches += now.hypothesis_searches - base.hypothesis_searches;
  total->restarts_gap += now.restarts_gap - base.restarts_gap;
  total->restarts_rejected += now.restarts_rejected - base.restarts_rejected;
}

void TrajectoryPrediction::onInit() {
  std::string error;
  if (!readParameters(&error)) {
    NODELET_FATAL("TrajectoryPrediction: %s", error.c_str());
    throw std::runtime_error(error);
  }
  rebuildFilter();
  ros::NodeHandle& nh = getNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  state_pub_ = nh.advertise<topspin::BallState>("state", params_.output_queue);
  pred_pub_ = nh.advertise<topspin::PredictedTrajectory>("prediction", params_.output_queue);
  markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("markers", 10);
  timing_pub_ = nh.advertise<topspin::FrameTiming>("frame_timing", 200);
  table_pub_ = nh.advertise<visualization_msgs::MarkerArray>("markers/table", 1, true);
  table_pub_.publish(bridge::tableMarkers(model_.table, params_.frame));
  obs_sub_ = nh.subscribe("observation", 200, &TrajectoryPrediction::onObservation, this,
                          ros::TransportHints().tcpNoDelay());
  spin_sub_ = nh.subscribe("spin", 20, &TrajectoryPrediction::onSpin, this);
  if (params_.use_rebound_parameters)
    rebound_sub_ = nh.subscribe("rebound/parameters", 1, &TrajectoryPrediction::onRebound, this);
  predict_srv_ = nh.advertiseService("predict_trajectory", &TrajectoryPrediction::onPredict, this);
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<topspin::PredictionConfig>>(
      getPrivateNodeHandle());
  reconfigure_->setCallback(
      [this](topspin::PredictionConfig& c, uint32_t level) { onReconfigure(c, level); });
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, getPrivateNodeHandle(), getName());
  updater_->setHardwareID("topspin");
  updater_->add("trajectory prediction", this, &TrajectoryPrediction::diagnose);
  last_rx_ = stats_since_ = ros::WallTime::now();
  watchdog_ = nh.createTimer(ros::Duration(0.25), &TrajectoryPrediction::onWatchdog, this);
  NODELET_INFO("TrajectoryPrediction: model %s on setup %s (%s), spin %s, hitting plane %s = %.3f m",
               model_.name.c_str(), params_.setup.c_str(), model_.table.net ? "net" : "no net",
               params_.ekf.spin_as_state ? "from the trajectory" : "as input",
               params_.hit_plane_axis.c_str(), params_.request.plane.value);
}

void TrajectoryPrediction::onReconfigure(topspin::PredictionConfig& config, uint32_t) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bridge::PredictionParams before = params_;
  // Each value checked like the parameter (finite, in range); a refused one keeps the old.
  for (const std::string& refused : bridge::applyReconfigure(&config, &params_))
    NODELET_WARN("TrajectoryPrediction: dynamic_reconfigure refused, old value kept: %s",
                 refused.c_str());
  const bool filter_changed = before.ekf.gate_chi2 != params_.ekf.gate_chi2 ||
                              before.ekf.accel_noise != params_.ekf.accel_noise ||
                              before.ekf.spin_noise != params_.ekf.spin_noise;
  // The filter restarts with new noise or gate values (a flight in progress is re-acquired).
  if (filter_changed) rebuildFilter();
}

estimation::PredictionRequest TrajectoryPrediction::request() const {
  return bridge::predictionRequest(params_);
}

topspin::BallState TrajectoryPrediction::stateMessage() const {
  bridge::StateInfo info;
  info.trajectory_id = id_base_ + ekf_->trajectoryId();
  info.bounces = ekf_->bounces();
  info.phase = info.bounces > 0 ? topspin::BallState::PHASE_AFTER_BOUNCE
                                : topspin::BallState::PHASE_INCOMING;
  info.spin_valid = params_.ekf.spin_as_state || have_spin_;
  info.nis = ekf_->lastNis();
  return bridge::toMsg(ekf_->state(), ekf_->covariance(), info, params_.frame);
}

bool TrajectoryPrediction::toFilterFrame(bridge::Observation* o, std::string* error) {
  if (o->frame == params_.frame) return true;
  geometry_msgs::TransformStamped tf;
  try {
    tf = tf_buffer_->lookupTransform(params_.frame, o->frame, bridge::toRosTime(o->t));
  } catch (const tf2::TransformException& e) {
    *error = "no transform from '" + o->frame + "' to '" + params_.frame + "': " + e.what();
    return false;
  }
  const Eigen::Isometry3d T = tf2::transformToEigen(tf);
  o->p = T * o->p;
  o->R = T.linear() * o->R * T.linear().transpose();
  o->frame = params_.frame;
  return true;
}

void TrajectoryPrediction::warnThrottled(const std::string& key, const std::string& text) {
  const ros::WallTime now = ros::WallTime::now();
  auto it = last_warn_.find(key);
  if (it != last_warn_.end() && (now - it->second).toSec() < 2.0) return;
  if (last_warn_.size() > 100) last_warn_.clear();  // bounded, whatever the input
  last_warn_[key] = now;
  NODELET_WARN("%s", text.c_str());
}

void TrajectoryPrediction::onObservation(const topspin::BallObservation::ConstPtr& msg) {
  const ros::WallTime t0 = ros::WallTime::now();
  bridge::Observation o;
  std::string error = bridge::fromMsg(*msg, &o);
  std::lock_guard<std::mutex> lock(mutex_);
  last_rx_ = t0;
  ++n_obs_;
  if (!error.empty()) {
    ++n_invalid_;
    warnThrottled(error, "TrajectoryPrediction: dropping observation: " + error);
    return;
  }
  if (!toFilterFrame(&o, &error)) {
    ++n_invalid_;
    warnThrottled("tf " + o.frame, "TrajectoryPrediction: dropping observation: " + error);
    return;
  }
  const double now = ros::Time::now().toSec();
  const io::StampGate::Result g = obs_gate_.check(o.t, now);
  if (!g.accepted()) {
    ++n_invalid_;
    if (g.verdict == io::StampGate::Verdict::kFuture) ++n_stamp_future_;
    if (g.verdict == io::StampGate::Verdict::kNotAfter) ++n_stamp_order_;
    warnThrottled("stamp " + std::to_string(int(g.verdict)),
                  "TrajectoryPrediction: dropping observation: header." +
                      obs_gate_.describe(g, o.t, now));
    return;
  }
  fresh_.observe(o.t, now, g.reset);
  if (g.lagging) {
    ++n_lagging_;
    warnThrottled("lag", "TrajectoryPrediction: observation " + obs_gate_.describe(g, o.t, now));
  }
  max_lag_ = std::max(max_lag_, g.lag);
  min_lag_ = std::min(min_lag_, g.lag);
  if (g.lag < 0.0) {
    // Within max_future_s (else refused above) but still ahead of this clock: no transport is
    // that fast, the sender's clock runs ahead. The filter keys on the stamps regardless.
    ++n_ahead_;
    char text[200];
    std::snprintf(text, sizeof(text),
                  "TrajectoryPrediction: observation stamped %.2f ms ahead of this clock: the "
                  "sender's clock runs ahead (synchronise the clocks: chrony or PTP)",
                  -1e3 * g.lag);
    warnThrottled("ahead", text);
  }
  if (g.reset && o.t <= last_t_) {
    // Stamps went back past the order check (a replay, a restarted clock): a new stream, the
    // filter and spin of the old one do not apply. (A jump forward is a gap the filter
    // restarts on by itself.)
    NODELET_INFO("TrajectoryPrediction: observation stamps went back from %.6f to %.6f (a "
                 "replay or a new clock): restarting the filter", last_t_, o.t);
    rebuildFilter();
    have_spin_ = false;
    spin_gate_.clear();
    last_t_ = -1.0;
  }
  if (filter_dirty_ && (o.t - last_t_ > params_.ekf.max_gap || !ekf_->initialized()))
    rebuildFilter();
  last_t_ = o.t;
  if (have_spin_ && !params_.ekf.spin_as_state && std::abs(o.t - spin_.t) > params_.spin_timeout)
    have_spin_ = false;
  const estimation::UpdateResult r = ekf_->addObservation(o.t, o.p, o.R);
  if (r == estimation::UpdateResult::kInvalid) {
    ++n_invalid_;
    NODELET_WARN_THROTTLE(2.0, "TrajectoryPrediction: the filter refused the observation at %.6f",
                          o.t);
    return;
  }
  if (r == estimation::UpdateResult::kGated) ++n_gated_;
  if (r == estimation::UpdateResult::kHypothesis)
    NODELET_DEBUG("TrajectoryPrediction: bounce kept by a hypothesis at %.6f", o.t);
  if (!ekf_->initialized()) return;
  const int id = id_base_ + ekf_->trajectoryId();
  if (id != last_id_) {
    last_id_ = id;
    track_length_ = 0;
    recent_.clear();
  }
  if (recent_.size() < 2000) recent_.push_back(bridge::toPointMsg(o.p));
  if (r != estimation::UpdateResult::kGated) ++track_length_;
  if (!(ekf_->state().p.allFinite() && ekf_->state().v.allFinite() &&
        ekf_->state().w.allFinite() && ekf_->covariance().allFinite())) {
    // A non-finite figure is never a result: nothing is published and the filter restarts.
    ++n_nonfinite_;
    warnThrottled("nonfinite", "TrajectoryPrediction: the filter state is not finite: "
                               "restarting it, nothing published");
    rebuildFilter();
    return;
  }
  topspin::BallStatePtr state(new topspin::BallState(stateMessage()));
  // A gated observation leaves the filter at its earlier time: the state keeps that stamp
  // (from its own t) so that nobody reads an old state as the ball's position now.
  if (r != estimation::UpdateResult::kGated) state->header.stamp = msg->header.stamp;
  state_pub_.publish(state);
  if (track_length_ < params_.min_track_length || r == estimation::UpdateResult::kGated) return;
  // Built on an observation later than the stream's usual lag by more than max_input_lag_s (a
  // backlog after a link outage): the ball has moved on; a consumer acting on the newest
  // prediction must not get it. The filter has taken the observation (it catches up); nothing
  // is published.
  if (!fresh_.fresh(o.t, now)) {
    held_excess_max_ = std::max(held_excess_max_, fresh_.lastExcess());
    char text[260];
    std::snprintf(text, sizeof(text),
                  "TrajectoryPrediction: prediction held back: its observation arrived %.3f s "
                  "later than the stream's usual lag (%.3f s behind the clock; more than "
                  "max_input_lag_s %.3f s; %ld held back in all): a link outage's backlog?",
                  fresh_.lastExcess(), fresh_.lastLag(), params_.max_input_lag_s, fresh_.held());
    warnThrottled("held", text);
    return;
  }
  const estimation::Prediction p =
      estimation::predict(model_, ekf_->state(), ekf_->covariance(), request());
  if (!p.ok) {
    if (p.message.find("not finite") != std::string::npos) ++n_nonfinite_;
    NODELET_WARN_THROTTLE(2.0, "TrajectoryPrediction: no prediction: %s", p.message.c_str());
    return;
  }
  const estimation::PredictionRequest req = request();
  topspin::PredictedTrajectoryPtr out(
      new topspin::PredictedTrajectory(bridge::toMsg(p, *state, req.plane, params_.frame)));
  out->header.stamp = msg->header.stamp;
  const double compute = (ros::WallTime::now() - t0).toSec();
  out->compute_time = compute;
  pred_pub_.publish(out);
  if (timing_pub_.getNumSubscribers() > 0) {
    topspin::FrameTimingPtr timing(new topspin::FrameTiming);
    timing->header.stamp = msg->header.stamp;
    timing->full_frame_searches = -1;
    timing->stages = {"prediction_entry", "prediction_published"};
    timing->wall_times = {t0.toSec(), ros::WallTime::now().toSec()};
    timing_pub_.publish(timing);
  }
  ++n_pred_;
  sum_compute_ += compute;
  max_compute_ = std::max(max_compute_, compute);
  if (markers_pub_.getNumSubscribers() > 0) {
    visualization_msgs::MarkerArray markers = bridge::predictionMarkers(*out);
    markers.markers.push_back(bridge::observationMarker(recent_, params_.frame));
    markers_pub_.publish(markers);
  }
}

void TrajectoryPrediction::onSpin(const topspin::BallSpin::ConstPtr& msg) {
  bridge::Spin s;
  const std::string error = bridge::fromMsg(*msg, &s);
  if (!error.empty()) {
    NODELET_WARN_THROTTLE(2.0, "TrajectoryPrediction: dropping spin: %s", error.c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = ros::Time::now().toSec();
  // A spin may repeat the stamp of the last one (one estimate per frame), so the gate sees the
  // stamp only when it moved; an equal stamp replaces the spin.
  if (!(have_spin_ && s.t == spin_.t)) {
    const io::StampGate::Result g = spin_gate_.check(s.t, now);
    if (!g.accepted()) {
      if (g.verdict == io::StampGate::Verdict::kFuture) ++n_stamp_future_;
      if (g.verdict == io::StampGate::Verdict::kNotAfter) ++n_stamp_order_;
      warnThrottled("spin stamp " + std::to_string(int(g.verdict)),
                    "TrajectoryPrediction: dropping spin: header." +
                        spin_gate_.describe(g, s.t, now));
      return;
    }
  }
  spin_ = s;
  have_spin_ = true;
  if (ekf_->initialized() && !params_.ekf.spin_as_state) ekf_->setSpin(s.w, s.cov, s.t);
}

void TrajectoryPrediction::onRebound(const topspin::ReboundParameters::ConstPtr& msg) {
  rebound::ReboundParams p = model_.rebound;
  const std::string error = bridge::fromMsg(*msg, &p);
  if (!error.empty()) {
    NODELET_WARN_THROTTLE(2.0, "TrajectoryPrediction: dropping rebound parameters: %s",
                          error.c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  model_.rebound = p;
  filter_dirty_ = true;  // the filter takes them at the next flight
}

bool TrajectoryPrediction::onPredict(topspin::PredictTrajectory::Request& req,
                                     topspin::PredictTrajectory::Response& res) {
  res.success = false;
  if (!(req.horizon > 0.0 && req.horizon <= 10.0)) {
    res.message = "horizon must be in (0, 10] s";
    return true;
  }
  if (req.plane_enabled) {
    if (req.plane_axis > topspin::PredictedTrajectory::PLANE_Z) {
      res.message = "plane_axis must be PLANE_X (0) or PLANE_Z (1)";
      return true;
    }
    if (!std::isfinite(req.plane_value) || std::abs(req.plane_value) > 3.0) {
      res.message = "plane_value must be finite and within 3 m of the table centre";
      return true;
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  physics::BallState s;
  estimation::StateCovariance P;
  topspin::BallState start;
  if (req.use_latest) {
    if (!ekf_->initialized()) {
      res.message = "no filtered state yet (no ball tracked)";
      return true;
    }
    start = stateMessage();
    s = ekf_->state();
    P = ekf_->covariance();
  } else {
    bridge::StateInfo info;
    const std::string error = bridge::fromMsg(req.state, &s, &P, &info);
    if (!error.empty()) {
      res.message = "state: " + error;
      return true;
    }
    if (req.state.header.frame_id != params_.frame) {
      res.message = "state.header.frame_id must be '" + params_.frame + "'";
      return true;
    }
    start = req.state;
  }
  // Refused with the reason, never answered with an arc of NaN (issue 20 item 4).
  const std::string implausible = estimation::implausibleState(s);
  if (!implausible.empty()) {
    ++n_refused_requests_;
    res.message = std::string(req.use_latest ? "latest state: " : "state: ") + implausible;
    return true;
  }
  estimation::PredictionRequest r = request();
  r.horizon = req.horizon;
  r.plane.enabled = req.plane_enabled;
  r.plane.axis = req.plane_axis == topspin::PredictedTrajectory::PLANE_Z
                     ? physics::HitPlane::Axis::kZ
                     : physics::HitPlane::Axis::kX;
  r.plane.value = req.plane_value;
  const estimation::Prediction p = estimation::predict(model_, s, P, r);
  if (!p.ok) {
    if (p.message.find("not finite") != std::string::npos) ++n_nonfinite_;
    res.message = p.message.empty() ? "prediction failed" : p.message;
    return true;
  }
  res.trajectory = bridge::toMsg(p, start, r.plane, params_.frame);
  res.success = true;
  return true;
}

void TrajectoryPrediction::onWatchdog(const ros::TimerEvent&) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double silent = (ros::WallTime::now() - last_rx_).toSec();
    if (silent > params_.silent_timeout) {
      char text[200];
      std::snprintf(text, sizeof(text),
                    "TrajectoryPrediction: no message on %s for %.1f s (silent input)",
                    obs_sub_.getTopic().c_str(), silent);
      warnThrottled("silent", text);
    }
  }
  updater_->update();
}

void TrajectoryPrediction::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::WallTime now = ros::WallTime::now();
  const double dt = std::max(1e-6, (now - stats_since_).toSec());
  const double gated = n_obs_ > 0 ? double(n_gated_) / n_obs_ : 0.0;
  const double silent = (now - last_rx_).toSec();
  stat.add("observation rate [Hz]", n_obs_ / dt);
  stat.add("prediction rate [Hz]", n_pred_ / dt);
  stat.add("gating ratio [-]", gated);
  stat.add("invalid observations", n_invalid_);
  stat.add("mean compute latency [ms]", n_pred_ > 0 ? 1e3 * sum_compute_ / n_pred_ : 0.0);
  stat.add("max compute latency [ms]", 1e3 * max_compute_);
  stat.add("tracking", ekf_->initialized());
  estimation::EkfCounters total = totals_;
  addCounters(ekf_->counters(), counted_, &total);
  stat.add("bounces predicted (total)", total.bounces_predicted);
  stat.add("bounces kept by a hypothesis (total)", total.bounces_by_hypothesis);
  stat.add("bounce hypothesis searches (total)", total.hypothesis_searches);
  stat.add("restarts after gated observations (total)", total.restarts_rejected);
  stat.add("restarts after a gap (total)", total.restarts_gap);
  stat.add("non-finite states or predictions, not published (total)", n_nonfinite_);
  stat.add("implausible prediction requests refused (total)", n_refused_requests_);
  stat.add("stamps ahead of the clock, dropped (total)", n_stamp_future_);
  stat.add("stamps out of order, dropped (total)", n_stamp_order_);
  stat.add("stamp order restarts (total)", obs_gate_.resets());
  stat.add("lagging observations (total)", n_lagging_);
  stat.add("max observation lag [s]", max_lag_);
  // The clock offset estimate: the smallest lag is transport + (this clock - sender's clock),
  // so the sender's clock is at least -min lag ahead when that is positive.
  const bool have_lag = std::isfinite(min_lag_);
  stat.add("min observation lag [ms] (transport + clock offset)", have_lag ? 1e3 * min_lag_ : 0.0);
  stat.add("sender clock ahead by at least [ms]", have_lag ? std::max(0.0, -1e3 * min_lag_) : 0.0);
  stat.add("stamps ahead of the clock, accepted (total)", n_ahead_);
  const long held = fresh_.takeWindow();
  stat.add("predictions held back: input later than max_input_lag_s", held);
  stat.add("predictions held back (total)", fresh_.held());
  stat.add("max input lateness held back [s]", held_excess_max_);
  const double usual = fresh_.baseline();
  stat.add("usual observation lag [ms] (smallest, last 10 s)",
           std::isfinite(usual) ? 1e3 * usual : 0.0);
  if (held > 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "predictions held back: their observations came later than the usual lag by "
                 "more than max_input_lag_s (a link outage's backlog?)");
  else if (silent > params_.silent_timeout)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no observations (silent input)");
  else if (gated > 0.2)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "many observations gated");
  else if (max_lag_ > params_.stamps.max_lag_s)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "observations lag the clock");
  else if (have_lag && min_lag_ < 0.0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "observation stamps ahead of this clock (the sender's clock runs ahead)");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
  n_obs_ = n_gated_ = n_invalid_ = n_pred_ = 0;
  sum_compute_ = max_compute_ = max_lag_ = held_excess_max_ = 0.0;
  min_lag_ = std::numeric_limits<double>::infinity();
  stats_since_ = now;
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::TrajectoryPrediction, nodelet::Nodelet)
