#include "frame_offset.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "cli.h"

namespace topspin {
namespace cli {

FrameTransform parseFrame(const std::string& s) {
  FrameTransform f;
  if (s.empty()) return f;
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x))
      throw UsageError("--frame-offset needs numbers DX,DY,DZ[,YAW_DEG], got '" + s + "'");
    v.push_back(x);
  }
  if (v.size() != 3 && v.size() != 4)
    throw UsageError("--frame-offset needs 3 or 4 numbers DX,DY,DZ[,YAW_DEG], got '" + s + "'");
  f.d = Eigen::Vector3d(v[0], v[1], v[2]);
  if (v.size() == 4) {
    const double yaw = v[3] * 3.14159265358979323846 / 180.0;
    f.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  return f;
}

}  // namespace cli
}  // namespace topspin
