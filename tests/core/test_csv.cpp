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
