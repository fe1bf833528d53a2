// Where the pan-tilt heads stand (pantilt::defaultPanTiltLayout, 001's layout): over the
// simulated shots up to 10 m/s the joint rates the true flight asks of each head stay within
// its velocity limit (printed; the bound of the layout's comment), the heads of the previous
// layout (1.3 m from the centre on both axes) were asked more; the layout check refuses
// non-finite poses, bases inside the table volume, duplicate and empty names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/scene.h"
#include "topspin/pantilt/pan_tilt_layout.h"

using namespace topspin;
using namespace topspin::pantilt;

namespace {

/// The largest joint rate [rad/s] that keeps `kin` aimed at the ball over the flights (finite
/// differences of the aim at 1 ms), launch to the hitting plane, bounces included.
double peakRate(const PanTiltKinematics& kin, const std::vector<physics::FlightResult>& flights,
                const physics::Propagator& prop) {
  double peak = 0.0;
  for (const physics::FlightResult& f : flights) {
    const double t0 = f.samples.front().t, t1 = f.samples.back().t;
    std::vector<double> times;
    for (double t = t0; t <= t1; t += 1e-3) times.push_back(t);
    const std::vector<physics::BallState> s = prop.statesAt(f.samples.front(), times, 1e-3);
    for (size_t i = 1; i < s.size(); ++i) {
      Eigen::Vector2d d = kin.aim(s[i].p) - kin.aim(s[i - 1].p);
      d(kPan) = std::remainder(d(kPan), 2 * M_PI);
      peak = std::max(peak, d.cwiseAbs().maxCoeff() / (s[i].t - s[i - 1].t));
    }
  }
  return peak;
}

}  // namespace

TEST(PanTiltLayout, TenMetresPerSecondStaysWithinTheVelocityLimit) {
  const physics::Model model = physics::loadModel("topspin");
  const physics::Propagator prop(model);
  sim::ShotConfig shots;
  shots.shots = 60;
  shots.seed = 11;
  shots.speed_min = 9.0;
  shots.speed_max = 10.0;
  std::vector<physics::FlightResult> flights;
  for (const physics::BallState& s0 : sim::generateShots(shots, model)) flights.push_back(prop.fly(s0, physics::FlyOptions()));
  const PanTiltLimits lim;
  const std::vector<PanTiltBase> layout = defaultPanTiltLayout();
  ASSERT_EQ(validateLayout(layout), "");
  for (const PanTiltBase& b : layout) {
    const double w = peakRate(b.kinematics(), flights, prop);
    std::printf("%s at (%.2f, %.2f, %.2f) m: peak joint rate %.2f rad/s for 9-10 m/s shots "
                "(limit %.1f)\n", b.name.c_str(), b.position.x(), b.position.y(), b.position.z(),
                w, lim.velocity_max);
    EXPECT_LE(w, 0.5 * lim.velocity_max) << b.name << ": under half the limit, as documented";
  }
  // The previous layout's right head (1.3, 1.3, 1.0) m, near the launch: asked more.
  PanTiltBase near{"near", Eigen::Vector3d(1.3, 1.3, 1.0), std::atan2(-1.3, -1.3)};
  const double w_near = peakRate(near.kinematics(), flights, prop);
  std::printf("previous right head at (1.3, 1.3, 1.0) m: peak %.2f rad/s\n", w_near);
  EXPECT_GT(w_near, 0.5 * lim.velocity_max);
}

TEST(PanTiltLayout, BadLayoutsAreRefusedWithOneSentence) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto refused = [](std::vector<PanTiltBase> l, const std::string& says) {
    const std::string e = validateLayout(l);
    EXPECT_NE(e.find(says), std::string::npos) << "'" << e << "'";
  };
  std::vector<PanTiltBase> l = defaultPanTiltLayout();
  refused({}, "no pan-tilt head");
  l[1].name = l[0].name;
  refused(l, "appears twice");
  l = defaultPanTiltLayout();
  l[0].name = "";
  refused(l, "empty name");
  l = defaultPanTiltLayout();
  l[0].position.y() = nan;
  refused(l, "finite");
  l = defaultPanTiltLayout();
  l[1].yaw = std::numeric_limits<double>::infinity();
  refused(l, "finite");
  l = defaultPanTiltLayout();
  l[1].position = Eigen::Vector3d(0.5, -0.3, 0.2);  // over the table, in the ball's flight
  refused(l, "pantilt_right: base (0.5, -0.3, 0.2) m is inside the table volume");
  l[1].position = Eigen::Vector3d(-1.0, 0.7, -0.3);  // under the table
  refused(l, "inside the table volume");
  // Beside, above the flight or far away: fine.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.0, 0.9, 0.2), Eigen::Vector3d(0.0, 0.0, 1.5),
                                   Eigen::Vector3d(-3.0, 0.0, 0.3)}) {
    l[1].position = p;
    EXPECT_EQ(validateLayout(l), "") << p.transpose();
  }
}
