#include "topspin/ros/markers.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "topspin/ros/converters.h"

namespace topspin {
namespace bridge {

namespace {
visualization_msgs::Marker base(const std::string& frame, const std::string& ns, int id, int type,
                                float r, float g, float b, float a) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = a;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  return m;
}

visualization_msgs::Marker box(const std::string& frame, const std::string& ns, int id, double x,
                               double y, double z, double sx, double sy, double sz, float r,
                               float g, float b, float a) {
  visualization_msgs::Marker m = base(frame, ns, id, visualization_msgs::Marker::CUBE, r, g, b, a);
  m.pose.position.x = x;
  m.pose.position.y = y;
  m.pose.position.z = z;
  m.scale.x = sx;
  m.scale.y = sy;
  m.scale.z = sz;
  return m;
}
}  // namespace

visualization_msgs::MarkerArray tableMarkers(const physics::TableGeometry& t,
                                             const std::string& frame) {
  visualization_msgs::MarkerArray a;
  const double z = t.surface_z;
  // Surface (dark blue, 3 cm thick below z), white lines and the net.
  a.markers.push_back(box(frame, "table", 0, 0, 0, z - 0.015, t.length, t.width, 0.03, 0.05f,
                          0.15f, 0.45f, 1.0f));
  a.markers.push_back(box(frame, "table", 1, 0, 0, z + 0.001, t.length, 0.003, 0.002, 1, 1, 1, 1));
  a.markers.push_back(box(frame, "table", 2, 0, t.halfWidth() - 0.01, z + 0.001, t.length, 0.02,
                          0.002, 1, 1, 1, 1));
  a.markers.push_back(box(frame, "table", 3, 0, -t.halfWidth() + 0.01, z + 0.001, t.length, 0.02,
                          0.002, 1, 1, 1, 1));
  if (t.net) {
    a.markers.push_back(box(frame, "table", 4, 0, 0, z + 0.5 * t.net_height, 0.01,
                            t.width + 2 * t.net_overhang, t.net_height, 0.9f, 0.9f, 0.9f, 0.6f));
  } else {
    // A netless setup: delete a net an earlier run may have left in rviz (same ns and id).
    visualization_msgs::Marker del;
    del.header.frame_id = frame;
    del.ns = "table";
    del.id = 4;
    del.action = visualization_msgs::Marker::DELETE;
    a.markers.push_back(del);
  }
  return a;
}

visualization_msgs::MarkerArray predictionMarkers(const topspin::PredictedTrajectory& p) {
  visualization_msgs::MarkerArray a;
  const std::string& f = p.header.frame_id;
  visualization_msgs::Marker arc = base(f, "arc", 0, visualization_msgs::Marker::LINE_STRIP,
                                        kArcColour[0], kArcColour[1], kArcColour[2], 1.0f);
  arc.header.stamp = p.header.stamp;
  arc.scale.x = 0.02;  // line width [m]
  arc.points = p.positions;
  if (arc.points.size() < 2) arc.action = visualization_msgs::Marker::DELETE;
  a.markers.push_back(arc);

  visualization_msgs::Marker state =
      base(f, "state", 0, visualization_msgs::Marker::SPHERE, 0.1f, 0.4f, 1.0f, 1.0f);
  state.pose.position = p.start.position;
  state.scale.x = state.scale.y = state.scale.z = 0.04;
  a.markers.push_back(state);

  visualization_msgs::Marker spin = base(f, "spin", 0, visualization_msgs::Marker::ARROW,
                                         kSpinColour[0], kSpinColour[1], kSpinColour[2], 1.0f);
  spin.header.stamp = p.header.stamp;
  const Eigen::Vector3d w(p.start.spin.x, p.start.spin.y, p.start.spin.z);
  const double rate = w.norm();
  if (p.start.spin_valid && std::isfinite(rate) && rate >= 1.0) {
    const double length =
        std::clamp(kSpinArrowPerRadS * rate, kSpinArrowMin, kSpinArrowMax);
    const Eigen::Vector3d tip = Eigen::Vector3d(p.start.position.x, p.start.position.y,
                                                p.start.position.z) + length / rate * w;
    spin.points = {p.start.position, toPointMsg(tip)};
    spin.scale.x = 0.012;  // shaft diameter [m]
    spin.scale.y = 0.03;   // head diameter [m]
    spin.scale.z = 0.04;   // head length [m]
  } else {
    spin.action = visualization_msgs::Marker::DELETE;
  }
  a.markers.push_back(spin);

  visualization_msgs::Marker bounce =
      base(f, "bounce", 0, visualization_msgs::Marker::CYLINDER, 1.0f, 0.55f, 0.0f, 1.0f);
  bounce.pose.position = p.bounce.position;
  bounce.scale.x = bounce.scale.y = 0.06;
  bounce.scale.z = 0.005;
  if (!p.has_bounce) bounce.action = visualization_msgs::Marker::DELETE;
  a.markers.push_back(bounce);

  visualization_msgs::Marker hit =
      base(f, "hit", 0, visualization_msgs::Marker::SPHERE, 1.0f, 0.0f, 0.0f, 1.0f);
  hit.pose.position = p.hit.position;
  hit.scale.x = hit.scale.y = hit.scale.z = 0.04;
  visualization_msgs::Marker ell =
      base(f, "hit_uncertainty", 0, visualization_msgs::Marker::SPHERE, 1.0f, 0.0f, 0.0f, 0.3f);
  ell.pose.position = p.hit.position;
  Eigen::Matrix3d C;
  for (int i = 0; i < 9; ++i) C(i / 3, i % 3) = p.hit_covariance[i];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (C + C.transpose()));
  if (es.info() == Eigen::Success && C.allFinite()) {
    Eigen::Matrix3d V = es.eigenvectors();
    if (V.determinant() < 0) V.col(2) = -V.col(2);
    const Eigen::Quaterniond q(V);
    ell.pose.orientation.x = q.x();
    ell.pose.orientation.y = q.y();
    ell.pose.orientation.z = q.z();
    ell.pose.orientation.w = q.w();
    const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
    // Diameter of the 2-σ ellipsoid, at least 5 mm so it stays visible.
    ell.scale.x = std::max(0.005, 4.0 * std::sqrt(ev(0)));
    ell.scale.y = std::max(0.005, 4.0 * std::sqrt(ev(1)));
    ell.scale.z = std::max(0.005, 4.0 * std::sqrt(ev(2)));
  }
  if (!p.has_hit) hit.action = ell.action = visualization_msgs::Marker::DELETE;
  a.markers.push_back(hit);
  a.markers.push_back(ell);
  return a;
}

visualization_msgs::Marker observationMarker(const std::vector<geometry_msgs::Point>& points,
                                             const std::string& frame) {
  visualization_msgs::Marker m =
      base(frame, "observations", 0, visualization_msgs::Marker::POINTS, 1.0f, 0.9f, 0.1f, 1.0f);
  m.scale.x = m.scale.y = 0.015;  // point size [m]
  m.points = points;
  if (points.empty()) m.action = visualization_msgs::Marker::DELETE;
  return m;
}

visualization_msgs::Marker lineOfSightMarker(const std::string& head, const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& end, bool on_ball,
                                             const std::string& frame) {
  const float grey = 0.55f;
  visualization_msgs::Marker m =
      on_ball ? base(frame, head, 0, visualization_msgs::Marker::ARROW, kSightColour[0],
                     kSightColour[1], kSightColour[2], 1.0f)
              : base(frame, head, 0, visualization_msgs::Marker::ARROW, grey, grey, grey, 0.8f);
  if (!origin.allFinite() || !end.allFinite()) {
    m.action = visualization_msgs::Marker::DELETE;
    return m;
  }
  m.points = {toPointMsg(origin), toPointMsg(end)};
  m.scale.x = 0.01;   // shaft diameter [m]
  m.scale.y = 0.025;  // head diameter [m]
  m.scale.z = 0.05;   // head length [m]
  return m;
}

}  // namespace bridge
}  // namespace topspin
