#include "src/io/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/atomic_file.hpp"

namespace tangle {
namespace {
std::string quoted(const std::string& cell) {
  if (cell.find_first_of(",\"\n") == std::string::npos) return cell;
  std::string out = "\"";
  for (char c : cell) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
/// Splits one CSV line into cells, undoing the quoting of quoted().
std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> cells(1);
  bool in_quotes = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (in_quotes) {
      if (c != '"') cells.back() += c;
      else if (k + 1 < line.size() && line[k + 1] == '"') cells.back() += line[++k];
      else in_quotes = false;
    } else if (c == '"') {
      in_quotes = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else if (c != '\r') {
      cells.back() += c;
    }
  }
  return cells;
}
}  // namespace

int CsvRows::column(const std::string& name) const {
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return static_cast<int>(c);
  return -1;
}

double CsvRows::number(std::size_t row, const std::string& name) const {
  const int c = column(name);
  if (c < 0 || row >= rows.size() || static_cast<std::size_t>(c) >= rows[row].size()) return std::nan("");
  const std::string& cell = rows[row][c];
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  return cell.empty() || *end != '\0' ? std::nan("") : v;
}

CsvRows read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line) || in.eof()) throw InvariantError("cannot read the CSV file " + path);
  CsvRows t;
  t.columns = split_line(line);
  // A line ended by the end of the file instead of a newline is partial: a stopped run.
  while (std::getline(in, line) && !in.eof())
    if (!line.empty()) t.rows.push_back(split_line(line));
  return t;
}

std::string format_number(double value) { return round_trip_text(value); }

namespace {

/// A streamed table that cannot grow (a full disk, a removed folder): the rows written so far stay.
[[noreturn]] void throw_append_failure(const std::string& path) {
  throw InvariantError("cannot append to " + path + ": " + (errno != 0 ? std::strerror(errno) : "unknown reason") +
                       " (the rows written so far are kept)");
}

}  // namespace

CsvTable::CsvTable(std::string path, std::vector<std::string> columns, CsvWrite mode)
    : path_(std::move(path)), columns_(std::move(columns)), mode_(mode) {
  TANGLE_CHECK(!columns_.empty(), "a CSV table needs columns");
  if (mode_ == CsvWrite::Streamed) {
    write_file_atomically(path_, header());
    errno = 0;
    stream_.reset(std::fopen(path_.c_str(), "ab"));
    if (!stream_) throw_append_failure(path_);
  }
}

CsvTable CsvTable::continued(std::string path, std::vector<std::string> columns, std::size_t rows) {
  const CsvRows old = read_csv(path);
  CsvTable table(std::move(path), std::move(columns), CsvWrite::Atomic);
  TANGLE_CHECK(old.columns == table.columns_, "the columns of " + table.path_ + " differ from the run's");
  TANGLE_CHECK(old.rows.size() >= rows, table.path_ + " holds fewer rows than the state it continues");
  for (std::size_t r = 0; r < rows; ++r) table.add_text_row(old.rows[r]);
  table.flush();
  table.mode_ = CsvWrite::Streamed;
  table.rows_.clear();
  errno = 0;
  table.stream_.reset(std::fopen(table.path_.c_str(), "ab"));
  if (!table.stream_) throw_append_failure(table.path_);
  return table;
}

std::string CsvTable::header() const {
  std::string text;
  for (std::size_t c = 0; c < columns_.size(); ++c) text += (c ? "," : "") + quoted(columns_[c]);
  return text + '\n';
}

void CsvTable::append(std::string row) {
  ++count_;
  if (mode_ == CsvWrite::Atomic) {
    rows_.push_back(std::move(row));
    return;
  }
  row += '\n';
  errno = 0;
  if (std::fwrite(row.data(), 1, row.size(), stream_.get()) != row.size() || std::fflush(stream_.get()) != 0)
    throw_append_failure(path_);
}

void CsvTable::add_row(const std::vector<double>& values) {
  TANGLE_CHECK(values.size() == columns_.size(), "CSV row width differs from the header of " + path_);
  std::string row;
  for (std::size_t c = 0; c < values.size(); ++c) {
    if (!std::isfinite(values[c]))
      throw InvariantError("non-finite value in column '" + columns_[c] + "' of " + path_ + " (row " +
                           std::to_string(count_ + 1) + ")");
    if (c) row += ',';
    row += format_number(values[c]);
  }
  append(std::move(row));
}

void CsvTable::add_text_row(const std::vector<std::string>& cells) {
  TANGLE_CHECK(cells.size() == columns_.size(), "CSV row width differs from the header of " + path_);
  std::string row;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (c) row += ',';
    row += quoted(cells[c]);
  }
  append(std::move(row));
}

void CsvTable::flush() const {
  if (mode_ == CsvWrite::Streamed) {
    std::fflush(stream_.get());
    return;
  }
  std::string text = header();
  for (const std::string& row : rows_) text += row + '\n';
  write_file_atomically(path_, text);
}

}  // namespace tangle
