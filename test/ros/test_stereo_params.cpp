// topspin/StereoTriangulation's parameter table agrees with config/stereo_triangulation.yaml
// and refuses bad values; the CameraInfo converter round-trips and names bad fields.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "topspin/ros/stereo_params.h"

using namespace topspin;

TEST(StereoParams, YamlMatchesCode) {
  bridge::StereoParams code;
  bridge::ParamSet code_set;
  bridge::declare(&code, &code_set);
  bridge::StereoParams from_yaml;
  bridge::ParamSet yaml_set;
  bridge::declare(&from_yaml, &yaml_set);
  const YAML::Node node =
      YAML::LoadFile(std::string(TOPSPIN_SOURCE_DIR) + "/config/stereo_triangulation.yaml");
  ASSERT_EQ(yaml_set.readYaml(node), "");
  for (const auto& name : code_set.names()) EXPECT_TRUE(node[name]) << "undocumented " << name;
  EXPECT_EQ(node.size(), code_set.names().size());
  EXPECT_EQ(yaml_set.values(), code_set.values());
}

TEST(StereoParams, BadValuesAreRefusedByName) {
  bridge::StereoParams p;
  bridge::ParamSet set;
  bridge::declare(&p, &set);
  const std::string err = set.readYaml(YAML::Load("pixel_sigma: -1.0"));
  EXPECT_NE(err.find("pixel_sigma"), std::string::npos) << err;
  bridge::ParamSet set2;
  bridge::declare(&p, &set2);
  EXPECT_NE(set2.readYaml(YAML::Load("queue_size: 0")).find("queue_size"), std::string::npos);
}

TEST(StereoParams, CameraInfoRoundTripAndValidation) {
  const vision::CameraInfo c =
      vision::loadCameraInfo(std::string(TOPSPIN_SOURCE_DIR) + "/config/camera_left.yaml");
  const sensor_msgs::CameraInfo m = bridge::toMsg(c, "stereo_left_optical");
  EXPECT_EQ(m.header.frame_id, "stereo_left_optical");
  vision::CameraInfo back;
  ASSERT_EQ(bridge::fromMsg(m, &back), "");
  EXPECT_TRUE(back.K.isApprox(c.K));
  EXPECT_EQ(back.D, c.D);
  EXPECT_EQ(back.width, c.width);
  auto bad = m;
  bad.K[0] = 0.0;
  vision::CameraInfo untouched = c;
  EXPECT_NE(bridge::fromMsg(bad, &untouched).find("fx"), std::string::npos);
  EXPECT_TRUE(untouched.K.isApprox(c.K)) << "a bad message must not change the output";
  bad = m;
  bad.D = {0.1, 0.2};
  EXPECT_NE(bridge::fromMsg(bad, &untouched).find("distortion_coefficients"), std::string::npos);
  bad = m;
  bad.distortion_model = "rational_polynomial";
  EXPECT_NE(bridge::fromMsg(bad, &untouched).find("distortion_model"), std::string::npos);
  bad = m;
  bad.width = 0;
  EXPECT_NE(bridge::fromMsg(bad, &untouched).find("image_width"), std::string::npos);
}
