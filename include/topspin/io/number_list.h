/// @file A comma-separated list of numbers ("0.0,0.5"), as parameters and flags carry them
/// (the pan-tilt heads' trigger offsets and jitter).
#pragma once

#include <string>
#include <vector>

namespace topspin {
namespace io {

/// Parses `text` into `out` (cleared first). An empty text is an empty list. Returns "" or the
/// first item that is not a finite number, quoted ("'abc' is not a number"); `out` is left
/// empty then.
std::string parseNumberList(const std::string& text, std::vector<double>* out);

}  // namespace io
}  // namespace topspin
