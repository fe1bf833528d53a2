// topspin/SpinEstimation parameters: config/spin_estimation.yaml documents every parameter with
// the code's default, the defaults agree with the core's, bad values are refused by name.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "topspin/ros/spin_estimation_params.h"
#include "topspin/sim/brand_render.h"
#include "topspin/vision/brand_recognition.h"
#include "topspin/vision/brand_spin.h"

using namespace topspin;

TEST(SpinEstimationParams, YamlMatchesCode) {
  bridge::SpinEstimationParams code, from_yaml;
  bridge::ParamSet code_set, yaml_set;
  bridge::declare(&code, &code_set);
  bridge::declare(&from_yaml, &yaml_set);
  const YAML::Node node =
      YAML::LoadFile(std::string(TOPSPIN_SOURCE_DIR) + "/config/spin_estimation.yaml");
  ASSERT_EQ(yaml_set.readYaml(node), "");
  for (const auto& name : code_set.names()) EXPECT_TRUE(node[name]) << "undocumented " << name;
  EXPECT_EQ(node.size(), code_set.values().size());
  EXPECT_EQ(yaml_set.values(), code_set.values());
}

TEST(SpinEstimationParams, ReadStraightIntoTheCoreConfigs) {
  // The defaults are the core's (the configurations themselves); the recognition's disc size
  // is the rendered brand's; a value read lands in the core's configuration.
  const bridge::SpinEstimationParams d;
  EXPECT_DOUBLE_EQ(d.pipeline.recognition.brand_angular_radius,
                   sim::BrandRenderConfig().brand.angular_radius);
  const double fit_floor = vision::BrandSpinConfig().min_confidence;
  EXPECT_DOUBLE_EQ(bridge::brandSpinConfig(d).min_confidence, fit_floor);
  bridge::SpinEstimationParams p;
  bridge::ParamSet set;
  bridge::declare(&p, &set);
  ASSERT_EQ(set.readYaml(YAML::Load("{ball_radius: 0.025, threshold: 20, min_confidence: 0.2, "
                                    "min_frames: 5, max_rate: 900}")),
            "");
  EXPECT_DOUBLE_EQ(p.pipeline.ball_radius, 0.025);
  EXPECT_DOUBLE_EQ(p.pipeline.recognition.threshold, 20.0);
  EXPECT_DOUBLE_EQ(p.pipeline.recognition.min_confidence, 0.2);
  const vision::BrandSpinConfig s = bridge::brandSpinConfig(p);
  EXPECT_EQ(s.min_frames, 5);
  EXPECT_DOUBLE_EQ(s.max_rate, 900.0);
  EXPECT_DOUBLE_EQ(s.min_confidence, 0.2);  // the fit drops what the recognition drops
  ASSERT_EQ(set.readYaml(YAML::Load("{min_confidence: 0.9}")), "");
  EXPECT_DOUBLE_EQ(bridge::brandSpinConfig(p).min_confidence, fit_floor);
}

TEST(SpinEstimationParams, BadValuesAreRefusedByName) {
  bridge::SpinEstimationParams p;
  bridge::ParamSet set;
  bridge::declare(&p, &set);
  const std::string err = set.readYaml(YAML::Load("alpha: 3.0"));
  EXPECT_NE(err.find("alpha"), std::string::npos) << err;
  EXPECT_NE(set.readYaml(YAML::Load("min_frames: 2")), "");
  EXPECT_NE(set.readYaml(YAML::Load("no_such_key: 1")), "");
}
