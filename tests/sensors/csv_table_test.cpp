// Tests of the CSV table reader: comments and CRLF, cells by name, numbers, and every malformed line named by file
// and line (a trailing comma is an extra, empty field: reported, not dropped).
#include "vinav/sensors/csv_table.h"

#include <gtest/gtest.h>

#include "bad_record_checks.h"
#include "temp_files.h"
#include "test_utils.h"

namespace vinav {
namespace {

using test::BadCase;
using test::expect_bad_line;
using test::TempDir;

TEST(CsvTable, ReadsThePapersTableWithCommentsBlankLinesAndCrlf) {
  const CsvTable t = read_csv_table(test::data_path("paper_tables/slam_control_points.csv"));
  EXPECT_EQ(t.header_line, 2);  // after the '#' comment
  ASSERT_EQ(t.header.size(), 7u);
  EXPECT_EQ(t.header[3], "ekf_x");
  ASSERT_EQ(t.rows.size(), 5u);
  EXPECT_EQ(t.rows[1].line, 4);
  EXPECT_EQ(t.at(1, "true_x"), "75");
  EXPECT_DOUBLE_EQ(t.number(1, "ekf_x"), 71.0);

  const TempDir tmp;
  const auto file = tmp.write("t.csv", "# note\r\n\r\n name , value\r\n  # indented comment\r\na, 1.5 \r\n\r\nb,-2e-3\r\n");
  const CsvTable c = read_csv_table(file);
  EXPECT_EQ(c.file, file);
  EXPECT_EQ(c.header, (std::vector<std::string>{"name", "value"}));  // trimmed, '\r' gone
  ASSERT_EQ(c.rows.size(), 2u);
  EXPECT_EQ(c.rows[0].line, 5);
  EXPECT_EQ(c.rows[1].line, 7);
  EXPECT_EQ(c.at(0, "name"), "a");
  EXPECT_DOUBLE_EQ(c.number(0, "value"), 1.5);
  EXPECT_DOUBLE_EQ(c.number(1, "value"), -2e-3);
}

TEST(CsvTable, AMalformedLineNamesFileAndLine) {
  const std::vector<BadCase> cases = {
      {"1,2,", "expected 2 comma-separated fields (x,y), got 3"},  // a trailing comma is a third, empty field
      {"1", "expected 2 comma-separated fields (x,y), got 1"},
      {"1,2,3", "got 3"},
      {",2", "column 1: x is '', expected a finite number"},  // an empty field is kept, so it is reported
      {"1,", "column 3: y is '', expected a finite number"},
      {"1,abc", "column 3: y is 'abc', expected a finite number"},
      {"1,nan", "y is 'nan', expected a finite number"},
      {"1,inf", "y is 'inf', expected a finite number"},
      {"1,2x", "y is '2x'"},
  };
  const TempDir tmp;
  for (const BadCase& c : cases) {
    const auto file = tmp.write("bad.csv", "# x,y points\nx,y\n0,0\n" + c.line + "\n5,5\n");
    expect_bad_line(
        [&] {
          const CsvTable t = read_csv_table(file);
          for (size_t i = 0; i < t.rows.size(); ++i) {
            t.number(i, "x");
            t.number(i, "y");
          }
        },
        file, 4, c);
  }
}

TEST(CsvTable, ABadHeaderOrAMissingColumnNamesTheHeaderLine) {
  const TempDir tmp;
  const std::vector<BadCase> headers = {
      {"x,,y", "column 3: empty column name in the header"},
      {"x,y,", "column 5: empty column name in the header"},  // a trailing comma in the header too
      {"x,y,x", "column 'x' appears twice in the header"},
  };
  for (const BadCase& c : headers) {
    const auto file = tmp.write("h.csv", "\n# c\n" + c.line + "\n1,2,3\n");
    expect_bad_line([&] { read_csv_table(file); }, file, 3, c);
  }
  const auto file = tmp.write("ok.csv", "#\nx,y\n1,2\n");
  const CsvTable t = read_csv_table(file);
  expect_bad_line([&] { t.at(0, "z"); }, file, 2, {"", "no column 'z' in the header x,y"});
  expect_bad_line([&] { t.expect_header({"y", "x"}); }, file, 2, {"", "expected the header y,x, got x,y"});
  t.expect_header({"x", "y"});
}

// An error of the whole file: line 0, "file: what".
void expect_file_error(const std::filesystem::path& file, const std::string& expect) {
  try {
    read_csv_table(file);
    ADD_FAILURE() << "no error for " << file;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(std::string(e.what()), file.string() + ": " + expect);
  }
}

TEST(CsvTable, AMissingOrEmptyFileIsAnErrorOfTheWholeFile) {
  const TempDir tmp;
  for (const std::string& text : {std::string(), std::string("# only a comment\n\n")})
    expect_file_error(tmp.write("empty.csv", text), "no header line (the file is empty or only comments)");
  expect_file_error(tmp.path() / "missing.csv", "file not found");
  // A header and no rows is a table of no rows: what is too few is the caller's to say.
  EXPECT_TRUE(read_csv_table(tmp.write("header.csv", "x,y\n")).rows.empty());
}

}  // namespace
}  // namespace vinav
