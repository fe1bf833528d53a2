// The pan-tilt heads (their shared description and BallSimulator's simulation keys) and
// topspin/PanTiltTracker: config YAML documents
// every parameter with the code's default, the defaults equal the core's, bad values are refused
// by name; the tf chain composes to the kinematics' camera pose; bad head commands are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <limits>
#include <random>

#include <tf2_eigen/tf2_eigen.h>
#include <yaml-cpp/yaml.h>

#include "topspin/ros/pan_tilt_head_config.h"
#include "topspin/ros/pan_tilt_heads.h"
#include "topspin/ros/pan_tilt_tracker_params.h"
#include "topspin/sim/brand_scene.h"

using namespace topspin;

namespace {
template <typename P>
void expectYamlMatchesCode(const std::string& file) {
  P code, from_yaml;
  bridge::ParamSet code_set, yaml_set;
  bridge::declare(&code, &code_set);
  bridge::declare(&from_yaml, &yaml_set);
  const YAML::Node node = YAML::LoadFile(std::string(TOPSPIN_SOURCE_DIR) + "/config/" + file);
  ASSERT_EQ(yaml_set.readYaml(node), "") << file;
  for (const auto& name : code_set.names()) EXPECT_TRUE(node[name]) << file << ": undocumented " << name;
  EXPECT_EQ(node.size(), code_set.values().size()) << file;
  EXPECT_EQ(yaml_set.values(), code_set.values()) << file;
}

YAML::Node headsYaml() {
  return YAML::LoadFile(std::string(TOPSPIN_SOURCE_DIR) + "/config/pan_tilt_heads.yaml");
}
}  // namespace

TEST(PanTiltParams, YamlMatchesCode) {
  expectYamlMatchesCode<bridge::PanTiltTrackerParams>("pan_tilt_tracker.yaml");
  // config/pan_tilt_heads.yaml: the heads' description (names, limits, one section per head)
  // and the simulation keys; nothing else, every key with the code's default.
  const YAML::Node node = headsYaml();
  bridge::PanTiltHeadsParams sim_code, sim_yaml;
  bridge::ParamSet sim_code_set, sim_yaml_set;
  bridge::declare(&sim_code, &sim_code_set);
  bridge::declare(&sim_yaml, &sim_yaml_set);
  pantilt::PanTiltLimits lim_code;
  bridge::ParamSet lim_set;
  bridge::declareLimits(&lim_code, &lim_set);
  const std::vector<pantilt::PanTiltBase> layout = pantilt::defaultPanTiltLayout();
  YAML::Node sim_keys(YAML::NodeType::Map);
  size_t described = 0;
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    const auto names = sim_code_set.names();
    if (std::find(names.begin(), names.end(), k) != names.end()) sim_keys[k] = kv.second;
    else ++described;
  }
  ASSERT_EQ(sim_yaml_set.readYaml(sim_keys), "");
  EXPECT_EQ(sim_yaml_set.values(), sim_code_set.values());
  EXPECT_EQ(sim_keys.size(), sim_code_set.names().size()) << "undocumented simulation key";
  EXPECT_EQ(described, 1 + lim_set.names().size() + layout.size()) << "unknown key in pan_tilt_heads.yaml";
  for (const auto& name : lim_set.names()) EXPECT_TRUE(node[name]) << "undocumented limit " << name;
  std::vector<bridge::PanTiltHeadConfig> heads;
  ASSERT_EQ(bridge::readHeadConfigs(node, &heads), "");
  ASSERT_EQ(heads.size(), layout.size());
  EXPECT_EQ(node["heads"].as<std::string>(), bridge::defaultHeadNames());
  for (size_t i = 0; i < layout.size(); ++i) {
    EXPECT_EQ(heads[i].base.name, layout[i].name);
    EXPECT_EQ(heads[i].base.position, layout[i].position) << layout[i].name;
    EXPECT_EQ(heads[i].base.yaw, layout[i].yaw) << layout[i].name;
    ASSERT_TRUE(node[layout[i].name]) << layout[i].name;
    EXPECT_EQ(node[layout[i].name].size(), 4u) << layout[i].name << ": base_x, base_y, base_z, base_yaw";
    const pantilt::PanTiltLimits& l = heads[i].limits;
    EXPECT_EQ(std::make_tuple(l.pan_min, l.pan_max, l.tilt_min, l.tilt_max, l.velocity_max,
                              l.acceleration_max, l.latency),
              std::make_tuple(lim_code.pan_min, lim_code.pan_max, lim_code.tilt_min, lim_code.tilt_max,
                              lim_code.velocity_max, lim_code.acceleration_max, lim_code.latency));
  }
}

TEST(PanTiltParams, DefaultsAgreeWithTheCore) {
  const bridge::PanTiltTrackerParams t;
  const bridge::PanTiltHeadsParams h;
  const pantilt::PanTiltServoConfig s;
  const sim::BrandRenderConfig r;
  std::vector<bridge::PanTiltHeadConfig> heads;
  ASSERT_EQ(bridge::readHeadConfigs(YAML::Node(YAML::NodeType::Map), &heads), "");
  std::string error;
  const sim::PanTiltRigConfig rig = bridge::toRigConfig(h, heads, &error);
  ASSERT_EQ(error, "");
  const sim::PanTiltRigConfig core;  // the rig's own defaults: 001's layout, PanTiltLimits
  ASSERT_EQ(rig.names, core.names);
  for (size_t i = 0; i < rig.heads.size(); ++i)
    EXPECT_LT((rig.heads[i].base().matrix() - core.heads[i].base().matrix()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(rig.head_limits[1].tilt_max, core.limits.tilt_max);
  EXPECT_DOUBLE_EQ(rig.head_limits[0].latency, core.limits.latency);
  EXPECT_DOUBLE_EQ(rig.command_timeout, core.command_timeout);
  EXPECT_DOUBLE_EQ(rig.render.exposure, r.exposure);
  EXPECT_DOUBLE_EQ(rig.render.noise_sigma, r.noise_sigma);
  // The tracker's configuration is the core's (no copied defaults), its period from rate_hz.
  const pantilt::TrackerConfig tc = bridge::trackerConfig(t);
  EXPECT_DOUBLE_EQ(tc.servo.lambda, s.lambda);
  EXPECT_DOUBLE_EQ(tc.servo.lost_after, s.lost_after);
  EXPECT_EQ(tc.servo.preview_periods, s.preview_periods);
  EXPECT_NEAR(tc.servo.period, s.period, 1e-12);
  EXPECT_DOUBLE_EQ(tc.home_after, pantilt::TrackerConfig().home_after);
  EXPECT_EQ(tc.validate(), "");
  // A parameter read reaches the configuration the tracker runs.
  bridge::PanTiltTrackerParams read;
  bridge::ParamSet set;
  bridge::declare(&read, &set);
  ASSERT_EQ(set.readYaml(YAML::Load("rate_hz: 200.0\nlambda: 30.0\nhome_z: 0.5\nsearch_px: 80.0")), "");
  const pantilt::TrackerConfig rc = bridge::trackerConfig(read);
  EXPECT_DOUBLE_EQ(rc.servo.period, 1.0 / 200.0);
  EXPECT_DOUBLE_EQ(rc.servo.lambda, 30.0);
  EXPECT_DOUBLE_EQ(rc.home.z(), 0.5);
  EXPECT_DOUBLE_EQ(rc.search_px, 80.0);
  EXPECT_EQ(t.head + "," + "pantilt_right", bridge::defaultHeadNames());
  // The heads' trigger phases: as the core's rig and the bench's scene (head 1 half a frame on).
  EXPECT_EQ(rig.trigger_offset, core.trigger_offset);
  EXPECT_EQ(rig.trigger_offset, sim::BrandSceneConfig().trigger_offset);
  EXPECT_EQ(rig.trigger_jitter, core.trigger_jitter);
  EXPECT_EQ(rig.trigger_jitter, sim::BrandSceneConfig().trigger_jitter);
}

TEST(PanTiltParams, BadValuesAreRefusedByName) {
  bridge::PanTiltTrackerParams p;
  bridge::ParamSet set;
  bridge::declare(&p, &set);
  EXPECT_NE(set.readYaml(YAML::Load("lambda: -1.0")).find("lambda"), std::string::npos);
  EXPECT_NE(set.readYaml(YAML::Load("no_such_key: 1")), "");
  EXPECT_NE(set.readYaml(YAML::Load("image_rate_gain: -1")).find("image_rate_gain"), std::string::npos);
  EXPECT_NE(set.readYaml(YAML::Load("preview_periods: 11")).find("preview_periods"), std::string::npos);
  bridge::PanTiltHeadsParams h;
  bridge::ParamSet hs;
  bridge::declare(&h, &hs);
  EXPECT_NE(hs.readYaml(YAML::Load("every: 0")).find("every"), std::string::npos);
  // The heads' description: one sentence naming the key or the head.
  auto refuse = [](const std::string& yaml, const std::string& says) {
    std::vector<bridge::PanTiltHeadConfig> heads;
    const std::string e = bridge::readHeadConfigs(YAML::Load(yaml), &heads);
    EXPECT_NE(e.find(says), std::string::npos) << yaml << " -> '" << e << "'";
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
  };
  refuse("latency: 2.0", "latency");
  refuse("pan_min: 1.0\npan_max: -1.0", "pan_min");                    // inverted limits
  refuse("pantilt_right: {tilt_min: 0.5, tilt_max: 0.2}", "pantilt_right");
  refuse("pantilt_left: {base_x: .nan}", "base_x");                      // non-finite
  refuse("pantilt_left: {base_y: .inf}", "base_y");
  refuse("pantilt_left: {base_yaw: .nan}", "base_yaw");
  refuse("heads: \"pantilt_left,pantilt_left\"", "twice");              // duplicate names
  refuse("pantilt_left: {base_x: 0.5, base_y: 0.2, base_z: 0.3}", "inside the table volume");
  refuse("pantilt_left: {base_x: 0.0, base_y: 0.0, base_z: -0.5}", "inside the table volume");
  refuse("heads: \"pantilt_left,extra\"", "extra: no base pose");       // a head with no pose
  refuse("pantilt_left: 3", "not a map");
  // A third head with its own pose and limits is fine; above the table is not its volume.
  std::vector<bridge::PanTiltHeadConfig> heads;
  ASSERT_EQ(bridge::readHeadConfigs(YAML::Load("heads: \"pantilt_left,pantilt_right,top\"\n"
                                               "top: {base_x: 0.0, base_y: 0.0, base_z: 2.5, "
                                               "base_yaw: 0.0, velocity_max: 20.0}"), &heads), "");
  ASSERT_EQ(heads.size(), 3u);
  EXPECT_DOUBLE_EQ(heads[2].limits.velocity_max, 20.0);
  EXPECT_DOUBLE_EQ(heads[0].limits.velocity_max, pantilt::PanTiltLimits().velocity_max);
  // Trigger phases: numbers in [0, 1), at most one per head (the two default heads).
  std::vector<bridge::PanTiltHeadConfig> two;
  ASSERT_EQ(bridge::readHeadConfigs(YAML::Node(YAML::NodeType::Map), &two), "");
  ASSERT_EQ(two.size(), 2u);
  for (const char* bad : {"0.0,x", "0.0,1.0", "0.0,-0.5", "0,0.5,0.5"}) {
    bridge::PanTiltHeadsParams o;
    o.trigger_offsets = bad;
    std::string error;
    bridge::toRigConfig(o, two, &error);
    EXPECT_NE(error.find("trigger_offset"), std::string::npos) << bad << ": " << error;
  }
  // Jitter: numbers >= 0 that keep every head's offset + jitter below one frame ("" uniform).
  for (const char* bad : {"0.0,y", "0.0,-0.1", "0.0,0.6", "0.0,"}) {
    bridge::PanTiltHeadsParams o;
    o.trigger_jitter = bad;
    std::string error;
    bridge::toRigConfig(o, two, &error);
    EXPECT_NE(error.find("trigger_jitter"), std::string::npos) << bad << ": " << error;
  }
  for (const char* good : {"", "0.0,0.1", "0.2"}) {
    bridge::PanTiltHeadsParams o;
    o.trigger_jitter = good;
    std::string error;
    bridge::toRigConfig(o, two, &error);
    EXPECT_EQ(error, "") << good;
  }
}

TEST(PanTiltHeadsTf, ChainComposesToTheCameraPose) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const pantilt::PanTiltKinematics& kin : sim::PanTiltRigConfig().heads) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector2d q(2.0 * U(rng), 0.8 * U(rng));
      const auto tfs = bridge::headTransforms(kin, q, "h", "table", ros::Time(1.0));
      ASSERT_EQ(tfs.size(), 4u);
      EXPECT_EQ(tfs.front().header.frame_id, "table");
      EXPECT_EQ(tfs.back().child_frame_id, "h_optical");
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      for (size_t k = 0; k < tfs.size(); ++k) {
        if (k > 0) {
          EXPECT_EQ(tfs[k].header.frame_id, tfs[k - 1].child_frame_id);
        }
        T = T * tf2::transformToEigen(tfs[k]);
      }
      EXPECT_LT((T.matrix() - kin.cameraPose(q).matrix()).norm(), 1e-9);
      // The pan link turns about z only, the tilt link about y only.
      const Eigen::Isometry3d pan = tf2::transformToEigen(tfs[1]);
      EXPECT_NEAR(pan.linear()(2, 2), 1.0, 1e-12);
      const Eigen::Isometry3d tilt = tf2::transformToEigen(tfs[2]);
      EXPECT_NEAR(tilt.linear()(1, 1), 1.0, 1e-12);
    }
  }
}

TEST(PanTiltHeadsCommand, MalformedCommandsAreRefused) {
  sensor_msgs::JointState m;
  std::vector<double> qdot;
  m.velocity = {0.5};
  EXPECT_NE(bridge::parseHeadCommand(m, &qdot).find("expected 2"), std::string::npos);
  m.velocity = {0.5, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_NE(bridge::parseHeadCommand(m, &qdot).find("finite"), std::string::npos);
  m.velocity = {0.5, -0.25};
  m.name = {"tilt", "pan"};
  EXPECT_NE(bridge::parseHeadCommand(m, &qdot).find("name"), std::string::npos);
  m.name = {"pan", "tilt"};
  ASSERT_EQ(bridge::parseHeadCommand(m, &qdot), "");
  EXPECT_EQ(qdot, (std::vector<double>{0.5, -0.25}));
}
