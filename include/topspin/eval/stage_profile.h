/// @file Where a frame's latency goes: the wall time each camera frame reached each stage of the
/// pipeline (images available, stereo callback entry, detected, triangulated, observation
/// published, prediction entry, prediction published, prediction received), per-stage p50 / p99
/// of the intervals between consecutive stages, and which stages the slowest frames spent their
/// time in. Fed by the nodelets' FrameTiming messages (DemoScorer); plain C++.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace topspin {
namespace eval {

/// One interval between consecutive stages, over the frames that reached every stage.
struct StageInterval {
  std::string from, to;
  double p50 = 0.0, p99 = 0.0, max = 0.0;  ///< [s]
  /// Mean of this interval over the tail frames (total at or above the total's p99) [s].
  double tail_mean = 0.0;
};

struct StageSummary {
  int frames = 0;       ///< frames that reached every stage (the ones summarised)
  int incomplete = 0;   ///< frames that missed a stage (no observation, no prediction, ...)
  std::vector<StageInterval> intervals;
  double total_p50 = 0.0, total_p99 = 0.0, total_max = 0.0;  ///< first -> last stage [s]
  int tail_frames = 0;  ///< frames with a total at or above total_p99
  /// Summarised frames (and tail frames) in which a camera searched the full frame [-].
  int full_frame_frames = 0, tail_full_frame_frames = 0;
  /// The table (ms) and a JSON object (s) of the above.
  std::string table() const;
  std::string json() const;
};

class StageProfile {
 public:
  /// `stages`: the stage names in pipeline order (at least two, distinct).
  explicit StageProfile(std::vector<std::string> stages);
  /// The image-mode pipeline's stages, in order.
  static std::vector<std::string> imagePipelineStages();
  /// Frame `frame` (its stamp as an integer key, e.g. [us]) reached `stage` at `wall` [s].
  /// False (and nothing recorded) for an unknown stage, a non-finite time, or once
  /// `max_frames` frames are held.
  bool add(std::int64_t frame, const std::string& stage, double wall);
  /// Cameras that searched the full frame for this frame's ball [-].
  void addFullFrameSearches(std::int64_t frame, int cameras);
  StageSummary summary() const;
  static constexpr std::size_t kMaxFrames = 200000;

 private:
  struct Frame {
    std::vector<double> wall;  ///< per stage, NaN until reached [s]
    int full_frame = 0;
  };
  Frame& frame(std::int64_t key);
  std::vector<std::string> stages_;
  std::map<std::int64_t, Frame> frames_;
};

}  // namespace eval
}  // namespace topspin
