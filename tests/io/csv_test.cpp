#include "onlinesurg/io/csv.hpp"

#include <gtest/gtest.h>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::io {
namespace {

std::string error_of(std::string_view text, const CsvOptions& options = {}) {
  try {
    (void)parse_csv(text, "in.csv", options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, ParsesHeaderCommentsAndBlankLines) {
  const CsvTable t = parse_csv("# points\nu, v\n\n1.5,2\n-3e2 , +4\n", "in.csv");
  ASSERT_EQ(t.header.size(), 2u);
  EXPECT_EQ(t.header[1], "v");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][0], -300.0);
  EXPECT_EQ(t.rows[1][1], 4.0);
}

TEST(Csv, AcceptsWhitespaceSeparatedAndNoHeader) {
  const CsvTable t = parse_csv("1 2\n3\t4\r\n", "in.csv");
  EXPECT_TRUE(t.header.empty());
  EXPECT_EQ(t.rows.size(), 2u);
}

TEST(Csv, RaggedRowsNameTheLine) {
  EXPECT_NE(error_of("1,2\n3,4,5\n").find("in.csv': line 2: 3 columns, expected 2"),
            std::string::npos);
  EXPECT_NE(error_of("1,2,3\n", {.expected_columns = 2}).find("expected 2"), std::string::npos);
}

TEST(Csv, BadNumbersAndNonFiniteValuesAreErrors) {
  EXPECT_NE(error_of("1,2\n3,abc\n").find("line 2, column 2: 'abc' is not a number"),
            std::string::npos);
  EXPECT_NE(error_of("1,nan\n").find("not finite"), std::string::npos);
  EXPECT_NE(error_of("1,inf\n").find("not finite"), std::string::npos);
  EXPECT_NE(error_of("1,\n").find("column 2"), std::string::npos);
  EXPECT_EQ(parse_csv("1,nan\n", "x", {.allow_non_finite = true}).rows.size(), 1u);
}

TEST(Csv, BinaryFilesAreRefusedNamingTheByte) {
  // Hostile-input finding: 1 KiB of NUL bytes passed as a header line of a table with no rows.
  for (const std::string& text :
       {std::string(1024, '\0'), std::string("\x01"), std::string("x,y\n1,2\n3\x7f,4\n\x02")}) {
    try {
      (void)parse_csv(text, "bin.csv");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bin.csv"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not a text file: control character"), std::string::npos)
          << e.what();
    }
  }
  // Tabs and CRLF line ends are text.
  EXPECT_EQ(parse_csv("x\ty\r\n1\t2\r\n", "tab.csv").rows.size(), 1u);
}

TEST(Csv, FormatRoundTripsExactly) {
  CsvTable t;
  t.header = {"x", "y"};
  t.rows = {{0.1, 1.0 / 3.0}, {-1e-300, 12345678.901234567}};
  const CsvTable back = parse_csv(format_csv(t), "mem");
  EXPECT_EQ(back.header, t.header);
  EXPECT_EQ(back.rows, t.rows);
}

}  // namespace
}  // namespace onlinesurg::io
