#pragma once
/// Numeric CSV tables: comma (or whitespace) separated numbers, an optional header line, `#`
/// comments and blank lines ignored. Errors name the file, line and column.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace onlinesurg::io {

struct CsvOptions {
  int expected_columns =
      0;  ///< default 0 = any (but the same on every line); > 0 demands exactly that
  bool allow_header = true;  ///< default true; a first line that is not numeric is taken as header
  bool allow_non_finite = false;  ///< default false; NaN/Inf values are an error unless set
};

struct CsvTable {
  std::vector<std::string> header;        ///< column names, empty when the file had none
  std::vector<std::vector<double>> rows;  ///< one entry per data line
};

/// Parses CSV text; `source` names the origin in error messages. Throws InputError, also when
/// the data rows exceed input_limits().max_items.
[[nodiscard]] CsvTable parse_csv(std::string_view text, const std::string& source,
                                 const CsvOptions& options = {});
/// Reads and parses a CSV file. Throws InputError.
[[nodiscard]] CsvTable read_csv(const std::filesystem::path& path, const CsvOptions& options = {});
/// Formats a table (17 significant digits, round-trip exact).
[[nodiscard]] std::string format_csv(const CsvTable& table);
/// Writes a table atomically.
void write_csv(const std::filesystem::path& path, const CsvTable& table);

}  // namespace onlinesurg::io
