#pragma once
// The recording's CSV dialect: a fixed header line, comma-separated fields, no quoting (no
// field of the format may contain a comma), '\n' or "\r\n" line ends, no blank lines except
// at the very end. Fields are handed out with their line numbers for messages.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::recording_detail {

struct CsvRow {
  int line = 0;
  std::vector<std::string_view> fields;  // views into CsvTable::text
};

struct CsvTable {
  std::filesystem::path file;
  std::string text;
  std::vector<CsvRow> rows;
};

// Reads FILE and checks its header is exactly `header` and every row has as many columns.
// Rows and views point into the returned table (keep it alive while using them).
Result<CsvTable> read_csv(const std::filesystem::path& file, const std::vector<std::string_view>& header);

// Typed field access with "file:LINE: column NAME: bad number 'x'" messages.
class CsvFields {
 public:
  CsvFields(const CsvTable& table, const CsvRow& row, const std::vector<std::string_view>& header)
      : table_(table), row_(row), header_(header) {}
  std::string_view text(std::size_t column) const { return row_.fields[column]; }
  Result<std::int64_t> int64(std::size_t column) const;
  Result<int> integer(std::size_t column) const;
  Result<double> real(std::size_t column) const;
  std::string error(std::size_t column, std::string_view what) const;
  std::string error(std::string_view what) const;

 private:
  const CsvTable& table_;
  const CsvRow& row_;
  const std::vector<std::string_view>& header_;
};

// Joins a header for writing ("seq,t_ns\n").
std::string csv_header_line(const std::vector<std::string_view>& header);

}  // namespace dartcatch::recording_detail
