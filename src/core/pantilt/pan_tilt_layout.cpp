#include "topspin/pantilt/pan_tilt_layout.h"

#include <cmath>
#include <set>
#include <sstream>

namespace topspin {
namespace pantilt {

Eigen::Isometry3d PanTiltBase::pose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = position;
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

std::vector<PanTiltBase> defaultPanTiltLayout() {
  // Yaw: atan2(-y, -x) rounded to 1 mrad (the YAML carries the same numbers).
  return {{"pantilt_left", Eigen::Vector3d(-1.3, -2.2, 1.0), 1.037},
          {"pantilt_right", Eigen::Vector3d(1.3, 2.2, 1.0), -2.105}};
}

std::string validateLayout(const std::vector<PanTiltBase>& heads,
                           const physics::TableGeometry& table) {
  if (heads.empty()) return "no pan-tilt head";
  std::set<std::string> seen;
  for (const PanTiltBase& h : heads) {
    if (h.name.empty()) return "a pan-tilt head has an empty name";
    if (!seen.insert(h.name).second) return "pan-tilt head name '" + h.name + "' appears twice";
    if (!h.position.allFinite() || !std::isfinite(h.yaw))
      return "pan-tilt head " + h.name + ": base position and yaw must be finite [m, rad]";
    const Eigen::Vector3d& p = h.position;
    if (std::abs(p.x()) <= table.halfLength() && std::abs(p.y()) <= table.halfWidth() &&
        p.z() >= table.floor_z && p.z() <= table.surface_z + kHeadClearanceAboveTable) {
      std::ostringstream os;
      os << "pan-tilt head " << h.name << ": base (" << p.x() << ", " << p.y() << ", " << p.z()
         << ") m is inside the table volume (|x| <= " << table.halfLength() << ", |y| <= "
         << table.halfWidth() << ", z up to " << table.surface_z + kHeadClearanceAboveTable
         << " m)";
      return os.str();
    }
  }
  return "";
}

}  // namespace pantilt
}  // namespace topspin
