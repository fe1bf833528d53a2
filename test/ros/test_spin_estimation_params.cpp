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

TEST(SpinEstimationParams, DefaultsAgreeWithTheCore) {
  const bridge::SpinEstimationParams p;
  const vision::BrandRecognitionConfig r;
  const vision::BrandSpinConfig s;
  EXPECT_DOUBLE_EQ(p.threshold, r.threshold);
  EXPECT_DOUBLE_EQ(p.relative_threshold, r.relative_threshold);
  EXPECT_DOUBLE_EQ(p.alpha, r.alpha);
  EXPECT_DOUBLE_EQ(p.min_confidence, r.min_confidence);
  EXPECT_DOUBLE_EQ(p.min_confidence, s.min_confidence);
  EXPECT_DOUBLE_EQ(p.brand_angular_radius, r.brand_angular_radius);
  EXPECT_DOUBLE_EQ(p.brand_angular_radius, sim::BrandRenderConfig().brand.angular_radius);
  EXPECT_EQ(p.min_frames, s.min_frames);
  EXPECT_DOUBLE_EQ(p.max_rate, s.max_rate);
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
