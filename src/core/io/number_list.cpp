#include "topspin/io/number_list.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace topspin {
namespace io {

std::string parseNumberList(const std::string& text, std::vector<double>* out) {
  out->clear();
  if (text.empty()) return "";
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v)) {
      out->clear();
      return "'" + item + "' is not a number";
    }
    out->push_back(v);
  }
  if (text.back() == ',') {
    out->clear();
    return "'' is not a number";
  }
  return "";
}

}  // namespace io
}  // namespace topspin
