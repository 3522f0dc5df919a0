#pragma once
// Reading the numeric CSV tables a run writes, for end-to-end tests.
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace tangle::test {

/// One map (column -> value) per data row.
using Table = std::vector<std::map<std::string, double>>;

inline Table read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string n; std::getline(header, n, ',');) names.push_back(n);
  Table rows;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::map<std::string, double> row;
    std::size_t k = 0;
    for (std::string c; std::getline(cells, c, ',') && k < names.size(); ++k) row[names[k]] = std::stod(c);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace tangle::test
