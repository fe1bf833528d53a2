/// @file Scoring of `topspin predict` against the input's own later samples: the bounce-point
/// error and the position error 0.1 / 0.2 / 0.3 s ahead (the real-data figures of issue 3).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "topspin/estimation/predictor.h"
#include "topspin/io/trajectory_csv.h"

namespace topspin {
namespace eval {

struct TrajectoryScore {
  std::string id;
  double bounce_error = NAN;      ///< horizontal (x, y) distance, predicted vs measured [m]
  double ahead_error[3] = {NAN, NAN, NAN};  ///< |Δp| at 0.1, 0.2, 0.3 s after the N-th sample [m]
};

/// The measured bounce is where the parabolas z(t) fitted before and after the lowest sample
/// meet (independent of the table height), x and y from the pre-bounce fit at that time.
TrajectoryScore scoreTrajectory(const io::Trajectory& measured, int frames,
                                const io::Trajectory& predicted,
                                const estimation::Prediction& prediction,
                                const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                                const physics::Model& model);

/// trajectory -> spin_class from a CSV with those two columns (the mpi-launcher index.csv).
std::map<std::string, std::string> readClasses(const std::string& path);

/// Writes one row per trajectory and prints the summary (per class when classes are given).
void writeScores(const std::string& path, const std::vector<TrajectoryScore>& scores,
                 const std::map<std::string, std::string>& classes);

}  // namespace eval
}  // namespace topspin
