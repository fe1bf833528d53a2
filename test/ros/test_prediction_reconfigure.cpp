// dynamic_reconfigure of TrajectoryPrediction is checked like its parameters (issue 20 item 5):
// a non-finite or out-of-range value is refused with the parameter's name and the old value is
// kept (and reported back); the valid values of the same request are taken.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "topspin/ros/prediction_reconfigure.h"

using namespace topspin;

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool names(const std::vector<std::string>& refused, const std::string& param) {
  for (const auto& r : refused)
    if (r.find("~" + param + ":") != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(PredictionReconfigure, NanGateIsRefusedAndTheOldOneKept) {
  bridge::PredictionParams p;
  topspin::PredictionConfig c = topspin::PredictionConfig::__getDefault__();
  c.gate_chi2 = kNan;
  c.horizon = 2.0;  // valid, taken in the same request
  const auto refused = bridge::applyReconfigure(&c, &p);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_TRUE(names(refused, "gate_chi2")) << refused[0];
  EXPECT_DOUBLE_EQ(p.ekf.gate_chi2, 16.27);
  EXPECT_DOUBLE_EQ(c.gate_chi2, 16.27);  // the server reports the value in use
  EXPECT_DOUBLE_EQ(p.request.horizon, 2.0);
}

TEST(PredictionReconfigure, EveryNumberRefusesNonFiniteAndOutOfRange) {
  // Each numeric value, each bad kind, in a seeded order: the refused one is named, the others
  // keep their values, nothing non-finite enters the parameters.
  const std::vector<std::string> fields = {"gate_chi2", "accel_noise", "spin_noise",
                                           "hit_plane_value", "horizon"};
  const std::vector<double> bad = {kNan, kInf, -kInf, -1e9, 1e9};
  std::mt19937 rng(20);
  int tried = 0;
  for (int round = 0; round < 3; ++round) {
    for (const std::string& f : fields) {
      const double v = bad[std::uniform_int_distribution<size_t>(0, bad.size() - 1)(rng)];
      bridge::PredictionParams p, before;
      topspin::PredictionConfig c = topspin::PredictionConfig::__getDefault__();
      double* slot = f == "gate_chi2"     ? &c.gate_chi2
                     : f == "accel_noise" ? &c.accel_noise
                     : f == "spin_noise"  ? &c.spin_noise
                     : f == "horizon"     ? &c.horizon
                                          : &c.hit_plane_value;
      *slot = v;
      const auto refused = bridge::applyReconfigure(&c, &p);
      ASSERT_EQ(refused.size(), 1u) << f << " = " << v;
      EXPECT_TRUE(names(refused, f)) << refused[0];
      EXPECT_TRUE(std::isfinite(*slot));
      EXPECT_DOUBLE_EQ(p.ekf.gate_chi2, before.ekf.gate_chi2);
      EXPECT_DOUBLE_EQ(p.ekf.accel_noise, before.ekf.accel_noise);
      EXPECT_DOUBLE_EQ(p.ekf.spin_noise, before.ekf.spin_noise);
      EXPECT_DOUBLE_EQ(p.request.plane.value, before.request.plane.value);
      EXPECT_DOUBLE_EQ(p.request.horizon, before.request.horizon);
      ++tried;
    }
  }
  EXPECT_EQ(tried, 15);
}

TEST(PredictionReconfigure, UnknownAxisIsRefused) {
  bridge::PredictionParams p;
  topspin::PredictionConfig c = topspin::PredictionConfig::__getDefault__();
  c.hit_plane_axis = "y";
  const auto refused = bridge::applyReconfigure(&c, &p);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_TRUE(names(refused, "hit_plane_axis"));
  EXPECT_EQ(c.hit_plane_axis, "x");
}

TEST(PredictionReconfigure, ValidValuesAreAllTaken) {
  bridge::PredictionParams p;
  topspin::PredictionConfig c = topspin::PredictionConfig::__getDefault__();
  c.gate_chi2 = 25.0;
  c.accel_noise = 1.0;
  c.spin_noise = 10.0;
  c.hit_plane_axis = "z";
  c.hit_plane_value = 0.2;
  c.horizon = 1.0;
  EXPECT_TRUE(bridge::applyReconfigure(&c, &p).empty());
  EXPECT_DOUBLE_EQ(p.ekf.gate_chi2, 25.0);
  EXPECT_DOUBLE_EQ(p.ekf.accel_noise, 1.0);
  EXPECT_DOUBLE_EQ(p.ekf.spin_noise, 10.0);
  EXPECT_EQ(p.hit_plane_axis, "z");
  EXPECT_DOUBLE_EQ(p.request.plane.value, 0.2);
  EXPECT_DOUBLE_EQ(p.request.horizon, 1.0);
}
