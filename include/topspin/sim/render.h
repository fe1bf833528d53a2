/// @file Rendered camera images of the simulated scene (001 section II's position vision):
/// calibrated pinhole cameras with distortion, a table with lines and net, floor, walls,
/// clutter, uneven light from lamps, the ball as a shaded sphere of its true projected size
/// (ray-cast through the distortion), exposure blur along its motion and sensor noise.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "topspin/physics/propagator.h"
#include "topspin/physics/table.h"
#include "topspin/vision/camera.h"

namespace topspin {
namespace sim {

struct RenderConfig {
  double exposure_s = 0.0015;   ///< exposure time [s]; the frame stamp is its middle
  int exposure_samples = 8;     ///< time samples across the exposure (motion blur) [-]
  int supersample = 3;          ///< sub-pixel samples per axis on the ball (anti-aliasing) [-]
  double noise_sigma = 2.0;     ///< Gaussian sensor noise per channel [DN of 255]
  double ball_radius = 0.020;   ///< [m]
  Eigen::Vector3d ball_rgb{0.95, 0.42, 0.06};  ///< ball albedo (orange ball) [0..1]
  double ambient = 0.40;        ///< ambient irradiance [relative]
  double lamp_power = 4.5;      ///< power of each ceiling lamp [relative * m^2]
  std::uint64_t clutter_seed = 7;  ///< layout of floor clutter and wall posters
  int clutter_items = 24;       ///< clutter patches on the floor and walls [-]
  bool spare_ball_on_floor = true;  ///< a still ball lying on the floor (background model test)
};

/// "" when fine, else a sentence naming the bad field.
std::string validate(const RenderConfig& c);

/// Renders BGR8 images for every camera of a rig. The static scene is ray-cast once per camera
/// at construction; a frame then costs a copy, the ball's bounding box and the noise.
class SceneRenderer {
 public:
  SceneRenderer(std::vector<vision::Camera> cameras, physics::TableGeometry table = {},
                RenderConfig config = {});
  const std::vector<vision::Camera>& cameras() const { return cameras_; }
  const RenderConfig& config() const { return config_; }

  /// One image per camera. `balls[b]` holds ball b's centre in `table` at the
  /// `exposure_samples` instants spread uniformly over the exposure [m] (any count >= 1).
  std::vector<cv::Mat> render(const std::vector<std::vector<Eigen::Vector3d>>& balls,
                              std::mt19937_64& rng) const;
  /// Image of camera `index` only.
  cv::Mat renderCamera(std::size_t index, const std::vector<std::vector<Eigen::Vector3d>>& balls,
                       std::mt19937_64& rng) const;
  /// The noise-free empty scene seen by camera `index` (BGR8).
  cv::Mat emptyScene(std::size_t index) const;

 private:
  struct View {
    cv::Mat xy;        ///< CV_64FC2 undistorted normalised coordinates of each pixel centre
    cv::Mat radiance;  ///< CV_32FC3 BGR of the static scene with the net blended in [DN]
    cv::Mat depth;     ///< CV_32F camera z-depth of the first opaque surface [m]
    cv::Mat net_alpha; ///< CV_32F opacity of the net in front (0 where none) [-]
    cv::Mat net_depth; ///< CV_32F camera z-depth of the net [m]
  };
  void buildView(std::size_t index);
  Eigen::Vector3d shadeBall(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) const;
  /// Irradiance at a surface point with the given normal [relative].
  double irradiance(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) const;
  Eigen::Vector3d staticRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                            double* t_hit) const;

  std::vector<vision::Camera> cameras_;
  physics::TableGeometry table_;
  RenderConfig config_;
  std::vector<View> views_;
  std::vector<Eigen::Vector3d> lamps_;
  struct Patch {
    int surface;  ///< 0 floor, 1..4 walls
    Eigen::Vector2d lo, hi;
    Eigen::Vector3d rgb;
  };
  std::vector<Patch> patches_;
  Eigen::Vector3d spare_ball_ = Eigen::Vector3d(2.6, 1.9, -0.74);
};

/// A rendered frame of a flight with its truth.
struct RenderedFrame {
  double stamp = 0.0;           ///< middle of the exposure [s]
  std::vector<cv::Mat> images;  ///< one per camera, BGR8
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();  ///< ball centre at `stamp` in `table` [m]
};

/// Renders the flight from `s0` (events applied) at `rate_hz` from s0.t to `t_end` [s].
std::vector<RenderedFrame> renderFlight(const SceneRenderer& renderer,
                                        const physics::Propagator& propagator,
                                        const physics::BallState& s0, double t_end,
                                        double rate_hz, std::mt19937_64& rng);

/// Centre positions across the exposure centred at `t_mid` (for SceneRenderer::render).
std::vector<Eigen::Vector3d> exposurePath(const physics::Propagator& propagator,
                                          const physics::BallState& s0, double t_mid,
                                          const RenderConfig& config);

}  // namespace sim
}  // namespace topspin
