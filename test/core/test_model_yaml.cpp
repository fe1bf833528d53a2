// Models: presets by name, YAML round trip, and errors that name the field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "topspin/physics/model.h"

using namespace topspin::physics;

TEST(Model, PresetsHaveThePapersConstants) {
  const Model c = preset("chen2010");
  EXPECT_DOUBLE_EQ(c.flight.k_d, 0.1196);
  EXPECT_DOUBLE_EQ(c.flight.k_m, 0.003);
  EXPECT_DOUBLE_EQ(c.rebound.restitution, 0.97);
  EXPECT_DOUBLE_EQ(c.rebound.friction, 0.22);
  const Model n = preset("nakashima2014");
  EXPECT_DOUBLE_EQ(n.flight.rho, 1.184);
  EXPECT_DOUBLE_EQ(n.flight.gravity, 9.8);
  EXPECT_DOUBLE_EQ(n.flight.a_D, 0.505);
  EXPECT_DOUBLE_EQ(n.flight.b_M, -0.026);
  EXPECT_DOUBLE_EQ(n.rebound.restitution, 0.93);
  EXPECT_DOUBLE_EQ(n.rebound.friction, 0.25);
  const Model z = preset("zhang2014");
  EXPECT_DOUBLE_EQ(z.flight.ball.mass, 0.00275);
  EXPECT_DOUBLE_EQ(z.rebound.b5.x(), 25.0);
  for (const auto& name : presetNames()) EXPECT_EQ(validate(preset(name)), "") << name;
}

TEST(Model, UnknownPresetIsRefused) {
  try {
    loadModel("chen2011");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("chen2011"), std::string::npos);
  }
}

TEST(Model, YamlRoundTrip) {
  for (const auto& name : presetNames()) {
    Model m = preset(name);
    m.flight.wind = Eigen::Vector3d(0.1, -0.2, 0.0);
    m.flight.spin_decay = 0.3;
    m.table.surface_z = 0.004;
    const Model back = modelFromYaml(modelToYaml(m));
    EXPECT_EQ(modelToYaml(back), modelToYaml(m)) << name;
    EXPECT_EQ(back.flight.wind, m.flight.wind);
    EXPECT_EQ(back.rebound.kind, m.rebound.kind);
  }
}

TEST(Model, PartialYamlKeepsBaseDefaults) {
  const Model m = modelFromYaml("base: chen2010\nflight:\n  k_d: 0.13\n");
  EXPECT_DOUBLE_EQ(m.flight.k_d, 0.13);
  EXPECT_DOUBLE_EQ(m.flight.k_m, 0.003);
  EXPECT_EQ(m.rebound.kind, topspin::rebound::ReboundKind::kChenFriction);
}

namespace {
std::string errorOf(const std::string& yaml) {
  try {
    modelFromYaml(yaml, "m.yaml");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Model, YamlErrorsNameTheField) {
  EXPECT_NE(errorOf("flight:\n  k_d: -0.1\n").find("flight.k_d"), std::string::npos);
  EXPECT_NE(errorOf("flight:\n  k_d: .nan\n").find("flight.k_d"), std::string::npos);
  EXPECT_NE(errorOf("flight:\n  k_dd: 0.1\n").find("flight.k_dd"), std::string::npos);
  EXPECT_NE(errorOf("flight:\n  gravity: heavy\n").find("flight.gravity"), std::string::npos);
  EXPECT_NE(errorOf("rebound:\n  kind: bouncy\n").find("rebound.kind"), std::string::npos);
  EXPECT_NE(errorOf("rebound:\n  friction: -1\n").find("rebound.friction"), std::string::npos);
  EXPECT_NE(errorOf("rebound:\n  b1: [1]\n").find("rebound.b1"), std::string::npos);
  EXPECT_NE(errorOf("ball:\n  mass: 0\n").find("ball.mass"), std::string::npos);
  EXPECT_NE(errorOf("colour: white\n").find("colour"), std::string::npos);
  EXPECT_NE(errorOf("flight: [1, 2]\n").find("flight"), std::string::npos);
  EXPECT_NE(errorOf("a: [unclosed\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(errorOf("").find("empty"), std::string::npos);
  EXPECT_NE(errorOf("base: nobody\n").find("nobody"), std::string::npos);
}

TEST(Model, LoadsFromFile) {
  const std::string path = testing::TempDir() + "/topspin_model.yaml";
  {
    std::ofstream out(path);
    out << modelToYaml(preset("zhang2014"));
  }
  EXPECT_EQ(modelToYaml(loadModel(path)), modelToYaml(preset("zhang2014")));
  std::remove(path.c_str());
  EXPECT_THROW(loadModel(path), ModelError);
}

TEST(Model, ShippedConfigFilesLoad) {
  for (const auto& name : presetNames()) {
    const std::string path = std::string(TOPSPIN_SOURCE_DIR) + "/config/models/" + name + ".yaml";
    Model m;
    ASSERT_NO_THROW(m = loadModel(path)) << path;
    // The shipped YAML and the preset in code must not disagree (defaults in one place).
    Model p = preset(name);
    p.name = m.name;
    EXPECT_EQ(modelToYaml(m), modelToYaml(p)) << path;
  }
}
