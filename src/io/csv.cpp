#include "src/io/csv.hpp"

#include <cmath>
#include <cstdio>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"

namespace tangle {
namespace {
std::string quoted(const std::string& cell) {
  if (cell.find_first_of(",\"\n") == std::string::npos) return cell;
  std::string out = "\"";
  for (char c : cell) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

std::string format_number(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", value);
  return buf;
}

CsvTable::CsvTable(std::string path, std::vector<std::string> columns)
    : path_(std::move(path)), columns_(std::move(columns)) {
  TANGLE_CHECK(!columns_.empty(), "a CSV table needs columns");
}

void CsvTable::add_row(const std::vector<double>& values) {
  TANGLE_CHECK(values.size() == columns_.size(), "CSV row width differs from the header of " + path_);
  std::string row;
  for (std::size_t c = 0; c < values.size(); ++c) {
    if (!std::isfinite(values[c]))
      throw InvariantError("non-finite value in column '" + columns_[c] + "' of " + path_ + " (row " +
                           std::to_string(rows_.size() + 1) + ")");
    if (c) row += ',';
    row += format_number(values[c]);
  }
  rows_.push_back(std::move(row));
}

void CsvTable::add_text_row(const std::vector<std::string>& cells) {
  TANGLE_CHECK(cells.size() == columns_.size(), "CSV row width differs from the header of " + path_);
  std::string row;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (c) row += ',';
    row += quoted(cells[c]);
  }
  rows_.push_back(std::move(row));
}

void CsvTable::flush() const {
  std::string text;
  for (std::size_t c = 0; c < columns_.size(); ++c) text += (c ? "," : "") + quoted(columns_[c]);
  text += '\n';
  for (const std::string& row : rows_) text += row + '\n';
  write_file_atomically(path_, text);
}

}  // namespace tangle
