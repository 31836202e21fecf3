// CSV tables with a header line: the line loop and the field splitting of the other sensors readers.
#include "vinav/sensors/csv_table.h"

#include <algorithm>
#include <cmath>

#include "text_parse.h"
#include "vinav/sensors/errors.h"

namespace vinav {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

}  // namespace

size_t CsvTable::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw InputError(file, header_line, "no column '" + name + "' in the header " + joined(header));
  return static_cast<size_t>(it - header.begin());
}

const std::string& CsvTable::at(size_t row, const std::string& name) const {
  return rows.at(row).cells[column(name)];
}

double CsvTable::number(size_t row, const std::string& name) const {
  const size_t c = column(name);
  const Row& r = rows.at(row);
  const std::optional<double> v = detail::parse_double(r.cells[c]);
  if (!v || !std::isfinite(*v))
    throw InputError(file, r.line, "column " + std::to_string(r.columns[c]) + ": " + name + " is " +
                                       detail::quoted(r.cells[c]) + ", expected a finite number");
  return *v;
}

void CsvTable::expect_header(const std::vector<std::string>& names) const {
  if (header != names) throw InputError(file, header_line, "expected the header " + joined(names) + ", got " + joined(header));
}

CsvTable read_csv_table(const std::filesystem::path& file) {
  const std::string text = detail::read_text_file(file);
  CsvTable t;
  t.file = file;
  std::vector<detail::Field> fields;
  detail::for_each_line(text, [&](int line_no, std::string_view line) {
    const std::string_view trimmed = detail::trim(line);
    if (trimmed.empty() || trimmed.front() == '#') return;
    detail::split_csv(line, &fields);
    if (t.header_line == 0) {
      t.header_line = line_no;
      for (const detail::Field& f : fields) {
        if (f.text.empty())
          throw InputError(file, line_no, "column " + std::to_string(f.column) + ": empty column name in the header");
        if (std::find(t.header.begin(), t.header.end(), f.text) != t.header.end())
          throw InputError(file, line_no, "column '" + std::string(f.text) + "' appears twice in the header");
        t.header.emplace_back(f.text);
      }
      return;
    }
    if (fields.size() != t.header.size())
      throw InputError(file, line_no, "expected " + std::to_string(t.header.size()) + " comma-separated fields (" +
                                          joined(t.header) + "), got " + std::to_string(fields.size()));
    CsvTable::Row row;
    row.line = line_no;
    for (const detail::Field& f : fields) {
      row.cells.emplace_back(f.text);
      row.columns.push_back(f.column);
    }
    t.rows.push_back(std::move(row));
  });
  if (t.header_line == 0) throw InputError(file, 0, "no header line (the file is empty or only comments)");
  return t;
}

}  // namespace vinav
