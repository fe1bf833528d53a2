/// @file One number of a JSON report: printf-formatted, `null` when not finite (JSON has no NaN
/// or infinity). Shared by the tune, playback, prediction, filter-bounce and stage reports.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace topspin {
namespace io {

/// `v` formatted with `fmt` (one double conversion, default "%.6g"), or "null" when not finite.
inline std::string jsonNumber(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof(b), fmt, v);
  return b;
}

}  // namespace io
}  // namespace topspin
