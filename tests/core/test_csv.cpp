// CSV tables written atomically and read back.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "src/core/errors.hpp"
#include "src/io/csv.hpp"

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
}

}  // namespace
}  // namespace tangle
