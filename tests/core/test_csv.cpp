// CSV tables written atomically and read back.
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "tests/file_text.hpp"

namespace tangle {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tangle_test_" + name)).string();
}

TEST(Csv, WrittenTableReadsBackWithQuotedCellsAndNumbers) {
  const std::string path = temp_path("roundtrip.csv");
  CsvTable t(path, {"name", "value"});
  t.add_text_row({"plain", "1.5"});
  t.add_text_row({"with, comma and \"quotes\"", ""});
  t.add_row({3, -2.25e-7});
  t.flush();
  const CsvRows back = read_csv(path);
  ASSERT_EQ(back.columns, (std::vector<std::string>{"name", "value"}));
  ASSERT_EQ(back.rows.size(), 3u);
  EXPECT_EQ(back.rows[1][0], "with, comma and \"quotes\"");
  EXPECT_EQ(back.number(0, "value"), 1.5);
  EXPECT_TRUE(std::isnan(back.number(1, "value")));  // empty cell
  EXPECT_TRUE(std::isnan(back.number(0, "name")));   // not a number
  EXPECT_TRUE(std::isnan(back.number(0, "missing")));
  EXPECT_EQ(back.number(2, "value"), -2.25e-7);
  EXPECT_EQ(back.column("value"), 1);
  EXPECT_EQ(back.column("missing"), -1);
}

TEST(Csv, NonFiniteValuesAreRefusedAndMissingFilesReported) {
  CsvTable t(temp_path("nan.csv"), {"x"});
  EXPECT_THROW(t.add_row({std::nan("")}), InvariantError);
  EXPECT_THROW(read_csv(temp_path("no_such_file.csv")), InvariantError);
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

// A number written to a table reads back as exactly the same double, in its shortest form.
TEST(Csv, NumbersReadBackExactlyInTheirShortestForm) {
  for (double v : {0.1, 12.27e-3, 1.0 / 3.0, 2.782696999e-07, 6.02214076e23, -5e-324, 1e308, 0.0})
    EXPECT_EQ(std::strtod(format_number(v).c_str(), nullptr), v) << format_number(v);
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(12.27e-3), "0.01227");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(format_number(60), "60");
  EXPECT_EQ(format_number(-0.0), "-0");
  EXPECT_EQ(format_number(1e20), "1e+20");
}

// The digits are the fewest with which printf's form reads back, over random magnitudes and
// next to powers of two (where the gaps between doubles differ on either side).
TEST(Csv, RoundTripDigitsAreTheFewestThatReadBack) {
  auto fewest = [](double v) {
    int digits = 1;
    while (digits < 17 && std::strtod(format("%.*e", digits - 1, v).c_str(), nullptr) != v) ++digits;
    return digits;
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mantissa(1, 10);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::vector<double> values;
  for (int k = 0; k < 20000; ++k) values.push_back(mantissa(rng) * std::pow(10.0, exponent(rng)));
  for (int e = -1070; e < 1020; e += 7)
    for (double p : {std::ldexp(1.0, e), std::nextafter(std::ldexp(1.0, e), 0.0), std::nextafter(std::ldexp(1.0, e), 1e308)})
      values.push_back(p);
  for (double v : values) ASSERT_EQ(round_trip_digits(v), fewest(v)) << format("%.17g", v);
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

std::string temp_csv(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tangle_csv_" + name + ".csv")).string();
}

// Each streamed row is on disk as soon as it is added; a last line cut by a stopped run is
// dropped on reading, and a continued table keeps exactly the rows it is told to.
TEST(Csv, StreamedRowsAreOnDiskAndACutLastLineIsDropped) {
  const std::string path = temp_csv("streamed");
  {
    CsvTable t(path, {"a", "b"}, CsvWrite::Streamed);
    t.add_row({1, 2});
    t.add_row({3, 4});
    const CsvRows now = read_csv(path);  // before the table is closed or flushed
    ASSERT_EQ(now.rows.size(), 2u);
    EXPECT_EQ(now.number(1, "b"), 4.0);
  }
  {
    std::FILE* f = std::fopen(path.c_str(), "ab");
    std::fputs("5,6", f);  // a row cut before its newline
    std::fclose(f);
  }
  EXPECT_EQ(read_csv(path).rows.size(), 2u);
  {
    CsvTable t = CsvTable::continued(path, {"a", "b"}, 1);
    EXPECT_EQ(t.rows(), 1u);
    t.add_row({7, 8});
  }
  const CsvRows back = read_csv(path);
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.number(0, "a"), 1.0);
  EXPECT_EQ(back.number(1, "a"), 7.0);
  EXPECT_THROW(CsvTable::continued(path, {"a", "c"}, 1), InvariantError);
  EXPECT_THROW(CsvTable::continued(path, {"a", "b"}, 3), InvariantError);
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

// An atomic table is written to a temporary file and renamed over its path: a reader that opened
// the old table before a rewrite reads it whole, never a truncated or mixed file, and the new
// table is complete at its path with no temporary file left.
TEST(Csv, AtomicRewriteNeverShowsAPartialTableToAReader) {
  const std::string path = temp_csv("atomic");
  CsvTable t(path, {"a"});
  for (int k = 0; k < 1000; ++k) t.add_row({double(k)});
  t.flush();
  const std::string old_text = test::read_text(path);
  std::ifstream reader(path);  // opened before the rewrite
  ASSERT_TRUE(reader.good());
  CsvTable u(path, {"b"});
  u.add_row({-1});
  u.flush();
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(reader), {}), old_text);
  const CsvRows now = read_csv(path);
  ASSERT_EQ(now.columns, std::vector<std::string>{"b"});
  ASSERT_EQ(now.rows.size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

// A rewrite that cannot be completed (its temporary file cannot be made) fails loudly and
// leaves the table that was there as it was.
TEST(Csv, FailedAtomicRewriteLeavesTheOldTable) {
  const std::string path = temp_csv("atomic_failed");
  std::filesystem::remove_all(path + ".tmp");
  CsvTable t(path, {"a"});
  t.add_row({1.5});
  t.flush();
  std::filesystem::create_directories(path + ".tmp");  // where the temporary file would go
  CsvTable u(path, {"a"});
  u.add_row({2.5});
  EXPECT_THROW(u.flush(), InvariantError);
  std::filesystem::remove_all(path + ".tmp");
  const CsvRows back = read_csv(path);
  ASSERT_EQ(back.rows.size(), 1u);
  EXPECT_EQ(back.number(0, "a"), 1.5);
}

// A failed write says why (the system's reason, not only "failed") and leaves no temporary
// file behind: here the rename fails because the path is a folder that is not empty.
TEST(Csv, FailedWriteGivesTheReasonAndLeavesNoTemporaryFile) {
  const std::string path = temp_csv("write_failed");
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path + "/inside");
  try {
    write_file_atomically(path, "a\n1\n");
    ADD_FAILURE() << "written over a folder";
  } catch (const InvariantError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot rename"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(": "), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove_all(path);
  try {
    write_file_atomically(path + "/no/such/folder/t.csv", "a\n");
    ADD_FAILURE() << "written into a missing folder";
  } catch (const InvariantError& e) {
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOENT)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tangle
