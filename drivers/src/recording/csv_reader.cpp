#include "recording/csv_reader.hpp"

#include "recording/text_io.hpp"

namespace dartcatch::recording_detail {

namespace {

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string joined(const std::vector<std::string_view>& parts) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += ',';
    out += parts[i];
  }
  return out;
}

}  // namespace

Result<CsvTable> read_csv(const std::filesystem::path& file, const std::vector<std::string_view>& header) {
  CsvTable table;
  table.file = file;
  auto bytes = read_file(file);
  if (!bytes) return std::unexpected(bytes.error());
  table.text = std::move(*bytes);

  // Split into lines first so trailing blank lines can be told apart from blank lines inside.
  std::vector<std::string_view> lines;
  const std::string_view text = table.text;
  std::size_t start = 0;
  while (start < text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  std::size_t used = lines.size();
  while (used > 0 && lines[used - 1].empty()) --used;

  if (used == 0) return fail(at(file, 1, "empty file, expected header '" + joined(header) + "'"));
  if (lines[0] != joined(header)) {
    return fail(at(file, 1, "bad header '" + std::string(lines[0]) + "', expected '" + joined(header) + "'"));
  }
  for (std::size_t i = 1; i < used; ++i) {
    const int line_number = static_cast<int>(i) + 1;
    if (lines[i].empty()) return fail(at(file, line_number, "empty line"));
    CsvRow row{line_number, split_commas(lines[i])};
    if (row.fields.size() != header.size()) {
      return fail(at(file, line_number,
                     "expected " + std::to_string(header.size()) + " columns, got " +
                         std::to_string(row.fields.size())));
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string CsvFields::error(std::size_t column, std::string_view what) const {
  return at(table_.file, row_.line, "column " + std::string(header_[column]) + ": " + std::string(what));
}

std::string CsvFields::error(std::string_view what) const { return at(table_.file, row_.line, what); }

Result<std::int64_t> CsvFields::int64(std::size_t column) const {
  const auto value = parse_int64(text(column));
  if (!value) return fail(error(column, "bad number '" + std::string(text(column)) + "'"));
  return *value;
}

Result<int> CsvFields::integer(std::size_t column) const {
  const auto value = parse_int(text(column));
  if (!value) return fail(error(column, "bad number '" + std::string(text(column)) + "'"));
  return *value;
}

Result<double> CsvFields::real(std::size_t column) const {
  const auto value = parse_double(text(column));
  if (!value) return fail(error(column, "bad number '" + std::string(text(column)) + "'"));
  return *value;
}

std::string csv_header_line(const std::vector<std::string_view>& header) { return joined(header) + "\n"; }

}  // namespace dartcatch::recording_detail
