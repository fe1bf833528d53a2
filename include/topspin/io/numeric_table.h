/// @file A small CSV reader for numeric tables with named columns (e.g. initial states), with
/// errors naming the file and line.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace topspin {
namespace io {

struct NumericTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< in the order of `columns`
  std::vector<int> lines;                 ///< source line of each row
  /// Index of a column, or -1.
  int column(const std::string& name) const;
};

/// Reads a CSV whose header must contain every name in `required` (other columns ignored but
/// kept); `#` lines are comments; every value of a required column must be a finite number.
/// Throws CsvError ("FILE:LINE: reason").
NumericTable readNumericTable(const std::string& path, const std::vector<std::string>& required);

}  // namespace io
}  // namespace topspin
