#include "topspin/ros/pan_tilt_head_config.h"

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

namespace topspin {
namespace bridge {

void declareLimits(pantilt::PanTiltLimits* l, ParamSet* s) {
  s->add("pan_min", &l->pan_min, -M_PI, M_PI, "rad");
  s->add("pan_max", &l->pan_max, -M_PI, M_PI, "rad");
  s->add("tilt_min", &l->tilt_min, -M_PI / 2, M_PI / 2, "rad");
  s->add("tilt_max", &l->tilt_max, -M_PI / 2, M_PI / 2, "rad");
  s->add("velocity_max", &l->velocity_max, 0.01, 100.0, "rad/s");
  s->add("acceleration_max", &l->acceleration_max, 0.1, 1e4, "rad/s^2");
  s->add("latency", &l->latency, 0.0, 0.5, "s");
}

void declareBase(pantilt::PanTiltBase* b, ParamSet* s) {
  // Wide ranges: the layout check (pantilt::validateLayout) says what is wrong with a pose.
  s->add("base_x", &b->position.x(), -50.0, 50.0, "m");
  s->add("base_y", &b->position.y(), -50.0, 50.0, "m");
  s->add("base_z", &b->position.z(), -50.0, 50.0, "m");
  s->add("base_yaw", &b->yaw, -2 * M_PI, 2 * M_PI, "rad");
}

std::string defaultHeadNames() {
  std::string out;
  for (const pantilt::PanTiltBase& b : pantilt::defaultPanTiltLayout())
    out += (out.empty() ? "" : ",") + b.name;
  return out;
}

std::vector<std::string> splitHeadNames(const std::string& heads) {
  std::vector<std::string> names;
  std::stringstream ss(heads);
  std::string name;
  while (std::getline(ss, name, ','))
    if (!name.empty()) names.push_back(name);
  return names;
}

namespace {

/// The reading itself, over a source: read(set, sub) fills `set` from the namespace `sub`
/// ("" = the top) and returns "" or the reason; `where` names the source in errors.
std::string readHeads(const std::function<std::string(ParamSet&, const std::string&)>& read,
                      const std::string& where, std::vector<PanTiltHeadConfig>* out) {
  out->clear();
  std::string heads = defaultHeadNames();
  pantilt::PanTiltLimits common;
  ParamSet top;
  top.add("heads", &heads);
  declareLimits(&common, &top);
  std::string error = read(top, "");
  if (!error.empty()) return error + " (in " + where + ")";
  if (std::string e = common.validate(); !e.empty()) return "parameter " + where + ": " + e;
  const std::vector<pantilt::PanTiltBase> defaults = pantilt::defaultPanTiltLayout();
  std::vector<pantilt::PanTiltBase> bases;
  for (const std::string& name : splitHeadNames(heads)) {
    PanTiltHeadConfig c;
    c.base.name = name;
    c.base.position.setConstant(std::numeric_limits<double>::quiet_NaN());
    c.base.yaw = std::numeric_limits<double>::quiet_NaN();
    for (const pantilt::PanTiltBase& d : defaults)
      if (d.name == name) c.base = d;
    c.limits = common;
    ParamSet own;
    declareBase(&c.base, &own);
    declareLimits(&c.limits, &own);
    error = read(own, name);
    if (!error.empty()) return "pan-tilt head " + name + ": " + error + " (in " + where + "/" + name + ")";
    if (!c.base.position.allFinite() || !std::isfinite(c.base.yaw))
      return "pan-tilt head " + name + ": no base pose (set " + where + "/" + name +
             "/base_x, base_y, base_z [m] and base_yaw [rad])";
    if (std::string e = c.limits.validate(); !e.empty()) return "pan-tilt head " + name + ": " + e;
    bases.push_back(c.base);
    out->push_back(c);
  }
  error = pantilt::validateLayout(bases);
  if (!error.empty()) return error + " (parameter " + where + "/heads)";
  return "";
}

}  // namespace

std::string readHeadConfigs(const ros::NodeHandle& ns, std::vector<PanTiltHeadConfig>* out) {
  return readHeads(
      [&](ParamSet& set, const std::string& sub) {
        return set.read(sub.empty() ? ns : ros::NodeHandle(ns, sub));
      },
      ns.getNamespace(), out);
}

std::string readHeadConfigs(const YAML::Node& node, std::vector<PanTiltHeadConfig>* out) {
  if (!node.IsMap()) return "the heads' description is not a map of name: value";
  return readHeads(
      [&](ParamSet& set, const std::string& sub) -> std::string {
        const YAML::Node from = sub.empty() ? node : node[sub];
        if (!from) return "";
        if (!from.IsMap()) return "parameter " + sub + ": not a map";
        // Only this set's keys: the description shares its file with other keys.
        YAML::Node mine(YAML::NodeType::Map);
        for (const std::string& n : set.names())
          if (from[n]) mine[n] = from[n];
        return set.readYaml(mine);
      },
      "pantilt", out);
}

const PanTiltHeadConfig* findHead(const std::vector<PanTiltHeadConfig>& heads, const std::string& head) {
  for (const PanTiltHeadConfig& h : heads)
    if (h.base.name == head) return &h;
  return nullptr;
}

}  // namespace bridge
}  // namespace topspin
