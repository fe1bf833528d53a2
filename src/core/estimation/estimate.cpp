#include "topspin/estimation/estimate.h"

#include <cmath>

namespace topspin {
namespace estimation {

Observations Observations::head(size_t n) const {
  Observations o;
  n = std::min(n, t.size());
  o.t.assign(t.begin(), t.begin() + n);
  o.p.assign(p.begin(), p.begin() + n);
  return o;
}

std::string Observations::validate() const {
  if (t.size() != p.size()) return "times and positions differ in number";
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !p[i].allFinite())
      return "sample " + std::to_string(i) + " is not finite";
    if (i > 0 && !(t[i] > t[i - 1]))
      return "time does not increase at sample " + std::to_string(i);
  }
  return "";
}

}  // namespace estimation
}  // namespace topspin
