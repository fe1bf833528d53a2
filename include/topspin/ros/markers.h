/// @file rviz markers of the pipeline: the table and net, the filtered state, the predicted arc,
/// the bounce point and the hit point with its uncertainty ellipsoid. Pure functions.
#pragma once

#include <visualization_msgs/MarkerArray.h>

#include <topspin/BallState.h>
#include <topspin/PredictedTrajectory.h>

#include "topspin/physics/table.h"

namespace topspin {
namespace bridge {

/// Colour of the predicted arc (r, g, b in [0, 1]): the rviz screenshot test looks for it.
constexpr float kArcColour[3] = {0.0f, 1.0f, 0.0f};

/// The playing surface, the lines and the net (frame `frame`).
visualization_msgs::MarkerArray tableMarkers(const physics::TableGeometry& table,
                                             const std::string& frame = "table");
/// Arc (line strip, kArcColour), bounce (orange sphere), hit (red sphere), hit uncertainty
/// (translucent ellipsoid of 2 σ from hit_covariance) and the filtered state (blue sphere).
visualization_msgs::MarkerArray predictionMarkers(const topspin::PredictedTrajectory& p);

/// The observations of the current flight as yellow points (ns "observations").
visualization_msgs::Marker observationMarker(const std::vector<geometry_msgs::Point>& points,
                                             const std::string& frame);

}  // namespace bridge
}  // namespace topspin
