// Small comma-separated tables with a header line (the paper's tables, the 2-D SLAM map): cells by column name,
// numbers checked, every error naming the file and the line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace vinav {

/// A CSV table as read by read_csv_table. Every field counts, empty ones included: "1,2," has three fields (a
/// trailing comma is an empty last field, so a row that ends in one has a field too many and is reported, never
/// silently accepted), "1,,2" has an empty middle one (reported as not a number where a number is asked for).
/// Fields are trimmed of blanks; there is no quoting (these tables hold numbers and plain words).
struct CsvTable {
  struct Row {
    int line = 0;                  ///< 1-based line of the file
    std::vector<std::string> cells;
    std::vector<int> columns;      ///< 1-based character column of each cell, for error messages
  };
  std::filesystem::path file;
  int header_line = 0;             ///< 1-based line of the header
  std::vector<std::string> header;
  std::vector<Row> rows;

  /// Index of the named column; InputError(file, header_line, "no column '<name>' ...") when there is none.
  size_t column(const std::string& name) const;
  /// The cell of a row by column name.
  const std::string& at(size_t row, const std::string& name) const;
  /// The cell as a finite number; InputError(file, row's line, "column <c>: <name> is '<text>', expected a finite
  /// number") otherwise.
  double number(size_t row, const std::string& name) const;
  /// InputError(file, header_line, "expected the header a,b,...") unless the header is exactly names.
  void expect_header(const std::vector<std::string>& names) const;
};

/// Reads a CSV table: blank lines and lines starting with '#' are skipped, the first other line is the header
/// (names non-empty and distinct), every later line a row with as many fields as the header. Throws InputError
/// naming file and line for a missing file, a file without a header, a bad header, or a row of the wrong width.
CsvTable read_csv_table(const std::filesystem::path& file);

}  // namespace vinav
