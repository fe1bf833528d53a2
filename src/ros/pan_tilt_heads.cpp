#include "topspin/ros/pan_tilt_heads.h"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_eigen/tf2_eigen.h>

#include "topspin/io/number_list.h"
#include "topspin/ros/converters.h"

namespace topspin {
namespace bridge {

void declare(PanTiltHeadsParams* p, ParamSet* s) {
  s->add("every", &p->every, 1, 1000);
  s->add("command_timeout", &p->rig.command_timeout, 1e-3, 10.0, "s");
  s->add("exposure", &p->rig.render.exposure, 1e-5, 0.02, "s");
  s->add("noise_sigma", &p->rig.render.noise_sigma, 0.0, 50.0, "grey levels");
  s->add("wait_commands", &p->wait_commands, 0.0, 1.0, "s");
  s->add("occlusion_prob", &p->occlusion_prob, 0.0, 1.0, "-");
  s->add("trigger_offsets", &p->trigger_offsets);
  s->add("trigger_jitter", &p->trigger_jitter);
}

sim::PanTiltRigConfig toRigConfig(const PanTiltHeadsParams& p,
                                  const std::vector<PanTiltHeadConfig>& heads, std::string* error) {
  sim::PanTiltRigConfig c = p.rig;
  c.names.clear();
  c.heads.clear();
  c.head_limits.clear();
  for (const PanTiltHeadConfig& h : heads) {
    c.names.push_back(h.base.name);
    c.heads.push_back(h.base.kinematics());
    c.head_limits.push_back(h.limits);
  }
  if (!heads.empty()) c.limits = heads.front().limits;
  if (const std::string bad = io::parseNumberList(p.trigger_offsets, &c.trigger_offset);
      !bad.empty()) {
    *error = "parameter ~pantilt/trigger_offsets: " + bad;
    return c;
  }
  if (const std::string bad = io::parseNumberList(p.trigger_jitter, &c.trigger_jitter);
      !bad.empty()) {
    *error = "parameter ~pantilt/trigger_jitter: " + bad;
    return c;
  }
  const std::string e = c.validate();
  *error = e.empty() ? "" : "parameter pantilt: " + e;
  return c;
}

std::vector<geometry_msgs::TransformStamped> headTransforms(
    const pantilt::PanTiltKinematics& kin, const Eigen::Vector2d& q, const std::string& head,
    const std::string& table_frame, const ros::Time& stamp) {
  Eigen::Isometry3d pan = Eigen::Isometry3d::Identity(), tilt = Eigen::Isometry3d::Identity();
  pan.linear() = Eigen::AngleAxisd(q(pantilt::kPan), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tilt.linear() = Eigen::AngleAxisd(q(pantilt::kTilt), Eigen::Vector3d::UnitY()).toRotationMatrix();
  // The optical link from the chain itself, so that the composition equals cameraPose(q).
  const Eigen::Isometry3d optical = (kin.base() * pan * tilt).inverse() * kin.cameraPose(q);
  const std::string frames[5] = {table_frame, head + "_base", head + "_pan", head + "_tilt",
                                 head + "_optical"};
  const Eigen::Isometry3d links[4] = {kin.base(), pan, tilt, optical};
  std::vector<geometry_msgs::TransformStamped> out;
  for (int i = 0; i < 4; ++i) {
    geometry_msgs::TransformStamped t = tf2::eigenToTransform(links[i]);
    t.header.stamp = stamp;
    t.header.frame_id = frames[i];
    t.child_frame_id = frames[i + 1];
    out.push_back(t);
  }
  return out;
}

std::string parseHeadCommand(const sensor_msgs::JointState& m, std::vector<double>* qdot) {
  if (m.velocity.size() != 2)
    return "velocity has " + std::to_string(m.velocity.size()) + " entries, expected 2 (pan, tilt)";
  if (!m.name.empty() && (m.name.size() != 2 || m.name[0] != "pan" || m.name[1] != "tilt"))
    return "name must be empty or [pan, tilt]";
  if (!std::isfinite(m.velocity[0]) || !std::isfinite(m.velocity[1]))
    return "velocity is not finite";
  *qdot = m.velocity;
  return "";
}

PanTiltHeadsSim::PanTiltHeadsSim(ros::NodeHandle nh, ros::NodeHandle pnh,
                                 const std::string& table_frame, std::uint64_t seed)
    : frame_(table_frame), rng_(seed * 7919ULL + 11) {
  const ros::NodeHandle shared(nh, "pantilt"), own(pnh, "pantilt");
  std::vector<PanTiltHeadConfig> heads;
  std::string error = readHeadConfigs(shared, &heads);
  if (!error.empty()) throw std::runtime_error(error);
  // The heads' description has one source, the shared namespace (the trackers read it too).
  pantilt::PanTiltLimits unused;
  ParamSet limit_keys;
  declareLimits(&unused, &limit_keys);
  std::vector<std::string> keys = limit_keys.names();
  keys.push_back("heads");
  for (const std::string& k : keys)
    if (own.hasParam(k))
      throw std::runtime_error("parameter " + own.getNamespace() + "/" + k +
                               ": head limits and names belong in " + shared.getNamespace() +
                               " (read by the trackers too), not in the simulator's private namespace");
  ParamSet set;
  declare(&params_, &set);
  error = set.read(shared);
  if (error.empty()) error = set.read(own);
  if (!error.empty()) throw std::runtime_error(error);
  const sim::PanTiltRigConfig config = toRigConfig(params_, heads, &error);
  if (!error.empty()) throw std::runtime_error(error);
  rig_ = std::make_unique<sim::PanTiltRig>(config);
  it_ = std::make_unique<image_transport::ImageTransport>(nh);
  last_command_stamp_.assign(rig_->size(), -1.0);
  for (std::size_t h = 0; h < rig_->size(); ++h) {
    const std::string& n = config.names[h];
    image_pubs_.push_back(it_->advertise(n + "/image_raw", 5));
    info_pubs_.push_back(nh.advertise<sensor_msgs::CameraInfo>(n + "/camera_info", 5));
    joint_pubs_.push_back(nh.advertise<sensor_msgs::JointState>(n + "/joint_states", 20));
    command_subs_.push_back(nh.subscribe<sensor_msgs::JointState>(
        n + "/command", 10,
        [this, h](const sensor_msgs::JointState::ConstPtr& m) { onCommand(h, m); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
}

void PanTiltHeadsSim::onCommand(std::size_t h, const sensor_msgs::JointState::ConstPtr& m) {
  const std::string& name = rig_->config().names[h];
  std::vector<double> qdot;
  std::string error = parseHeadCommand(*m, &qdot);
  const double t_stamp = toSec(m->header.stamp);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error.empty()) error = rig_->command(h, toSec(ros::Time::now()), t_stamp, qdot);
    if (error.empty()) last_command_stamp_[h] = t_stamp;
  }
  if (!error.empty()) {
    ROS_WARN_THROTTLE(2.0, "BallSimulator: %s/command ignored: %s", name.c_str(), error.c_str());
    return;
  }
  commanded_.notify_all();
}

void PanTiltHeadsSim::frame(double t, const physics::BallState* ball) {
  const bool render_now = frames_++ % params_.every == 0;
  std::vector<cv::Mat> images(rig_->size());
  std::vector<Eigen::Vector2d> q(rig_->size()), qdot(rig_->size());
  std::vector<double> t_exp(rig_->size());
  std::vector<pantilt::PanTiltKinematics> kin;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rig_->advanceTo(t, ball);
    for (std::size_t h = 0; h < rig_->size(); ++h) {
      q[h] = rig_->head(h).q();
      qdot[h] = rig_->head(h).qdot();
      t_exp[h] = rig_->exposureTime(h);
      kin.push_back(rig_->head(h).kinematics());
      const bool wanted = image_pubs_[h].getNumSubscribers() > 0;
      const bool blocked = std::uniform_real_distribution<double>(0, 1)(rng_) < params_.occlusion_prob;
      if (render_now && wanted && !blocked && rig_->inView(h)) images[h] = rig_->render(h, &rng_);
    }
  }
  const vision::LongLensIntrinsics& K = rig_->config().render.camera;
  // In exposure order (a staggered head's exposure lies before this frame's).
  std::vector<std::size_t> order;
  for (std::size_t h = 0; h < rig_->size(); ++h)
    if (std::isfinite(t_exp[h])) order.push_back(h);  // no exposure yet: nothing to publish
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return t_exp[a] < t_exp[b]; });
  for (std::size_t h : order) {
    const std::string& n = rig_->config().names[h];
    const ros::Time stamp = toRosTime(t_exp[h]);
    // tf, then the image, then the joint state: a tracker in the same manager sees the image
    // before the joint state of the same frame (and cycles once per frame).
    tf_.sendTransform(headTransforms(kin[h], q[h], n, frame_, stamp));
    if (!images[h].empty()) {
      std_msgs::Header hd;
      hd.stamp = stamp;
      hd.frame_id = n + "_optical";
      sensor_msgs::CameraInfoPtr info(new sensor_msgs::CameraInfo);
      info->header = hd;
      info->width = K.width;
      info->height = K.height;
      info->distortion_model = "plumb_bob";
      info->D.assign(5, 0.0);
      info->K = {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1};
      info->R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      info->P = {K.fx, 0, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0};
      info_pubs_[h].publish(info);
      image_pubs_[h].publish(cv_bridge::CvImage(hd, "mono8", images[h]).toImageMsg());
    }
    sensor_msgs::JointStatePtr js(new sensor_msgs::JointState);
    js->header.stamp = stamp;
    js->name = {"pan", "tilt"};
    js->position = {q[h](pantilt::kPan), q[h](pantilt::kTilt)};
    js->velocity = {qdot[h](pantilt::kPan), qdot[h](pantilt::kTilt)};
    joint_pubs_[h].publish(js);
  }
}

void PanTiltHeadsSim::waitForCommands(double t) {
  std::unique_lock<std::mutex> lock(mutex_);
  commanded_.wait_for(lock, std::chrono::duration<double>(params_.wait_commands), [&] {
    for (std::size_t h = 0; h < rig_->size(); ++h) {
      // Each head's tracker answers its own exposure (a staggered head's lies before t).
      const double expected = std::min(t, rig_->exposureTime(h));
      if (command_subs_[h].getNumPublishers() > 0 && std::isfinite(expected) &&
          last_command_stamp_[h] < expected - 1e-7)
        return false;
    }
    return true;
  });
}

}  // namespace bridge
}  // namespace topspin
