// Shared set-up of the vision tests: the default rig from config/ and its renderer.
#pragma once

#include <memory>
#include <string>

#include "topspin/sim/render.h"
#include "topspin/vision/camera.h"

namespace topspin {
namespace test {

inline vision::Rig defaultRig() {
  return vision::loadRig(std::string(TOPSPIN_SOURCE_DIR) + "/config/cameras.yaml");
}

/// The default rig's renderer, built once per test binary (the static scene is ray-cast once).
inline const sim::SceneRenderer& defaultRenderer() {
  static const sim::SceneRenderer r(defaultRig().cameras);
  return r;
}

/// True when the ball at p is inside every camera's image with `margin` pixels to spare.
inline bool visibleInAll(const std::vector<vision::Camera>& cams, const Eigen::Vector3d& p,
                         double margin) {
  for (const auto& c : cams) {
    Eigen::Vector2d px;
    if (!c.project(p, &px) || !c.inImage(px, margin)) return false;
  }
  return true;
}

}  // namespace test
}  // namespace topspin
