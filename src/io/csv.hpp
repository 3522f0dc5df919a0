#pragma once
// A CSV table kept in memory and written atomically (temp file + rename) on each flush, so
// a run that stops keeps every row recorded so far. Non-finite numbers are refused: no
// NaN reaches an output. Reading such a file back (studies, tests): read_csv.
#include <string>
#include <vector>

namespace tangle {

class CsvTable {
 public:
  CsvTable(std::string path, std::vector<std::string> columns);

  /// Appends one row of numbers; throws InvariantError naming the column of a non-finite value.
  void add_row(const std::vector<double>& values);
  /// Appends one row of already formatted cells (strings are quoted when needed).
  void add_text_row(const std::vector<std::string>& cells);
  /// Writes the whole table to its path atomically.
  void flush() const;

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return rows_.size(); }

 private:
  std::string path_;
  std::vector<std::string> columns_;
  std::vector<std::string> rows_;
};

/// A CSV file read back: its header and its rows of cells, as text.
struct CsvRows {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  /// Index of a column, or -1 when the file has no such column.
  int column(const std::string& name) const;
  /// The cell as a number; NaN when the column is absent, the cell empty or not a number.
  double number(std::size_t row, const std::string& name) const;
};

/// Reads a CSV file written by CsvTable (quoted cells understood). Throws InvariantError
/// when the file cannot be read or has no header.
CsvRows read_csv(const std::string& path);

/// Formats a finite double with round-trip precision.
std::string format_number(double value);

}  // namespace tangle
