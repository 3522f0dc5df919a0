#pragma once
// The numeric CSV tables a run writes, as maps, for end-to-end tests.
#include <map>
#include <string>
#include <vector>

#include "src/io/csv.hpp"

namespace tangle::test {

/// One map (column -> value) per data row; a non-numeric cell reads as NaN.
using Table = std::vector<std::map<std::string, double>>;

inline Table read_csv(const std::string& path) {
  const CsvRows csv = tangle::read_csv(path);
  Table rows(csv.rows.size());
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    for (const std::string& name : csv.columns) rows[r][name] = csv.number(r, name);
  return rows;
}

}  // namespace tangle::test
