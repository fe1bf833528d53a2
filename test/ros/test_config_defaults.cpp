// The documented YAML under config/ agrees with the defaults in the code (and with
// cfg/Prediction.cfg), and the parameter tables refuse bad values with a sentence.
#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <topspin/PredictionConfig.h>

#include "topspin/ros/camera_frames.h"
#include "topspin/ros/prediction_params.h"
#include "topspin/ros/rebound_params.h"
#include "topspin/ros/return_planner_params.h"
#include "topspin/ros/scorer_params.h"
#include "topspin/ros/simulator_params.h"
#include "topspin/ros/stereo_params.h"

using namespace topspin;

namespace {

template <typename Params>
void expectYamlMatchesCode(const std::string& file) {
  Params code;
  bridge::ParamSet code_set;
  bridge::declare(&code, &code_set);
  const auto defaults = code_set.values();
  Params from_yaml;
  bridge::ParamSet yaml_set;
  bridge::declare(&from_yaml, &yaml_set);
  const YAML::Node node = YAML::LoadFile(std::string(TOPSPIN_SOURCE_DIR) + "/config/" + file);
  ASSERT_EQ(yaml_set.readYaml(node), "") << file;
  // Every declared parameter is documented in the file, with the code's default.
  for (const auto& name : code_set.names()) {
    EXPECT_TRUE(node[name]) << file << " does not document " << name;
  }
  EXPECT_EQ(node.size(), defaults.size()) << file;
  EXPECT_EQ(yaml_set.values(), defaults) << file << " disagrees with the code defaults";
}

/// *p with the parameters of `yaml` read into it (declare() + readYaml); "" or the error.
template <typename Params>
std::string readInto(Params* p, const std::string& yaml) {
  bridge::ParamSet set;
  bridge::declare(p, &set);
  return set.readYaml(YAML::Load(yaml));
}

}  // namespace

TEST(ConfigDefaults, SimulatorYamlMatchesCode) {
  expectYamlMatchesCode<bridge::SimulatorParams>("simulator.yaml");
}
TEST(ConfigDefaults, PredictionYamlMatchesCode) {
  expectYamlMatchesCode<bridge::PredictionParams>("prediction.yaml");
}
TEST(ConfigDefaults, ReboundYamlMatchesCode) {
  expectYamlMatchesCode<bridge::ReboundNodeParams>("rebound.yaml");
}

TEST(ConfigDefaults, ReturnPlannerYamlMatchesCode) {
  expectYamlMatchesCode<bridge::ReturnPlannerParams>("return_planner.yaml");
}

TEST(ConfigDefaults, ReturnPlannerRefusesBadParameters) {
  bridge::ReturnPlannerParams p;
  bridge::ParamSet set;
  bridge::declare(&p, &set);
  EXPECT_NE(set.readYaml(YAML::Load("target_x: -0.5")), "");       // on the robot's half
  EXPECT_NE(set.readYaml(YAML::Load("max_speed: .nan")), "");
  EXPECT_NE(set.readYaml(YAML::Load("racket_law: rubber")), "");
  planning::PlannerConfig c;
  planning::ReturnTarget t;
  EXPECT_EQ(bridge::toPlanner(bridge::ReturnPlannerParams{}, &c, &t), "");
  EXPECT_EQ(c.racket.law, rebound::RacketLaw::kFriction);
  EXPECT_DOUBLE_EQ(t.landing.x(), 0.9);
}

TEST(ConfigDefaults, DemoScorerYamlMatchesCode) {
  expectYamlMatchesCode<bridge::ScorerParams>("demo_scorer.yaml");
}

TEST(ConfigDefaults, DynamicReconfigureDefaultsMatchCode) {
  const topspin::PredictionConfig d = topspin::PredictionConfig::__getDefault__();
  const bridge::PredictionParams p;
  EXPECT_DOUBLE_EQ(d.gate_chi2, p.ekf.gate_chi2);
  EXPECT_DOUBLE_EQ(d.accel_noise, p.ekf.accel_noise);
  EXPECT_DOUBLE_EQ(d.spin_noise, p.ekf.spin_noise);
  EXPECT_EQ(d.hit_plane_axis, p.hit_plane_axis);
  EXPECT_DOUBLE_EQ(d.hit_plane_value, p.request.plane.value);
  EXPECT_DOUBLE_EQ(d.horizon, p.request.horizon);
}

TEST(ConfigDefaults, PredictionHoldsTheCoreConfigsWithTheirDefaults) {
  // The nodelet reads its filter and prediction parameters straight into the core's
  // estimation::EkfConfig and PredictionRequest; their defaults are the core's but for the two
  // the nodelet runs differently (named in prediction_params.h), so no copy can disagree silently.
  const bridge::PredictionParams p;
  const estimation::EkfConfig core;
  const estimation::EkfConfig& e = p.ekf;
  EXPECT_TRUE(e.spin_as_state);
  EXPECT_FALSE(core.spin_as_state);
  EXPECT_EQ(e.accel_noise, core.accel_noise);
  EXPECT_EQ(e.spin_noise, core.spin_noise);
  EXPECT_EQ(e.gate_chi2, core.gate_chi2);
  EXPECT_TRUE(e.spin_input_prior);
  EXPECT_FALSE(core.spin_input_prior);
  EXPECT_EQ(e.init_velocity_sigma, core.init_velocity_sigma);
  EXPECT_EQ(e.init_spin_sigma, core.init_spin_sigma);
  EXPECT_EQ(e.max_gap, core.max_gap);
  EXPECT_EQ(e.max_consecutive_rejections, core.max_consecutive_rejections);
  EXPECT_EQ(e.bounce_velocity_sigma, core.bounce_velocity_sigma);
  EXPECT_EQ(e.bounce_spin_sigma, core.bounce_spin_sigma);
  EXPECT_EQ(e.bounce_hypotheses, core.bounce_hypotheses);
  EXPECT_EQ(e.hypothesis_min_gated, core.hypothesis_min_gated);
  EXPECT_EQ(e.hypothesis_window, core.hypothesis_window);
  EXPECT_EQ(e.hypothesis_velocity_sigma, core.hypothesis_velocity_sigma);
  EXPECT_EQ(e.hypothesis_spin_sigma, core.hypothesis_spin_sigma);
  EXPECT_EQ(e.hypothesis_contact_sigma, core.hypothesis_contact_sigma);
  EXPECT_EQ(e.hypothesis_step, core.hypothesis_step);
  EXPECT_EQ(e.hypothesis_nis, core.hypothesis_nis);
  EXPECT_EQ(e.hypothesis_margin, core.hypothesis_margin);
  EXPECT_EQ(e.hypothesis_table_margin, core.hypothesis_table_margin);
  const estimation::PredictionRequest rcore;
  const estimation::PredictionRequest r = bridge::predictionRequest(p);
  EXPECT_EQ(r.integration_dt, 0.005);
  EXPECT_EQ(rcore.integration_dt, 0.01);
  EXPECT_EQ(r.plane.axis, rcore.plane.axis);
  EXPECT_EQ(r.plane.value, rcore.plane.value);
  EXPECT_EQ(r.plane.enabled, rcore.plane.enabled);
  EXPECT_EQ(r.horizon, rcore.horizon);
  EXPECT_EQ(r.arc_dt, rcore.arc_dt);
  EXPECT_EQ(r.with_covariance, rcore.with_covariance);
  EXPECT_EQ(r.net_sigma_floor, rcore.net_sigma_floor);
  EXPECT_EQ(r.net_stop_sigmas, rcore.net_stop_sigmas);
  // A value read from the parameters lands in the core's configuration itself.
  bridge::PredictionParams q;
  ASSERT_EQ(readInto(&q, "{spin_as_state: false, max_gap: 0.25, hit_plane_axis: z, "
                         "hit_plane_value: 0.3, integration_dt: 0.002}"),
            "");
  EXPECT_FALSE(q.ekf.spin_as_state);
  EXPECT_EQ(q.ekf.max_gap, 0.25);
  const estimation::PredictionRequest rq = bridge::predictionRequest(q);
  EXPECT_EQ(rq.plane.axis, physics::HitPlane::Axis::kZ);
  EXPECT_EQ(rq.plane.value, 0.3);
  EXPECT_EQ(rq.integration_dt, 0.002);
}

TEST(ConfigDefaults, ReturnPlannerHoldsTheCoreConfigsWithTheirDefaults) {
  // The nodelet reads its parameters straight into planning::PlannerConfig and ReturnTarget;
  // their defaults are the core's but for the landing x (returnTargetDefaults()).
  const bridge::ReturnPlannerParams p;
  planning::PlannerConfig c;
  planning::ReturnTarget t;
  ASSERT_EQ(bridge::toPlanner(p, &c, &t), "");
  const planning::PlannerConfig core;
  const planning::ReturnTarget tcore;
  EXPECT_EQ(c.racket.law, core.racket.law);
  EXPECT_EQ(c.racket.restitution, core.racket.restitution);
  EXPECT_EQ(c.racket.restitution_slope, core.racket.restitution_slope);
  EXPECT_EQ(c.racket.speed_ref, core.racket.speed_ref);
  EXPECT_EQ(c.racket.friction, core.racket.friction);
  EXPECT_EQ(c.limits.max_speed, core.limits.max_speed);
  EXPECT_EQ(c.limits.max_tilt, core.limits.max_tilt);
  EXPECT_EQ(c.racket_angle_sigma, core.racket_angle_sigma);
  EXPECT_EQ(c.racket_speed_sigma, core.racket_speed_sigma);
  EXPECT_EQ(c.crossing_heights, core.crossing_heights);
  EXPECT_EQ(c.max_iterations, core.max_iterations);
  EXPECT_EQ(c.dt, core.dt);
  EXPECT_EQ(t.landing.x(), 0.9);
  EXPECT_EQ(tcore.landing.x(), 0.8);
  EXPECT_EQ(t.landing.y(), tcore.landing.y());
  EXPECT_EQ(t.net_clearance, tcore.net_clearance);
  EXPECT_EQ(t.has_spin, tcore.has_spin);
  // A value read from the parameters lands in the core's configuration itself.
  bridge::ReturnPlannerParams q;
  ASSERT_EQ(readInto(&q, "{racket_law: linear, friction: 0.5, max_tilt: 0.7, "
                         "target_y: -0.3, racket_speed_sigma: 0.2}"),
            "");
  ASSERT_EQ(bridge::toPlanner(q, &c, &t), "");
  EXPECT_EQ(c.racket.law, rebound::RacketLaw::kLinear);
  EXPECT_EQ(c.racket.friction, 0.5);
  EXPECT_EQ(c.limits.max_tilt, 0.7);
  EXPECT_EQ(c.racket_speed_sigma, 0.2);
  EXPECT_EQ(t.landing.y(), -0.3);
  EXPECT_EQ(t.landing.x(), 0.9);
}

TEST(ConfigDefaults, SimulatorScorerAndStereoHoldTheCoreConfigs) {
  // BallSimulator: sim::ShotConfig (the live defaults named in simulatorShotDefaults()),
  // MeasurementConfig and ReturnExecutionConfig themselves.
  const bridge::SimulatorParams p;
  const sim::ShotConfig shots_core;
  const sim::MeasurementConfig meas_core;
  const sim::ReturnExecutionConfig ret_core;
  EXPECT_EQ(p.shots.shots, 0);
  EXPECT_EQ(shots_core.shots, 20);
  EXPECT_EQ(p.shots.spin_min, shots_core.spin_min);
  EXPECT_EQ(p.shots.spin_axes, shots_core.spin_axes);
  EXPECT_EQ(p.shots.max_tries, shots_core.max_tries);
  EXPECT_EQ(p.measurement.rate_hz, meas_core.rate_hz);
  EXPECT_EQ(p.measurement.noise_sigma, meas_core.noise_sigma);
  EXPECT_EQ(p.measurement.outlier_sigma, meas_core.outlier_sigma);
  EXPECT_EQ(p.measurement.tail_s, meas_core.tail_s);
  EXPECT_EQ(p.measurement.jitter_sigma, meas_core.jitter_sigma);
  EXPECT_EQ(p.returns.lead, ret_core.lead);
  EXPECT_EQ(p.returns.match_window, ret_core.match_window);
  bridge::SimulatorParams q;
  ASSERT_EQ(readInto(&q, "{seed: 7, speed_max: 12, noise_sigma: 0.004, return_lead: 0.1}"), "");
  sim::ShotConfig shots;
  sim::ReturnExecutionConfig returns;
  bridge::simulatorConfigs(q, &shots, &returns);
  EXPECT_EQ(shots.seed, 7u);
  EXPECT_EQ(shots.speed_max, 12.0);
  EXPECT_EQ(q.measurement.noise_sigma, 0.004);
  EXPECT_EQ(returns.lead, 0.1);
  EXPECT_NE(returns.seed, shots.seed);
  // DemoScorer: eval::ScoringConfig itself.
  const bridge::ScorerParams s;
  const eval::ScoringConfig sc;
  EXPECT_EQ(s.scoring.bounce_lead, sc.bounce_lead);
  EXPECT_EQ(s.scoring.hit_lead, sc.hit_lead);
  EXPECT_EQ(s.scoring.after_bounce, sc.after_bounce);
  // StereoTriangulation: vision::PipelineParams itself.
  const bridge::StereoParams st;
  const vision::PipelineParams pc;
  EXPECT_EQ(st.pipeline.pixel_sigma, pc.pixel_sigma);
  EXPECT_EQ(st.pipeline.triangulation.max_reprojection_px, pc.triangulation.max_reprojection_px);
  EXPECT_EQ(st.pipeline.detector.roi_half_size, pc.detector.roi_half_size);
  EXPECT_EQ(st.pipeline.use_roi, pc.use_roi);
  bridge::StereoParams sq;
  ASSERT_EQ(readInto(&sq, "{roi_half_size: 25, max_reprojection_px: 3.0}"), "");
  EXPECT_EQ(sq.pipeline.detector.roi_half_size, 25);
  EXPECT_EQ(sq.pipeline.triangulation.max_reprojection_px, 3.0);
}

TEST(ConfigDefaults, BadValuesAreRefusedWithTheParameterName) {
  bridge::PredictionParams p;
  bridge::ParamSet set;
  bridge::declare(&p, &set);
  EXPECT_NE(set.readYaml(YAML::Load("gate_chi2: -3")).find("gate_chi2"), std::string::npos);
  EXPECT_DOUBLE_EQ(p.ekf.gate_chi2, 16.27);
  EXPECT_NE(set.readYaml(YAML::Load("hit_plane_axis: y")).find("one of x, z"), std::string::npos);
  EXPECT_NE(set.readYaml(YAML::Load("min_track_length: 2.5")).find("integer"), std::string::npos);
  EXPECT_NE(set.readYaml(YAML::Load("spin_as_state: maybe")).find("true or false"),
            std::string::npos);
  EXPECT_NE(set.readYaml(YAML::Load("gating: 3")).find("unknown"), std::string::npos);
  EXPECT_EQ(set.readYaml(YAML::Load("horizon: 2")), "");
  EXPECT_DOUBLE_EQ(p.request.horizon, 2.0);
}

TEST(CameraFrames, ShippedFileParsesAndBadOnesAreNamed) {
  std::vector<geometry_msgs::TransformStamped> frames;
  ASSERT_EQ(bridge::loadCameraFrames(std::string(TOPSPIN_SOURCE_DIR) + "/config/cameras.yaml",
                                     &frames),
            "");
  ASSERT_GE(frames.size(), 2u);
  EXPECT_EQ(frames[0].header.frame_id, "table");
  EXPECT_EQ(frames[0].child_frame_id, "stereo_left_optical");
  // Each stereo camera looks down at the table: its optical axis (R * (0,0,1)) meets the table
  // plane inside the outline, and optical y (image down) points down in the world.
  for (size_t i = 0; i < 2; ++i) {
    const auto& q = frames[i].transform.rotation;
    const auto& t = frames[i].transform.translation;
    const Eigen::Quaterniond Q(q.w, q.x, q.y, q.z);
    EXPECT_NEAR(Q.norm(), 1.0, 1e-6);
    const Eigen::Vector3d z = Q * Eigen::Vector3d::UnitZ();
    ASSERT_LT(z.z(), -0.2) << frames[i].child_frame_id;
    const double s = -t.z / z.z();
    EXPECT_LT(std::abs(t.x + s * z.x()), 1.37) << frames[i].child_frame_id;
    EXPECT_LT(std::abs(t.y + s * z.y()), 0.7625) << frames[i].child_frame_id;
    EXPECT_LT((Q * Eigen::Vector3d::UnitY()).z(), -0.5) << "optical y must point down";
  }
  std::vector<geometry_msgs::TransformStamped> none;
  EXPECT_NE(bridge::parseCameraFrames("cameras:\n  - {frame: a, parent: table, translation: "
                                      "[0, 0], rotation: [0, 0, 0, 1]}\n",
                                      "x.yaml", &none)
                .find("cameras[0].translation"),
            std::string::npos);
  EXPECT_NE(bridge::parseCameraFrames("cameras:\n  - {frame: a, parent: table, translation: "
                                      "[0, 0, 0], rotation: [0, 0, 0, 2]}\n",
                                      "x.yaml", &none)
                .find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(bridge::loadCameraFrames("/nonexistent.yaml", &none).find("cannot be opened"),
            std::string::npos);
  EXPECT_TRUE(none.empty());
}
