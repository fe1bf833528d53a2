/// @file rviz markers of the pipeline: the table and net, the filtered state with its spin arrow,
/// the predicted arc, the bounce point and the hit point with its uncertainty ellipsoid, the
/// observations, and the pan-tilt heads' lines of sight. Pure functions.
#pragma once

#include <Eigen/Core>
#include <visualization_msgs/MarkerArray.h>

#include <topspin/BallState.h>
#include <topspin/PredictedTrajectory.h>

#include "topspin/physics/table.h"

namespace topspin {
namespace bridge {

/// Colour of the predicted arc (r, g, b in [0, 1]): the rviz screenshot test looks for it.
constexpr float kArcColour[3] = {0.0f, 1.0f, 0.0f};
/// Colour of the spin arrow on the ball (magenta) and of a head's line of sight while it sees
/// the ball (cyan); the rviz screenshot test looks for both.
constexpr float kSpinColour[3] = {1.0f, 0.0f, 1.0f};
constexpr float kSightColour[3] = {0.0f, 0.9f, 0.9f};
/// Spin arrow length per rad/s [m s / rad] (100 rad/s: 10 cm), kept in [kSpinArrowMin,
/// kSpinArrowMax] [m] so that a slow spin stays visible and a fast one stays on the screen.
constexpr double kSpinArrowPerRadS = 1e-3, kSpinArrowMin = 0.05, kSpinArrowMax = 0.6;

/// The playing surface, the lines and the net (frame `frame`).
visualization_msgs::MarkerArray tableMarkers(const physics::TableGeometry& table,
                                             const std::string& frame = "table");
/// Arc (line strip, kArcColour), bounce (orange sphere), hit (red sphere), hit uncertainty
/// (translucent ellipsoid of 2 σ from hit_covariance), the filtered state (blue sphere) and its
/// spin (ns "spin": an arrow from the ball along ω, kSpinColour, kSpinArrowPerRadS long per
/// rad/s; deleted while the spin is not valid or below 1 rad/s).
visualization_msgs::MarkerArray predictionMarkers(const topspin::PredictedTrajectory& p);

/// The observations of the current flight as yellow points (ns "observations").
visualization_msgs::Marker observationMarker(const std::vector<geometry_msgs::Point>& points,
                                             const std::string& frame);

/// A pan-tilt head's line of sight (ns = the head's name, an arrow from the camera centre
/// `origin` to `end`, frame `frame`): kSightColour while the head sees the ball (`on_ball`),
/// grey while it points at a prediction or holds. DELETE when an end is not finite.
visualization_msgs::Marker lineOfSightMarker(const std::string& head, const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& end, bool on_ball,
                                             const std::string& frame);

}  // namespace bridge
}  // namespace topspin
