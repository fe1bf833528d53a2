/// @file The brand steps of one long-lens image (001 section III), in one place for the
/// SpinEstimation nodelet and the brand scene / bench (sim/brand_scene.h), so the bench
/// measures what the node runs: locate the ball near where the position vision system puts it
/// (the search radius below), recognise the brand (001 eq 1-6), the ball centre and the brand
/// on the sphere in the camera frame (eq 7-12), the brand direction in the ball frame (eq 16).
/// Stateful per camera (the recognizer's background, 001 eq 6): one BrandPipeline per camera.
#pragma once

#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "topspin/vision/brand_recognition.h"
#include "topspin/vision/brand_spin.h"
#include "topspin/vision/long_lens.h"

namespace topspin {
namespace vision {

struct BrandPipelineConfig {
  double ball_radius = 0.02;         ///< ball radius r [m]
  double search_scale = 2.5;         ///< ball search radius: this many apparent radii ... [-]
  double search_margin_px = 10.0;    ///< ... plus this (prediction and tracking error) [px]
  /// The pose-error model of a reading (vision::readingCovariance): the brand centre's pixel
  /// relative to the ball centre's is off by this per image axis [px] (calibrated on the
  /// simulated heads, docs/results/brand_covariance.md)
  double pixel_sigma = 0.27;
  BrandRecognitionConfig recognition;
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// What one image gave. `read`: a brand direction in `sample`; otherwise `note` says why not.
struct BrandPipelineResult {
  bool located = false;           ///< the ball was found in the image
  BallImage ball;                 ///< [px] (when located)
  BrandDetection detection;       ///< the recogniser's output (when located)
  bool read = false;              ///< a brand direction was read
  BrandSample sample;             ///< ball-frame direction and confidence (when read)
  std::string note;               ///< "brand read" or why not
};

class BrandPipeline {
 public:
  explicit BrandPipeline(const BrandPipelineConfig& config = {});
  /// One 8-bit grey image of camera K at pose T_table_cam (camera -> table), the ball at
  /// `p_table` [m] by the position system (its predicted pixel seeds the search; its distance
  /// to the camera is 001 eq 8's D). A ball not found resets the recogniser.
  BrandPipelineResult process(const cv::Mat& gray, const LongLensIntrinsics& K,
                              const Eigen::Isometry3d& T_table_cam, const Eigen::Vector3d& p_table);
  /// Forgets the background (new flight, lost ball).
  void reset();
  const BrandPipelineConfig& config() const { return config_; }

 private:
  BrandPipelineConfig config_;
  BrandRecognizer recognizer_;
};

}  // namespace vision
}  // namespace topspin
