/// @file topspin/BallSimulator: the embedded default scene. Flies shots with the core simulator
/// (sim::LiveScene) and publishes what the camera system would: BallObservation at the camera
/// rate with noise, drops and outliers, the ground truth, and the static camera frames on tf2.
/// Time is ros::Time, so it follows /use_sim_time (a /clock from rosbag or a simulator).
/// Every camera frame of the positions mode ends with a sensor_msgs/TimeReference on
/// sim/frame_time (while someone subscribes), so a tool that drives /clock can advance it in
/// lockstep with the frames (test/rostest/record_playback.py).
/// Image mode (~render_images): each frame's stereo pair is rendered (sim::SceneRenderer, the
/// exposure centred on the stamp) and published as Image + CameraInfo per position camera
/// (<name>/image_raw, <name>/camera_info, what topspin/StereoTriangulation reads) instead of
/// the observation. Rendering is slower than real time, so in image mode the simulator drives
/// /clock itself (run with /use_sim_time): it advances the clock one frame at a time, after
/// the pipeline has answered the frame (its prediction, or a 0.1 s wall timeout), and
/// publishes the wall time from images available (just before their publication) to
/// prediction received (its subscriber callback) on
/// sim/pipeline_latency [s] (and both wall times on frame_timing, FrameTiming, while someone
/// subscribes). Between frames it wakes an idle probe thread (io::WakeProbe) and publishes how
/// long the bare wake-up took on sim/wake_latency [s]: the platform's share of each hand-over.
/// Return planning (issue 21): it keeps the racket commands (racket_command) and, once a shot
/// is over, executes on the shot's TRUE ball at the hitting plane the last command planned at
/// least ~return_lead before the contact (sim::ReturnExecutor: the racket law, execution noise
/// ~return_angle_sigma / ~return_speed_sigma, the return flown through the world model over
/// the real table) and publishes the landing on sim/return_landing (ReturnLanding).
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include <cv_bridge/cv_bridge.h>
#include <image_transport/image_transport.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/TimeReference.h>
#include <std_msgs/Float64.h>
#include <topspin/FrameTiming.h>
#include <topspin/PredictedTrajectory.h>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <ros/spinner.h>
#include <std_msgs/Empty.h>
#include <std_msgs/Int32.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <topspin/RacketCommand.h>
#include <topspin/ReturnLanding.h>
#include <topspin/ShotTruth.h>

#include "topspin/io/wake_probe.h"
#include "topspin/physics/model.h"
#include "topspin/ros/camera_frames.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/node_params.h"
#include "topspin/ros/simulator_params.h"
#include "topspin/ros/pan_tilt_heads.h"
#include "topspin/ros/stereo_params.h"
#include "topspin/sim/live_scene.h"
#include "topspin/sim/render.h"
#include "topspin/sim/return_score.h"
#include "topspin/sim/start_gate.h"
#include "topspin/vision/camera.h"

namespace topspin {
namespace nodelets {

class BallSimulator : public nodelet::Nodelet {
 public:
  ~BallSimulator() override;

 private:
  void onInit() override;
  /// Image mode: the renderer, publishers and the clock-driving thread.
  void startImageMode();
  void imageLoop();
  /// Everything a frame publishes besides the measurement (truth, true state, spin,
  /// finished); returns the frame.
  sim::LiveFrame step(double t);
  /// Renders and publishes the frame's images; returns the wall time just before the first
  /// publish (the images available to the pipeline: where its latency starts).
  ros::WallTime publishImages(double t, const sim::LiveFrame& f);
  void onPrediction(const topspin::PredictedTrajectory::ConstPtr& m);
  /// Reads and validates every parameter; false (with *error) on the first bad one.
  bool readParameters(std::string* error);
  void tick(const ros::TimerEvent&);
  /// One camera frame of the positions mode at time t: the heads, then the observation.
  void publishFrame(double t);
  void publishObservation(double t, const sim::LiveFrame& f);
  /// Positions mode: the next frame on the camera's grid (t0 + k / rate_hz) [s]; 0 = none yet.
  double next_frame_ = 0.0;
  void publishTruth();
  /// Executes the racket command of the last shot that reached the hitting plane and
  /// publishes its landing (once per shot).
  void executeReturn();
  void onRacketCommand(const topspin::RacketCommand::ConstPtr& m);

  bridge::SimulatorParams params_;
  physics::Model model_;
  std::unique_ptr<sim::LiveScene> scene_;
  ros::Publisher observation_pub_, truth_pub_, true_state_pub_, spin_pub_, finished_pub_;
  ros::Timer timer_;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_tf_;
  bool finished_ = false;
  /// The first shot after ~start_delay, or (~wait_for_start) after a message on sim/start.
  std::unique_ptr<sim::StartGate> gate_;
  ros::Subscriber start_sub_;
  /// Return planning: the simulator's racket (commands arrive on the subscriber's thread).
  std::unique_ptr<sim::ReturnExecutor> returns_;
  std::mutex returns_mutex_;
  ros::Subscriber command_sub_;
  ros::Publisher landing_pub_;
  /// Positions mode: one sensor_msgs/TimeReference per camera frame once it is published
  /// (with or without a ball in it), while someone subscribes.
  ros::Publisher frame_time_pub_;
  bool hit_pending_ = false;  ///< the current shot's hit is not executed yet
  physics::BallState pending_hit_;
  std::string pending_id_;
  int pending_index_ = -1;

  // Image mode.
  std::unique_ptr<sim::SceneRenderer> renderer_;
  std::mt19937_64 render_rng_;
  std::unique_ptr<image_transport::ImageTransport> it_;
  std::vector<image_transport::Publisher> image_pubs_;
  std::vector<ros::Publisher> info_pubs_;
  ros::Publisher clock_pub_, latency_pub_, timing_pub_, wake_pub_;
  /// The prediction that ends a frame's latency is received on its own queue and thread, as
  /// a robot's controller would receive it: the figure is the pipeline's latency, not the
  /// time the harness's callback waits for a worker of the manager's pool (which the trackers,
  /// the planner and the scorer, all woken by the same prediction, share).
  ros::CallbackQueue prediction_queue_;
  std::unique_ptr<ros::AsyncSpinner> prediction_spinner_;
  ros::Subscriber prediction_sub_;
  /// The thread wake-up probe, pinged once per answered frame (created with the loop's
  /// scheduling, as the manager's worker threads are).
  std::unique_ptr<io::WakeProbe> probe_;
  std::vector<double> wake_latencies_;  ///< per ping [s] (logged with the slowest frames)
  std::thread loop_;
  std::atomic<bool> stop_{false};
  std::mutex wait_mutex_;
  std::condition_variable predicted_;
  std::int64_t last_predicted_us_ = -1;  ///< stamp of the last prediction received [us]
  double last_compute_ = 0.0;  ///< its compute_time (EKF update + prediction) [s]
  /// When it arrived (in the subscriber callback, not when the render thread woke up).
  ros::WallTime last_received_;
  /// Per answered frame: latency [s], time since launch [s], prediction compute time [s];
  /// the slowest are logged when the shots are done (where the latency tail comes from).
  struct FrameLatency {
    double latency, since_launch, bounce_since_launch, compute;
  };
  std::vector<FrameLatency> frame_latencies_;
  void logSlowestFrames();

  /// ~render_pantilt: the two simulated pan-tilt heads (src/ros/pan_tilt_heads.cpp).
  std::unique_ptr<bridge::PanTiltHeadsSim> heads_;
  void stepHeads(double t, const sim::LiveFrame& f);
  /// true: the render thread at normal scheduling; false: back at the manager's (the
  /// scheduling it started with, kept in transport_policy_ / transport_param_).
  void renderPriority(bool render);
  int transport_policy_ = SCHED_OTHER;
  sched_param transport_param_{};
};

namespace {
std::int64_t stampKey(double t) { return std::llround(t * 1e6); }
constexpr double kFrameTimeout = 0.1;  ///< longest wall wait for the pipeline's answer [s]
}  // namespace

BallSimulator::~BallSimulator() {
  stop_ = true;
  predicted_.notify_all();
  if (loop_.joinable()) loop_.join();
  prediction_sub_.shutdown();
  if (prediction_spinner_) prediction_spinner_->stop();
}

bool BallSimulator::readParameters(std::string* error) {
  bridge::ParamSet set;
  bridge::declare(&params_, &set);
  *error = set.read(getPrivateNodeHandle());
  if (!error->empty()) return false;
  if (params_.shots.speed_max < params_.shots.speed_min) {
    *error = "parameter ~speed_max must be >= ~speed_min";
    return false;
  }
  if (params_.shots.spin_max < params_.shots.spin_min) {
    *error = "parameter ~spin_max must be >= ~spin_min";
    return false;
  }
  if (!bridge::loadModelParam(params_.model, params_.setup, &model_, error)) return false;
  return true;
}

void BallSimulator::onInit() {
  std::string error;
  if (!readParameters(&error)) {
    NODELET_FATAL("BallSimulator: %s", error.c_str());
    throw std::runtime_error(error);
  }
  ros::NodeHandle& nh = getNodeHandle();
  // 1000 (6.7 s at 150 Hz): a recorder in another process that falls behind on a loaded
  // machine gets every observation (the outgoing queue drops its oldest when full).
  observation_pub_ = nh.advertise<topspin::BallObservation>("observation", 1000);
  truth_pub_ = nh.advertise<topspin::ShotTruth>("sim/truth", 20, true);
  true_state_pub_ = nh.advertise<topspin::BallState>("sim/true_state", 100);
  frame_time_pub_ = nh.advertise<sensor_msgs::TimeReference>("sim/frame_time", 1000);
  spin_pub_ = nh.advertise<topspin::BallSpin>("spin", 20);
  finished_pub_ = nh.advertise<std_msgs::Int32>("sim/finished", 1, true);
  sim::ShotConfig shots;
  sim::ReturnExecutionConfig exec;
  bridge::simulatorConfigs(params_, &shots, &exec);
  // The simulated racket is the default racket law (that of config/return_planner.yaml).
  try {
    returns_ = std::make_unique<sim::ReturnExecutor>(model_, rebound::RacketParams{}, exec);
  } catch (const std::exception& e) {
    NODELET_FATAL("BallSimulator: %s", e.what());
    throw;
  }
  landing_pub_ = nh.advertise<topspin::ReturnLanding>("sim/return_landing", 100);
  command_sub_ = nh.subscribe("racket_command", 200, &BallSimulator::onRacketCommand, this);
  gate_ = std::make_unique<sim::StartGate>(params_.start_delay, params_.wait_for_start);
  if (params_.wait_for_start)
    start_sub_ = nh.subscribe<std_msgs::Empty>("sim/start", 1,
                                               [this](const std_msgs::Empty::ConstPtr&) {
                                                 if (!gate_->triggered())
                                                   NODELET_INFO("BallSimulator: start trigger");
                                                 gate_->trigger();
                                               });

  static_tf_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  if (!params_.cameras_file.empty()) {
    std::vector<geometry_msgs::TransformStamped> frames;
    error = bridge::loadCameraFrames(params_.cameras_file, &frames);
    if (!error.empty()) {
      NODELET_FATAL("BallSimulator: parameter ~cameras_file: %s", error.c_str());
      throw std::runtime_error(error);
    }
    for (auto& f : frames) f.header.stamp = ros::Time::now();
    static_tf_->sendTransform(frames);
  }

  const sim::MeasurementConfig& meas = params_.measurement;
  // Under /use_sim_time the clock may still be zero here: the scene starts on the first tick.
  try {
    scene_ = std::make_unique<sim::LiveScene>(model_, shots, meas, params_.gap_s, 0.0);
  } catch (const std::exception& e) {
    NODELET_FATAL("BallSimulator: %s", e.what());
    throw;
  }
  if (params_.render_pantilt) {
    try {
      heads_ = std::make_unique<bridge::PanTiltHeadsSim>(nh, getPrivateNodeHandle(), params_.frame,
                                                         static_cast<std::uint64_t>(params_.seed));
    } catch (const std::exception& e) {
      NODELET_FATAL("BallSimulator: %s", e.what());
      throw;
    }
  }
  if (params_.render_images) {
    startImageMode();
    return;
  }
  timer_ = nh.createTimer(ros::Duration(1.0 / params_.measurement.rate_hz), &BallSimulator::tick,
                          this);
  NODELET_INFO("BallSimulator: %s shots at %.0f Hz, noise %.1f mm, model %s; %s",
               params_.shots.shots > 0 ? std::to_string(params_.shots.shots).c_str() : "endless",
               params_.measurement.rate_hz, 1e3 * params_.measurement.noise_sigma,
               model_.name.c_str(), gate_->describe().c_str());
}

void BallSimulator::startImageMode() {
  const auto fail = [this](const std::string& e) {
    NODELET_FATAL("BallSimulator: %s", e.c_str());
    throw std::runtime_error(e);
  };
  if (params_.cameras_file.empty())
    fail("parameter ~render_images needs ~cameras_file (config/cameras.yaml)");
  if (!ros::Time::isSimTime())
    fail("parameter ~render_images: set /use_sim_time true (the simulator drives /clock)");
  vision::Rig rig;
  try {
    rig = vision::loadRig(params_.cameras_file);
  } catch (const std::exception& e) {
    fail(std::string("parameter ~cameras_file: ") + e.what());
  }
  if (rig.cameras.empty()) fail("parameter ~cameras_file: no position camera (calibration)");
  sim::RenderConfig rc;
  rc.ball_radius = model_.flight.ball.radius;
  renderer_ = std::make_unique<sim::SceneRenderer>(rig.cameras, model_.table, rc);
  render_rng_.seed(static_cast<std::uint64_t>(params_.seed) * 104729ULL + 3);
  ros::NodeHandle& nh = getNodeHandle();
  it_ = std::make_unique<image_transport::ImageTransport>(nh);
  for (const vision::Camera& cam : rig.cameras) {
    image_pubs_.push_back(it_->advertise(cam.name() + "/image_raw", 5));
    info_pubs_.push_back(nh.advertise<sensor_msgs::CameraInfo>(cam.name() + "/camera_info", 5));
  }
  clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  latency_pub_ = nh.advertise<std_msgs::Float64>("sim/pipeline_latency", 500);
  timing_pub_ = nh.advertise<topspin::FrameTiming>("frame_timing", 200);
  wake_pub_ = nh.advertise<std_msgs::Float64>("sim/wake_latency", 500);
  ros::NodeHandle pred_nh(nh);
  pred_nh.setCallbackQueue(&prediction_queue_);
  prediction_sub_ = pred_nh.subscribe("prediction", 50, &BallSimulator::onPrediction, this,
                                      ros::TransportHints().tcpNoDelay());
  prediction_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &prediction_queue_);
  prediction_spinner_->start();
  probe_ = std::make_unique<io::WakeProbe>();
  loop_ = std::thread(&BallSimulator::imageLoop, this);
  NODELET_INFO("BallSimulator: image mode, %zu cameras, %s shots at %.0f Hz of simulated time, "
               "model %s", rig.cameras.size(),
               params_.shots.shots > 0 ? std::to_string(params_.shots.shots).c_str() : "endless",
               params_.measurement.rate_hz, model_.name.c_str());
}

void BallSimulator::onPrediction(const topspin::PredictedTrajectory::ConstPtr& m) {
  {
    std::lock_guard<std::mutex> lock(wait_mutex_);
    last_received_ = ros::WallTime::now();
    last_predicted_us_ = stampKey(m->header.stamp.toSec());
    last_compute_ = m->compute_time;
  }
  predicted_.notify_all();
}

void BallSimulator::imageLoop() {
  // The renderer is not part of the robot: under a real-time manager (scripts/realtime) it
  // renders at normal priority, so it cannot compete with the pipeline, and hands each frame
  // over (publish, wait for the answer) at the manager's priority, as a camera driver would.
  pthread_getschedparam(pthread_self(), &transport_policy_, &transport_param_);
  // Wait (wall time) until the stereo nodelet subscribes to every camera.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  auto connected = [this] {
    for (std::size_t i = 0; i < image_pubs_.size(); ++i)
      if (image_pubs_[i].getNumSubscribers() == 0 || info_pubs_[i].getNumSubscribers() == 0)
        return false;
    return true;
  };
  while (!stop_ && ros::ok() && !connected() && ros::WallTime::now() < give_up)
    ros::WallDuration(0.05).sleep();
  if (!connected())
    NODELET_WARN("BallSimulator: nobody subscribes to the camera images after 30 s; rendering "
                 "anyway");
  // The rest of the pipeline connects (with ~wait_for_start the gate waits for the trigger).
  if (!params_.wait_for_start) ros::WallDuration(0.5).sleep();
  const double t0 = 1.0;           // simulated clock at the first frame [s]
  const double dt = 1.0 / params_.measurement.rate_hz;
  bool logged = false;
  for (long k = 0; !stop_ && ros::ok(); ++k) {
    const double t = t0 + k * dt;
    rosgraph_msgs::Clock c;
    c.clock = bridge::toRosTime(t);
    clock_pub_.publish(c);
    if (finished_) {
      if (!logged) logSlowestFrames();
      logged = true;
      // Keep time moving (timers of the other nodelets), without rendering.
      ros::WallDuration(dt).sleep();
      continue;
    }
    renderPriority(true);
    const sim::LiveFrame f = gate_->open(t) ? step(t) : sim::LiveFrame();
    stepHeads(t, f);
    if (f.dropped) continue;  // the camera frame is lost
    {
      std::lock_guard<std::mutex> lock(wait_mutex_);
      last_predicted_us_ = -1;
    }
    const ros::WallTime published = publishImages(t, f);
    if (!f.in_shot) {  // no ball: nothing to wait for (but the heads' trackers)
      if (heads_) heads_->waitForCommands(t);
      continue;
    }
    std::unique_lock<std::mutex> lock(wait_mutex_);
    const bool answered = predicted_.wait_for(
        lock, std::chrono::duration<double>(kFrameTimeout),
        [&] { return stop_ || last_predicted_us_ == stampKey(t); });
    if (answered && !stop_) {
      const ros::WallTime received = last_received_;
      std_msgs::Float64 l;
      l.data = (received - published).toSec();
      latency_pub_.publish(l);
      if (timing_pub_.getNumSubscribers() > 0) {
        topspin::FrameTimingPtr timing(new topspin::FrameTiming);
        timing->header.stamp = bridge::toRosTime(t);
        timing->full_frame_searches = -1;
        timing->stages = {"images_available", "prediction_received"};
        timing->wall_times = {published.toSec(), received.toSec()};
        timing_pub_.publish(timing);
      }
      const sim::ShotTruth& truth = scene_->truth();
      frame_latencies_.push_back({l.data, t - truth.initial.t,
                                  truth.has_bounce ? truth.bounce.before.t - truth.initial.t : -1.0,
                                  last_compute_});
    }
    lock.unlock();
    if (heads_) heads_->waitForCommands(t);  // after the latency was measured
    if (answered) {
      // The bare wake-up of a sleeping thread, between frames (at the manager's scheduling,
      // as the hand-overs are): what each publish -> callback hand-over costs the platform.
      const double w = probe_->ping();
      if (w >= 0.0) {
        std_msgs::Float64 m;
        m.data = w;
        wake_pub_.publish(m);
        wake_latencies_.push_back(w);
      }
    }
  }
}

void BallSimulator::renderPriority(bool render) {
  if (transport_policy_ == SCHED_OTHER) return;  // not under a real-time manager
  sched_param normal{};
  normal.sched_priority = 0;
  if (render)
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  else
    pthread_setschedparam(pthread_self(), transport_policy_, &transport_param_);
}

void BallSimulator::logSlowestFrames() {
  std::sort(frame_latencies_.begin(), frame_latencies_.end(),
            [](const FrameLatency& a, const FrameLatency& b) { return a.latency > b.latency; });
  std::string text;
  char line[160];
  for (std::size_t i = 0; i < std::min<std::size_t>(10, frame_latencies_.size()); ++i) {
    const FrameLatency& f = frame_latencies_[i];
    std::snprintf(line, sizeof(line),
                  "\n  %.3f ms at %.3f s after launch (bounce at %.3f s; EKF + prediction %.3f ms)",
                  1e3 * f.latency, f.since_launch, f.bounce_since_launch, 1e3 * f.compute);
    text += line;
  }
  NODELET_INFO("BallSimulator: slowest of %zu frames, images -> prediction:%s",
               frame_latencies_.size(), text.c_str());
  if (!wake_latencies_.empty()) {
    std::vector<double> w = wake_latencies_;
    std::sort(w.begin(), w.end());
    auto q = [&](double p) { return w[std::min(w.size() - 1, static_cast<size_t>(p * w.size()))]; };
    NODELET_INFO("BallSimulator: thread wake-up probe (io::WakeProbe, %zu pings between frames): "
                 "p50 %.3f ms, p99 %.3f ms, max %.3f ms", w.size(), 1e3 * q(0.5), 1e3 * q(0.99),
                 1e3 * w.back());
  }
}

ros::WallTime BallSimulator::publishImages(double t, const sim::LiveFrame& f) {
  std::vector<std::vector<Eigen::Vector3d>> balls;
  if (f.in_shot) {
    // The ball centre across the exposure centred on the stamp (motion blur).
    const sim::RenderConfig& rc = renderer_->config();
    const int n = rc.exposure_samples;
    std::vector<Eigen::Vector3d> path;
    for (int i = 0; i < n; ++i) {
      const double u = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1) - 0.5;
      path.push_back(scene_->stateAt(t + u * rc.exposure_s).p);
    }
    balls.push_back(path);
  }
  const std::vector<cv::Mat> images = renderer_->render(balls, render_rng_);
  const ros::Time stamp = bridge::toRosTime(t);
  std::vector<sensor_msgs::CameraInfoPtr> infos;
  std::vector<sensor_msgs::ImagePtr> msgs;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const vision::Camera& cam = renderer_->cameras()[i];
    std_msgs::Header h;
    h.stamp = stamp;
    h.frame_id = cam.frameId();
    infos.emplace_back(new sensor_msgs::CameraInfo(bridge::toMsg(cam.info(), h.frame_id)));
    infos.back()->header = h;
    msgs.push_back(cv_bridge::CvImage(h, "bgr8", images[i]).toImageMsg());
  }
  renderPriority(false);
  const ros::WallTime available = ros::WallTime::now();
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    info_pubs_[i].publish(infos[i]);
    image_pubs_[i].publish(msgs[i]);  // a shared pointer: zero copy inside the manager
  }
  return available;
}

void BallSimulator::publishTruth() {
  const sim::ShotTruth& t = scene_->truth();
  topspin::ShotTruth m;
  m.header.stamp = bridge::toRosTime(t.initial.t);
  m.header.frame_id = params_.frame;
  m.shot_id = t.id;
  m.shot_index = scene_->shotsStarted() - 1;
  const estimation::StateCovariance zero = estimation::StateCovariance::Zero();
  bridge::StateInfo info;
  info.trajectory_id = m.shot_index;
  info.spin_valid = true;
  info.phase = topspin::BallState::PHASE_INCOMING;
  m.initial = bridge::toMsg(t.initial, zero, info, params_.frame);
  m.has_bounce = t.has_bounce;
  if (t.has_bounce) m.bounce = bridge::toMsg(t.bounce.before, zero, info, params_.frame);
  m.has_hit = t.has_hit;
  info.phase = topspin::BallState::PHASE_AFTER_BOUNCE;
  if (t.has_hit) m.hit = bridge::toMsg(t.hit.before, zero, info, params_.frame);
  m.hit_plane_x = -model_.table.halfLength();  // the robot's end line of the setup
  m.end = bridge::toRosTime(scene_->shotEnd());
  truth_pub_.publish(m);
}

void BallSimulator::onRacketCommand(const topspin::RacketCommand::ConstPtr& m) {
  sim::ReturnCommandRecord c;
  const std::string bad = bridge::fromMsg(*m, &c);
  if (!bad.empty()) {
    NODELET_WARN_THROTTLE(2.0, "BallSimulator: ignoring a racket command: %s", bad.c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(returns_mutex_);
  returns_->addCommand(c);
}

void BallSimulator::executeReturn() {
  hit_pending_ = false;
  sim::ReturnExecution e;
  {
    std::lock_guard<std::mutex> lock(returns_mutex_);
    e = returns_->executeAtHit(pending_hit_);
  }
  topspin::ReturnLanding m;
  m.header.stamp = bridge::toRosTime(pending_hit_.t);
  m.header.frame_id = params_.frame;
  m.shot_id = pending_id_;
  m.shot_index = pending_index_;
  m.commanded = e.commanded;
  if (e.commanded) m.command_stamp = bridge::toRosTime(e.command_stamp);
  m.feasible = e.feasible;
  m.landed = e.landed;
  m.landing = bridge::toPointMsg(
      Eigen::Vector3d(e.landing.x(), e.landing.y(), e.landed ? model_.table.surface_z : 0.0));
  landing_pub_.publish(m);
}

sim::LiveFrame BallSimulator::step(double t) {
  const sim::LiveFrame f = scene_->frameAt(t);
  // A shot's racket command is executed once the shot is over (every command planned in time
  // for it has arrived by then, whatever the machine's load), on its true state at contact.
  if (hit_pending_ && (!f.in_shot || f.new_shot) && t >= pending_hit_.t) executeReturn();
  if (f.finished && !finished_) {
    finished_ = true;
    std_msgs::Int32 n;
    n.data = scene_->shotsStarted();
    finished_pub_.publish(n);
    NODELET_INFO("BallSimulator: all %d shots flown", n.data);
  }
  if (!f.in_shot) return f;
  if (f.new_shot) {
    publishTruth();
    const sim::ShotTruth& truth = scene_->truth();
    hit_pending_ = truth.has_hit;
    if (truth.has_hit) {
      pending_hit_ = truth.hit.before;
      pending_id_ = truth.id;
      pending_index_ = f.shot_index;
    }
  }
  bridge::StateInfo info;
  info.trajectory_id = f.shot_index;
  info.spin_valid = true;
  true_state_pub_.publish(
      bridge::toMsg(f.truth, estimation::StateCovariance::Zero(), info, params_.frame));
  if (params_.publish_spin) {
    bridge::Spin s;
    s.t = t;
    s.w = f.truth.w;
    s.cov = Eigen::Matrix3d::Identity();
    s.method = topspin::BallSpin::METHOD_GIVEN;
    s.trajectory_id = f.shot_index;
    spin_pub_.publish(bridge::toMsg(s, params_.frame));
  }
  return f;
}

void BallSimulator::stepHeads(double t, const sim::LiveFrame& f) {
  if (!heads_) return;
  const physics::BallState truth = f.in_shot ? scene_->stateAt(t) : physics::BallState();
  heads_->frame(t, f.in_shot ? &truth : nullptr);
}

void BallSimulator::tick(const ros::TimerEvent& event) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // sim time not started
  // The camera's frames lie on a grid (t0 + k / rate): a timer that fires late (a starved
  // process) publishes every frame it missed, stamped on the grid, as a camera driver's buffer
  // delivers them, instead of losing them (a 2 s stall used to lose most of a shot). The
  // buffer holds 0.25 s of frames (a burst far below the subscribers' queues, rosbag record's
  // 100 among them); beyond that the frames are skipped and counted; a clock that went back
  // restarts the grid.
  const double t = now.toSec(), period = 1.0 / params_.measurement.rate_hz;
  // The grid starts at the timer's expected time (later ticks fire on or after theirs), or
  // at now when that is more than a period old (a simulated clock that started late).
  if (next_frame_ <= 0.0 || t < next_frame_ - 2.0 * period) {
    const double expected = event.current_expected.toSec();
    next_frame_ = expected > 0.0 && expected <= t && t - expected < period ? expected : t;
  }
  const int most = std::max(1, static_cast<int>(std::ceil(0.25 * params_.measurement.rate_hz)));
  int published = 0;
  for (; next_frame_ <= t + 1e-9 && published < most; ++published) {
    publishFrame(next_frame_);
    next_frame_ += period;
  }
  if (next_frame_ <= t) {
    const double skipped = std::floor((t - next_frame_) / period) + 1.0;
    next_frame_ += skipped * period;
    NODELET_WARN_THROTTLE(1.0, "BallSimulator: the camera timer is %.0f frames behind: "
                          "skipped (the process was starved)", skipped);
  }
}

void BallSimulator::publishFrame(double t) {
  const sim::LiveFrame f = gate_->open(t) ? step(t) : sim::LiveFrame();
  stepHeads(t, f);
  if (f.in_shot && !f.dropped) publishObservation(t, f);
  // The frame is done (its observation, if any, is on its way): a camera driver's per-frame
  // time reference. A tool that drives /clock advances it once it has the frame and the
  // recorders have what it produced (test/rostest/record_playback.py: lockstep).
  if (frame_time_pub_.getNumSubscribers() > 0) {
    sensor_msgs::TimeReferencePtr m(new sensor_msgs::TimeReference);
    m->header.stamp = ros::Time(t);
    m->header.frame_id = params_.frame;
    m->time_ref = ros::Time::now();
    m->source = f.in_shot ? (f.dropped ? "dropped" : "observation") : "no_ball";
    frame_time_pub_.publish(m);
  }
}

void BallSimulator::publishObservation(double t, const sim::LiveFrame& f) {
  bridge::Observation o;
  o.t = t;
  o.p = f.measured;
  const double sigma = params_.measurement.noise_sigma;
  const double var = std::max(1e-8, sigma * sigma);
  o.R = var * Eigen::Matrix3d::Identity();
  o.frame = params_.frame;
  // Zero-copy inside the manager: publish a shared pointer.
  topspin::BallObservationPtr msg(new topspin::BallObservation(bridge::toMsg(o, "sim")));
  msg->header.stamp = ros::Time(t);
  observation_pub_.publish(msg);
}

}  // namespace nodelets
}  // namespace topspin

PLUGINLIB_EXPORT_CLASS(topspin::nodelets::BallSimulator, nodelet::Nodelet)
