// ~setup on the nodelets (contracts.md section 12): the one loader every geometry nodelet calls
// puts the model on the setup or refuses it with one line naming the parameter, file, line and
// field; the netless table drops the net marker; the prediction message carries the net.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "topspin/estimation/predictor.h"
#include "topspin/ros/converters.h"
#include "topspin/ros/markers.h"
#include "topspin/ros/node_params.h"
#include "topspin/ros/prediction_params.h"
#include "topspin/ros/rebound_params.h"
#include "topspin/ros/simulator_params.h"

using namespace topspin;

namespace {
std::string scratch(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(SetupParam, PresetsAndFilesPutTheModelOnTheSetup) {
  physics::Model m;
  std::string err;
  ASSERT_TRUE(bridge::loadModelParam("topspin", "no_net", &m, &err)) << err;
  EXPECT_FALSE(m.table.net);
  ASSERT_TRUE(bridge::loadModelParam("topspin", "ittf", &m, &err)) << err;
  EXPECT_TRUE(m.table.net);
  const std::string lab =
      scratch("lab.yaml", "table: {length: 2.0, width: 1.0, surface_offset: 0.005}\nnet: none\n");
  ASSERT_TRUE(bridge::loadModelParam("chen2010", lab, &m, &err)) << err;
  EXPECT_DOUBLE_EQ(m.table.length, 2.0);
  EXPECT_DOUBLE_EQ(m.table.width, 1.0);
  EXPECT_DOUBLE_EQ(m.table.surface_z, 0.005);
  EXPECT_FALSE(m.table.net);
  EXPECT_DOUBLE_EQ(m.flight.k_d, 0.1196);  // the model itself is untouched
}

TEST(SetupParam, BadValuesAreOneClearLine) {
  physics::Model m;
  std::string err;
  EXPECT_FALSE(bridge::loadModelParam("topspin", "ittf2", &m, &err));
  EXPECT_EQ(err.rfind("parameter ~setup: ", 0), 0u) << err;
  EXPECT_NE(err.find("ittf2"), std::string::npos) << err;
  const std::string bad = scratch("bad_lab.yaml", "table:\n  length: 2.74\n  width: -1\n");
  err.clear();
  EXPECT_FALSE(bridge::loadModelParam("topspin", bad, &m, &err));
  EXPECT_EQ(err.rfind("parameter ~setup: ", 0), 0u) << err;
  EXPECT_NE(err.find("bad_lab.yaml:3: table.width"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  // A bad model is still named as the model.
  err.clear();
  EXPECT_FALSE(bridge::loadModelParam("nomodel", "ittf", &m, &err));
  EXPECT_EQ(err.rfind("parameter ~model: ", 0), 0u) << err;
  // The parameter tables carry ~setup with the ittf default.
  for (auto names : {[] {
                       bridge::PredictionParams p;
                       bridge::ParamSet s;
                       bridge::declare(&p, &s);
                       return s.names();
                     }(),
                     [] {
                       bridge::SimulatorParams p;
                       bridge::ParamSet s;
                       bridge::declare(&p, &s);
                       return s.names();
                     }(),
                     [] {
                       bridge::ReboundNodeParams p;
                       bridge::ParamSet s;
                       bridge::declare(&p, &s);
                       return s.names();
                     }()})
    EXPECT_NE(std::find(names.begin(), names.end(), "setup"), names.end());
  EXPECT_EQ(bridge::PredictionParams().setup, "ittf");
}

TEST(SetupParam, NetlessTableDropsTheNetMarker) {
  physics::TableGeometry t;
  t.net = false;
  const visualization_msgs::MarkerArray a = bridge::tableMarkers(t);
  bool deleted = false;
  for (const auto& m : a.markers) {
    if (m.action == visualization_msgs::Marker::ADD) {
      EXPECT_GT(std::abs(m.scale.z - t.net_height), 1e-9) << "a net-sized marker on no net";
    }
    if (m.ns == "table" && m.id == 4) deleted = m.action == visualization_msgs::Marker::DELETE;
  }
  EXPECT_TRUE(deleted);
}

TEST(SetupParam, PredictionMessageCarriesTheNetContactProbability) {
  physics::Model m;
  std::string err;
  ASSERT_TRUE(bridge::loadModelParam("topspin", "ittf", &m, &err)) << err;
  physics::BallState s;
  s.p = Eigen::Vector3d(1.0, 0.0, 0.14);
  s.v = Eigen::Vector3d(-6.0, 0.0, 0.2);
  estimation::PredictionRequest req;
  const estimation::StateCovariance cov = estimation::StateCovariance::Identity() * 1e-6;
  const estimation::Prediction p = estimation::predict(m, s, cov, req);
  ASSERT_TRUE(p.ok);
  const topspin::PredictedTrajectory msg =
      bridge::toMsg(p, topspin::BallState(), req.plane, "table");
  EXPECT_DOUBLE_EQ(msg.net_contact_probability, p.net.contact_probability);
  EXPECT_EQ(msg.stopped_at_net, p.stopped_at_net);
  EXPECT_GT(msg.net_contact_probability, 0.0);
}
