#pragma once
// CSV tables. A table is either kept in memory and written atomically (temp file + rename) on
// each flush, or streamed: its header written at once and each row appended and flushed as it
// comes, for long series (a run killed at any moment keeps every row but possibly a partial
// last line, which read_csv drops). Non-finite numbers are refused: no NaN reaches an output.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace tangle {

enum class CsvWrite { Atomic, Streamed };

class CsvTable {
 public:
  CsvTable(std::string path, std::vector<std::string> columns, CsvWrite mode = CsvWrite::Atomic);
  /// A streamed table that continues the file at path (a resumed run): its first `rows` data
  /// rows are kept, later ones dropped. InvariantError when the file has another header or
  /// fewer rows.
  static CsvTable continued(std::string path, std::vector<std::string> columns, std::size_t rows);

  /// Appends one row of numbers; throws InvariantError naming the column of a non-finite value.
  void add_row(const std::vector<double>& values);
  /// Appends one row of already formatted cells (strings are quoted when needed).
  void add_text_row(const std::vector<std::string>& cells);
  /// Atomic: writes the whole table to its path. Streamed: flushes the rows appended so far.
  void flush() const;

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return count_; }

 private:
  std::string header() const;
  void append(std::string row);
  std::string path_;
  std::vector<std::string> columns_;
  CsvWrite mode_;
  std::vector<std::string> rows_;  // atomic tables only
  std::size_t count_ = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> stream_{nullptr, &std::fclose};  // streamed tables only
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

/// Reads a CSV file written by CsvTable (quoted cells understood; a last line without its
/// newline, cut by a stopped run, is dropped). Throws InvariantError when the file cannot be
/// read or has no header.
CsvRows read_csv(const std::string& path);

/// Formats a finite double with round-trip precision.
std::string format_number(double value);

}  // namespace tangle
