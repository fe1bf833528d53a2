#include "topspin/eval/stage_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "topspin/eval/prediction_score.h"
#include "topspin/io/json_number.h"

namespace topspin {
namespace eval {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

StageProfile::StageProfile(std::vector<std::string> stages) : stages_(std::move(stages)) {
  if (stages_.size() < 2) throw std::invalid_argument("stage profile: need at least two stages");
  if (std::set<std::string>(stages_.begin(), stages_.end()).size() != stages_.size())
    throw std::invalid_argument("stage profile: stage names must be distinct");
}

std::vector<std::string> StageProfile::imagePipelineStages() {
  return {"images_available",      // BallSimulator: the pair rendered, before its publish
          "stereo_entry",          // StereoTriangulation: synchronised pair callback entry
          "detected",              // ball detected in every camera
          "triangulated",          // position and covariance
          "observation_published", // BallObservation published
          "prediction_entry",      // TrajectoryPrediction: observation callback entry
          "prediction_published",  // EKF update + prediction, PredictedTrajectory published
          "prediction_received"};  // BallSimulator: the prediction arrived (latency end)
}

StageProfile::Frame& StageProfile::frame(std::int64_t key) {
  auto it = frames_.find(key);
  if (it != frames_.end()) return it->second;
  Frame& f = frames_[key];
  f.wall.assign(stages_.size(), kNaN);
  return f;
}

bool StageProfile::add(std::int64_t key, const std::string& stage, double wall) {
  const auto it = std::find(stages_.begin(), stages_.end(), stage);
  if (it == stages_.end() || !std::isfinite(wall)) return false;
  if (frames_.size() >= kMaxFrames && frames_.count(key) == 0) return false;
  frame(key).wall[static_cast<std::size_t>(it - stages_.begin())] = wall;
  return true;
}

void StageProfile::addFullFrameSearches(std::int64_t key, int cameras) {
  if (frames_.size() >= kMaxFrames && frames_.count(key) == 0) return;
  frame(key).full_frame += std::max(0, cameras);
}

StageSummary StageProfile::summary() const {
  StageSummary s;
  const std::size_t n = stages_.size();
  std::vector<const Frame*> complete;
  for (const auto& kv : frames_) {
    const Frame& f = kv.second;
    if (std::all_of(f.wall.begin(), f.wall.end(), [](double w) { return std::isfinite(w); }))
      complete.push_back(&f);
    else
      ++s.incomplete;
  }
  s.frames = static_cast<int>(complete.size());
  std::vector<double> totals;
  for (const Frame* f : complete) totals.push_back(f->wall[n - 1] - f->wall[0]);
  s.total_p50 = quantile(totals, 0.5);
  s.total_p99 = quantile(totals, 0.99);
  s.total_max = totals.empty() ? kNaN : *std::max_element(totals.begin(), totals.end());
  std::vector<bool> tail(complete.size(), false);
  for (std::size_t k = 0; k < complete.size(); ++k) {
    tail[k] = totals[k] >= s.total_p99;
    if (tail[k]) ++s.tail_frames;
    if (complete[k]->full_frame > 0) {
      ++s.full_frame_frames;
      if (tail[k]) ++s.tail_full_frame_frames;
    }
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    StageInterval iv;
    iv.from = stages_[i];
    iv.to = stages_[i + 1];
    std::vector<double> d;
    double tail_sum = 0.0;
    for (std::size_t k = 0; k < complete.size(); ++k) {
      d.push_back(complete[k]->wall[i + 1] - complete[k]->wall[i]);
      if (tail[k]) tail_sum += d.back();
    }
    iv.p50 = quantile(d, 0.5);
    iv.p99 = quantile(d, 0.99);
    iv.max = d.empty() ? kNaN : *std::max_element(d.begin(), d.end());
    iv.tail_mean = s.tail_frames > 0 ? tail_sum / s.tail_frames : kNaN;
    s.intervals.push_back(iv);
  }
  return s;
}

std::string StageSummary::table() const {
  std::ostringstream os;
  char line[200];
  std::snprintf(line, sizeof(line),
                "  pipeline stages, wall [ms], %d frames (%d incomplete); tail = the %d frames "
                "at or above the total's p99\n",
                frames, incomplete, tail_frames);
  os << line;
  std::snprintf(line, sizeof(line), "  %-46s %8s %8s %8s %9s\n", "stage", "p50", "p99", "max",
                "tail mean");
  os << line;
  auto ms = [](double v) {
    char b[32];
    if (!std::isfinite(v)) return std::string("n/a");
    std::snprintf(b, sizeof(b), "%.3f", 1e3 * v);
    return std::string(b);
  };
  for (const StageInterval& iv : intervals) {
    const std::string name = iv.from + " -> " + iv.to;
    std::snprintf(line, sizeof(line), "  %-46s %8s %8s %8s %9s\n", name.c_str(),
                  ms(iv.p50).c_str(), ms(iv.p99).c_str(), ms(iv.max).c_str(),
                  ms(iv.tail_mean).c_str());
    os << line;
  }
  std::snprintf(line, sizeof(line), "  %-46s %8s %8s %8s\n", "total", ms(total_p50).c_str(),
                ms(total_p99).c_str(), ms(total_max).c_str());
  os << line;
  std::snprintf(line, sizeof(line),
                "  frames with a full-frame search: %d of %d (%d of the %d tail frames)\n",
                full_frame_frames, frames, tail_full_frame_frames, tail_frames);
  os << line;
  return os.str();
}

std::string StageSummary::json() const {
  std::ostringstream os;
  os << "{\"frames\": " << frames << ", \"incomplete\": " << incomplete
     << ", \"tail_frames\": " << tail_frames << ", \"full_frame_frames\": " << full_frame_frames
     << ", \"tail_full_frame_frames\": " << tail_full_frame_frames
     << ", \"total_p50_s\": " << io::jsonNumber(total_p50) << ", \"total_p99_s\": " << io::jsonNumber(total_p99)
     << ", \"total_max_s\": " << io::jsonNumber(total_max) << ", \"intervals\": [";
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const StageInterval& iv = intervals[i];
    os << (i ? ", " : "") << "{\"from\": \"" << iv.from << "\", \"to\": \"" << iv.to
       << "\", \"p50_s\": " << io::jsonNumber(iv.p50) << ", \"p99_s\": " << io::jsonNumber(iv.p99)
       << ", \"max_s\": " << io::jsonNumber(iv.max) << ", \"tail_mean_s\": " << io::jsonNumber(iv.tail_mean) << "}";
  }
  os << "]}";
  return os.str();
}

}  // namespace eval
}  // namespace topspin
