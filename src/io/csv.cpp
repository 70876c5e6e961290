#include "onlinesurg/io/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::io {
namespace {

std::string_view trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  const bool has_comma = line.find(',') != std::string_view::npos;
  std::size_t pos = 0;
  while (pos <= line.size()) {
    std::size_t next = has_comma ? line.find(',', pos) : line.find_first_of(" \t", pos);
    if (next == std::string_view::npos) next = line.size();
    const auto field = trim(line.substr(pos, next - pos));
    if (has_comma || !field.empty()) fields.push_back(field);
    pos = next + 1;
  }
  return fields;
}

bool parse_number(std::string_view field, double* value) {
  if (field.empty()) return false;
  if (field.front() == '+') field.remove_prefix(1);
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), *value);
  return ec == std::errc() && end == field.data() + field.size();
}

}  // namespace

CsvTable parse_csv(std::string_view text, const std::string& source, const CsvOptions& options) {
  // A CSV file is text: a control character (a NUL byte, say) means a binary file was given, whose
  // first line would otherwise pass as a header of a table with no rows (hostile-input finding).
  const auto binary = std::find_if(text.begin(), text.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 && c != '\n' && c != '\r' && c != '\t';
  });
  if (binary != text.end()) {
    const auto offset = static_cast<std::size_t>(binary - text.begin());
    throw InputError(source, detail::concat("not a text file: control character ",
                                            static_cast<int>(static_cast<unsigned char>(*binary)),
                                            " at byte ", offset));
  }
  CsvTable table;
  std::size_t line_number = 0;
  std::size_t pos = 0;
  std::size_t columns =
      options.expected_columns > 0 ? static_cast<std::size_t>(options.expected_columns) : 0;
  bool first_content_line = true;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    const auto fields = split_fields(line);
    std::vector<double> row(fields.size());
    bool numeric = true;
    bool any_number = false;
    std::size_t bad_column = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (parse_number(fields[i], &row[i])) {
        any_number = true;
      } else if (numeric) {
        numeric = false;
        bad_column = i;
      }
    }
    // A header is a first line without any number in it.
    if (!any_number && first_content_line && options.allow_header) {
      for (const auto f : fields) table.header.emplace_back(f);
      if (columns == 0)
        columns = fields.size();
      else if (fields.size() != columns) {
        throw InputError(source, detail::concat("line ", line_number, ": header has ",
                                                fields.size(), " columns, expected ", columns));
      }
      first_content_line = false;
      continue;
    }
    first_content_line = false;
    if (!numeric) {
      throw InputError(source,
                       detail::concat("line ", line_number, ", column ", bad_column + 1, ": '",
                                      std::string(fields[bad_column]), "' is not a number"));
    }
    if (columns == 0) columns = row.size();
    if (row.size() != columns) {
      throw InputError(source, detail::concat("line ", line_number, ": ", row.size(),
                                              " columns, expected ", columns));
    }
    if (!options.allow_non_finite) {
      for (std::size_t i = 0; i < row.size(); ++i) {
        if (!std::isfinite(row[i])) {
          throw InputError(source, detail::concat("line ", line_number, ", column ", i + 1,
                                                  ": value is not finite (", row[i], ")"));
        }
      }
    }
    // Counted as they come, so the limit holds before a huge table is built.
    check_limit(table.rows.size() + 1, input_limits().max_items, source, "CSV rows", "max_items");
    table.rows.push_back(std::move(row));
  }
  return table;
}

CsvTable read_csv(const std::filesystem::path& path, const CsvOptions& options) {
  return parse_csv(read_file(path), path.string(), options);
}

std::string format_csv(const CsvTable& table) {
  std::ostringstream out;
  out.precision(17);
  for (std::size_t i = 0; i < table.header.size(); ++i) out << (i ? "," : "") << table.header[i];
  if (!table.header.empty()) out << '\n';
  for (const auto& row : table.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << row[i];
    out << '\n';
  }
  return out.str();
}

void write_csv(const std::filesystem::path& path, const CsvTable& table) {
  write_file_atomic(path, format_csv(table));
}

}  // namespace onlinesurg::io
