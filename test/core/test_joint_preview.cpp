// pantilt::previewCommand: the acceleration-limited joint's command planned over the next
// periods. A joint that follows a path with a kink (the line of sight at a bounce) trails it by
// about Δω² / (2 a) when it turns at the kink; previewed, it starts the turn before and the
// largest distance at the exposures falls (to well under half, once the plan has converged). Reachable paths are left as they are; bad input
// returns the nominal command.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "topspin/pantilt/joint_preview.h"

using namespace topspin::pantilt;

namespace {

/// Aim angle [rad] of a path with rate w0 before t_kink and w1 after [rad/s].
double kinkAim(double t, double t_kink, double w0, double w1) {
  return t < t_kink ? w0 * t : w0 * t_kink + w1 * (t - t_kink);
}

/// A joint tracks kinkAim from t = 0 (on the path, at rate w0), one command per period, each
/// acting one period after it is computed (as a head's latency), the nominal of each period
/// the path's chord over it (no feedback); returns the largest distance [rad] at the exposures
/// (the period boundaries).
double track(double t_kink, double w0, double w1, int periods, const JointPreviewConfig& cfg) {
  const double T = cfg.period;
  double q = 0.0, v = w0;
  double in_flight = w0;  // the command acting in the current period
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const double t = k * T;
    worst = std::max(worst, std::abs(q - kinkAim(t, t_kink, w0, w1)));
    // The command computed now acts over [t + T, t + 2T).
    std::vector<double> nominal;
    for (int j = 0; j <= periods; ++j)
      nominal.push_back((kinkAim(t + (j + 2) * T, t_kink, w0, w1) - kinkAim(t + (j + 1) * T, t_kink, w0, w1)) / T);
    // The joint's velocity when that command starts acting.
    const std::vector<double> at = previewPositions(v, {in_flight}, {T}, cfg);
    double v_next = v;
    {
      const double d = in_flight - v, tau = std::abs(d) / cfg.acceleration_max;
      v_next = tau >= T ? v + (d > 0 ? 1 : -1) * cfg.acceleration_max * T : in_flight;
    }
    const double next = periods > 0 ? previewCommand(v_next, nominal, cfg) : nominal[0];
    q += at[0];
    v = v_next;
    in_flight = next;
  }
  return worst;
}

}  // namespace

TEST(JointPreview, StartsTheTurnBeforeAKinkAndHalvesTheLag) {
  JointPreviewConfig cfg;
  cfg.period = 0.008;
  cfg.frame_offset = 0.008;
  // A bounce's turn, 1.4 -> -0.85 rad/s (2.25 rad/s at 300 rad/s^2), at several phases within
  // a period.
  for (double phase : {0.1, 0.4, 0.7, 0.95}) {
    const double t_kink = (6 + phase) * cfg.period;
    const double reactive = track(t_kink, 1.4, -0.85, 0, cfg);
    const double previewed = track(t_kink, 1.4, -0.85, 2, cfg);
    std::printf("kink at phase %.2f: largest distance at the exposures %.2f mrad reactive, %.2f "
                "mrad previewed\n", phase, 1e3 * reactive, 1e3 * previewed);
    EXPECT_GT(reactive, 4e-3) << "the reactive joint trails by about dw^2 / (2 a)";
    // Converged (JointPreviewConfig::sweeps): 0.15-0.35 of the reactive distance; the former
    // three coordinate-descent sweeps left 0.40-0.44 at phases 0.1 and 0.95 (a kink just
    // before an exposure: the demo's largest tracking error, issue 16).
    EXPECT_LT(previewed, 0.4 * reactive) << "phase " << phase;
  }
}

TEST(JointPreview, ReachablePathsAreLeftAlone) {
  JointPreviewConfig cfg;
  // Steps the joint reaches in a fraction of the period: the nominal command.
  EXPECT_NEAR(previewCommand(1.0, {1.0, 1.0, 1.0}, cfg), 1.0, 1e-6);
  EXPECT_NEAR(previewCommand(1.0, {1.05, 1.1, 1.12}, cfg), 1.05, 0.02);
  // A turn the joint cannot make in one period, one period ahead: it starts now.
  const double c = previewCommand(1.4, {1.4, -0.85, -0.85}, cfg);
  EXPECT_LT(c, 1.2);
  EXPECT_GT(c, -0.85);
  // Positions: a full period at the acceleration limit from rest covers a T^2 / 2.
  const std::vector<double> q = previewPositions(0.0, {100.0}, {cfg.period}, cfg);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_NEAR(q[0], 0.5 * cfg.acceleration_max * cfg.period * cfg.period, 1e-12);
}

TEST(JointPreview, BadInputReturnsTheNominalCommand) {
  JointPreviewConfig cfg;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(previewCommand(nan, {1.0, -1.0}, cfg), 1.0);
  EXPECT_EQ(previewCommand(0.0, {1.0, nan}, cfg), 1.0);
  EXPECT_EQ(previewCommand(0.0, {2.0}, cfg), 2.0);
  EXPECT_EQ(previewCommand(0.0, {}, cfg), 0.0);
  JointPreviewConfig bad = cfg;
  bad.acceleration_max = -1.0;
  EXPECT_NE(bad.validate().find("acceleration_max"), std::string::npos);
  EXPECT_EQ(previewCommand(0.0, {1.0, -3.0}, bad), 1.0);
  bad = cfg;
  bad.frame_offset = 2 * cfg.period;
  EXPECT_NE(bad.validate().find("frame_offset"), std::string::npos);
  EXPECT_TRUE(previewPositions(0.0, {1.0}, {0.001}, bad).empty());
  EXPECT_EQ(cfg.validate(), "");
}
