#pragma once
/// \file
/// The fields of one line of the comma-separated files rubble writes and reads (no quoting:
/// rubble's own CSV files never quote a field).
#include <sstream>
#include <string>
#include <vector>

namespace rubble {

/// The comma-separated fields of `line`, in order; an empty line has none.
inline std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
  return f;
}

} // namespace rubble
