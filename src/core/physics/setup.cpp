#include "topspin/physics/setup.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "topspin/io/printable.h"

namespace topspin {
namespace physics {

std::vector<std::string> setupPresetNames() { return {"ittf", "no_net"}; }

Setup setupPreset(const std::string& name) {
  Setup s;  // the defaults are the ITTF table: 2.74 x 1.525 m, net 0.1525 m, overhang 0.1525 m
  s.name = name;
  if (name == "ittf") return s;
  if (name == "no_net") {
    s.net = false;  // launcher and spin-measurement rigs: the same table, no net
    return s;
  }
  std::string known;
  for (const auto& n : setupPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw SetupError("unknown setup preset '" + name + "' (known: " + known +
                   "; or give a YAML file)");
}

namespace {

/// One line: "FILE:LINE: FIELD: WHAT" (LINE 1-based, from the node's mark when it has one).
[[noreturn]] void fail(const std::string& source, const YAML::Node& at, const std::string& field,
                       const std::string& what) {
  const int line = at.IsDefined() && at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
  throw SetupError(source + ":" + std::to_string(line) + ": " + field + ": " + what);
}

void refuseUnknown(const std::string& source, const YAML::Node& map, const std::string& section,
                   const std::set<std::string>& known) {
  for (const auto& kv : map) {
    std::string k;
    try {
      k = kv.first.as<std::string>();
    } catch (const YAML::Exception&) {
      fail(source, kv.first, section, "has a key that is not a name");
    }
    if (!known.count(k)) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      // The key is the file's text: echoed printable (no control byte reaches a terminal).
      const std::string shown = io::printable(k);
      fail(source, kv.first, section.empty() ? shown : section + "." + shown,
           "is not a known key (known: " + list + ")");
    }
  }
}

/// Reads map[key] as a finite number into *out; `positive`: must be > 0, else >= 0 when
/// `non_negative`, else any finite value.
void number(const std::string& source, const YAML::Node& map, const std::string& section,
            const char* key, double* out, bool positive, bool non_negative) {
  const YAML::Node n = map[key];
  if (!n) return;
  const std::string field = section + "." + key;
  if (!n.IsScalar()) fail(source, n, field, "must be a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(source, n, field, "must be a number (got '" + io::printable(n.Scalar()) + "')");
  }
  const std::string got = io::printable(n.Scalar());  // the file's text, echoed printable
  if (!std::isfinite(v)) fail(source, n, field, "must be finite (got '" + got + "')");
  if (positive && !(v > 0.0)) fail(source, n, field, "must be > 0 [m] (got " + got + ")");
  if (non_negative && v < 0.0) fail(source, n, field, "must be >= 0 [m] (got " + got + ")");
  *out = v;
}

std::string num(double x) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, res.ptr);
}

}  // namespace

Setup setupFromYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SetupError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " +
                     io::printable(e.msg, 160));
  }
  if (!root || root.IsNull()) throw SetupError(source + ":1: empty setup file");
  if (!root.IsMap()) fail(source, root, "setup", "must be a mapping with table and net");
  refuseUnknown(source, root, "", {"table", "net"});
  Setup s;
  s.name = source;
  if (const YAML::Node t = root["table"]) {
    if (!t.IsMap()) fail(source, t, "table", "must be a mapping {length, width, surface_offset}");
    refuseUnknown(source, t, "table", {"length", "width", "surface_offset"});
    number(source, t, "table", "length", &s.length, true, false);
    number(source, t, "table", "width", &s.width, true, false);
    number(source, t, "table", "surface_offset", &s.surface_offset, false, false);
  }
  if (const YAML::Node n = root["net"]) {
    if (n.IsScalar() && n.Scalar() == "none") {
      s.net = false;
    } else if (n.IsMap()) {
      refuseUnknown(source, n, "net", {"height", "overhang"});
      number(source, n, "net", "height", &s.net_height, true, false);
      number(source, n, "net", "overhang", &s.net_overhang, false, true);
    } else {
      fail(source, n, "net", "must be a mapping {height, overhang} or 'none'");
    }
  }
  const std::string err = validate(s);
  if (!err.empty()) throw SetupError(source + ":1: " + err);
  return s;
}

Setup loadSetup(const std::string& name_or_path) {
  for (const auto& n : setupPresetNames())
    if (n == name_or_path) return setupPreset(n);
  std::ifstream in(name_or_path);
  if (!in) {
    std::string known;
    for (const auto& n : setupPresetNames()) known += (known.empty() ? "" : ", ") + n;
    throw SetupError("setup '" + name_or_path + "' is neither a preset (" + known +
                     ") nor a readable YAML file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return setupFromYaml(ss.str(), name_or_path);
}

std::string setupToYaml(const Setup& s) {
  std::ostringstream os;
  os << "table: {length: " << num(s.length) << ", width: " << num(s.width)
     << ", surface_offset: " << num(s.surface_offset) << "}\n";
  if (s.net)
    os << "net: {height: " << num(s.net_height) << ", overhang: " << num(s.net_overhang) << "}\n";
  else
    os << "net: none\n";
  return os.str();
}

std::string validate(const Setup& s) {
  for (auto kv : {std::make_pair("table.length", s.length), std::make_pair("table.width", s.width),
                  std::make_pair("net.height", s.net_height)})
    if (!std::isfinite(kv.second) || kv.second <= 0)
      return std::string(kv.first) + ": must be a finite number > 0 [m]";
  if (!std::isfinite(s.net_overhang) || s.net_overhang < 0)
    return "net.overhang: must be a finite number >= 0 [m]";
  if (!std::isfinite(s.surface_offset)) return "table.surface_offset: must be finite [m]";
  return "";
}

TableGeometry applySetup(const Setup& s, const TableGeometry& base) {
  TableGeometry t = base;
  t.length = s.length;
  t.width = s.width;
  t.surface_z = base.surface_z + s.surface_offset;
  t.net = s.net;
  t.net_height = s.net_height;
  t.net_overhang = s.net_overhang;
  return t;
}

}  // namespace physics
}  // namespace topspin
