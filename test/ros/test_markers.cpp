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
