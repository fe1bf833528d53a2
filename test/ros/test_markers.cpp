// rviz markers: the arc carries the colour the screenshot test looks for, the hit ellipsoid is
// the 2-sigma ellipsoid of the hit covariance, and missing parts are deleted, not left stale.
#include <gtest/gtest.h>

#include "topspin/ros/markers.h"

using namespace topspin;

namespace {
const visualization_msgs::Marker* find(const visualization_msgs::MarkerArray& a,
                                       const std::string& ns) {
  for (const auto& m : a.markers)
    if (m.ns == ns) return &m;
  return nullptr;
}
}  // namespace

TEST(Markers, PredictionMarkers) {
  topspin::PredictedTrajectory p;
  p.header.frame_id = "table";
  for (int i = 0; i < 30; ++i) {
    geometry_msgs::Point q;
    q.x = 1.0 - 0.07 * i;
    p.positions.push_back(q);
  }
  p.has_bounce = true;
  p.has_hit = true;
  p.hit.position.x = -1.37;
  // Covariance diag(σx², σy², σz²) with σ = 1, 3, 2 cm.
  p.hit_covariance = {1e-4, 0, 0, 0, 9e-4, 0, 0, 0, 4e-4};
  const visualization_msgs::MarkerArray a = bridge::predictionMarkers(p);
  const auto* arc = find(a, "arc");
  ASSERT_NE(arc, nullptr);
  EXPECT_EQ(arc->type, visualization_msgs::Marker::LINE_STRIP);
  EXPECT_EQ(arc->points.size(), 30u);
  EXPECT_FLOAT_EQ(arc->color.g, bridge::kArcColour[1]);
  EXPECT_FLOAT_EQ(arc->color.r, bridge::kArcColour[0]);
  const auto* ell = find(a, "hit_uncertainty");
  ASSERT_NE(ell, nullptr);
  // Eigenvalues ascending: 1e-4, 4e-4, 9e-4 -> diameters 4σ = 0.04, 0.08, 0.12 m.
  EXPECT_NEAR(ell->scale.x, 0.04, 1e-9);
  EXPECT_NEAR(ell->scale.y, 0.08, 1e-9);
  EXPECT_NEAR(ell->scale.z, 0.12, 1e-9);
  EXPECT_DOUBLE_EQ(ell->pose.position.x, -1.37);
  EXPECT_EQ(find(a, "bounce")->action, visualization_msgs::Marker::ADD);

  p.has_hit = false;
  p.has_bounce = false;
  p.positions.clear();
  const visualization_msgs::MarkerArray b = bridge::predictionMarkers(p);
  EXPECT_EQ(find(b, "hit")->action, visualization_msgs::Marker::DELETE);
  EXPECT_EQ(find(b, "hit_uncertainty")->action, visualization_msgs::Marker::DELETE);
  EXPECT_EQ(find(b, "bounce")->action, visualization_msgs::Marker::DELETE);
  EXPECT_EQ(find(b, "arc")->action, visualization_msgs::Marker::DELETE);
}

TEST(Markers, TableMarkersCoverTheTable) {
  physics::TableGeometry t;
  const visualization_msgs::MarkerArray a = bridge::tableMarkers(t);
  ASSERT_FALSE(a.markers.empty());
  EXPECT_DOUBLE_EQ(a.markers[0].scale.x, 2.74);
  EXPECT_DOUBLE_EQ(a.markers[0].scale.y, 1.525);
  bool net = false;
  for (const auto& m : a.markers)
    if (std::abs(m.scale.z - t.net_height) < 1e-12) net = true;
  EXPECT_TRUE(net);
}

// The spin arrow starts on the ball and points along ω, its length 1 mm per rad/s within the
// bounds; it is deleted while the spin is not valid (a stale arrow would show a spin nobody has).
TEST(Markers, SpinArrowOnTheBall) {
  topspin::PredictedTrajectory p;
  p.header.frame_id = "table";
  p.start.position.x = 0.5;
  p.start.position.y = -0.2;
  p.start.position.z = 0.3;
  p.start.spin.x = 0.0;
  p.start.spin.y = -120.0;
  p.start.spin.z = 160.0;  // |ω| = 200 rad/s -> 0.2 m
  p.start.spin_valid = true;
  const visualization_msgs::MarkerArray a = bridge::predictionMarkers(p);
  const auto* arrow = find(a, "spin");
  ASSERT_NE(arrow, nullptr);
  ASSERT_EQ(arrow->action, visualization_msgs::Marker::ADD);
  EXPECT_EQ(arrow->type, visualization_msgs::Marker::ARROW);
  EXPECT_FLOAT_EQ(arrow->color.r, bridge::kSpinColour[0]);
  EXPECT_FLOAT_EQ(arrow->color.b, bridge::kSpinColour[2]);
  ASSERT_EQ(arrow->points.size(), 2u);
  EXPECT_DOUBLE_EQ(arrow->points[0].x, 0.5);
  EXPECT_DOUBLE_EQ(arrow->points[0].z, 0.3);
  EXPECT_NEAR(arrow->points[1].x - 0.5, 0.0, 1e-12);
  EXPECT_NEAR(arrow->points[1].y + 0.2, -0.2 * 0.6, 1e-12);
  EXPECT_NEAR(arrow->points[1].z - 0.3, 0.2 * 0.8, 1e-12);
  // Beyond the bounds: clamped; at 5000 rad/s still 0.6 m.
  p.start.spin.y = 0.0;
  p.start.spin.z = 5000.0;
  const visualization_msgs::MarkerArray fa = bridge::predictionMarkers(p);
  const auto* fast = find(fa, "spin");
  EXPECT_NEAR(fast->points[1].z - fast->points[0].z, bridge::kSpinArrowMax, 1e-12);
  p.start.spin.z = 10.0;
  const visualization_msgs::MarkerArray sa = bridge::predictionMarkers(p);
  const auto* slow = find(sa, "spin");
  EXPECT_NEAR(slow->points[1].z - slow->points[0].z, bridge::kSpinArrowMin, 1e-12);
  p.start.spin_valid = false;
  const visualization_msgs::MarkerArray invalid = bridge::predictionMarkers(p);
  EXPECT_EQ(find(invalid, "spin")->action, visualization_msgs::Marker::DELETE);
  p.start.spin_valid = true;
  p.start.spin.z = std::nan("");
  const visualization_msgs::MarkerArray nan = bridge::predictionMarkers(p);
  EXPECT_EQ(find(nan, "spin")->action, visualization_msgs::Marker::DELETE);
}

TEST(Markers, LineOfSight) {
  const Eigen::Vector3d o(-1.3, -2.2, 1.0), e(0.2, 0.1, 0.3);
  const visualization_msgs::Marker seen = bridge::lineOfSightMarker("pantilt_left", o, e, true, "table");
  EXPECT_EQ(seen.ns, "pantilt_left");
  EXPECT_EQ(seen.header.frame_id, "table");
  EXPECT_EQ(seen.action, visualization_msgs::Marker::ADD);
  ASSERT_EQ(seen.points.size(), 2u);
  EXPECT_DOUBLE_EQ(seen.points[0].y, -2.2);
  EXPECT_DOUBLE_EQ(seen.points[1].x, 0.2);
  EXPECT_FLOAT_EQ(seen.color.g, bridge::kSightColour[1]);
  EXPECT_FLOAT_EQ(seen.color.r, bridge::kSightColour[0]);
  const visualization_msgs::Marker pointing =
      bridge::lineOfSightMarker("pantilt_left", o, e, false, "table");
  EXPECT_NE(pointing.color.g, bridge::kSightColour[1]);  // not the colour of a head on the ball
  EXPECT_EQ(pointing.action, visualization_msgs::Marker::ADD);
  const visualization_msgs::Marker bad = bridge::lineOfSightMarker(
      "pantilt_left", o, Eigen::Vector3d(std::nan(""), 0, 0), true, "table");
  EXPECT_EQ(bad.action, visualization_msgs::Marker::DELETE);
}
