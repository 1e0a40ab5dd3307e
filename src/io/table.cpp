#include "io/table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <utility>

#include "core/error.hpp"

namespace dragdem::io {

namespace {

std::string join_columns(const std::vector<std::string>& columns) {
  std::string s;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) s += ", ";
    s += columns[i];
  }
  return s;
}

OutputFile open_table(const std::filesystem::path& path, bool gzip) {
  if (gzip != has_gz_extension(path))
    throw Error(fmt::format(
        "table '{}': gzip={} but the name {} in .gz; use a name ending in .csv.gz exactly "
        "when compressing",
        path.string(), gzip, gzip ? "does not end" : "ends"));
  return OutputFile(path, gzip ? OutputFile::Compression::gzip : OutputFile::Compression::none);
}

}  // namespace

TableWriter::TableWriter(std::filesystem::path path, std::vector<std::string> columns, bool gzip,
                         int precision)
    : out_(open_table(path, gzip)), columns_(std::move(columns)), precision_(precision) {
  if (precision_ < 1 || precision_ > 17)
    throw Error(
        fmt::format("table '{}': precision {} is not in 1..17", out_.path().string(), precision_));
  if (columns_.empty())
    throw Error(fmt::format("table '{}': no columns given", out_.path().string()));
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const std::string& c = columns_[i];
    if (c.empty() || c.find_first_of(",\"\r\n") != std::string::npos)
      throw Error(
          fmt::format("table '{}': column name '{}' is empty or contains a comma, quote "
                      "or line break",
                      out_.path().string(), c));
    if (std::find(columns_.begin(), columns_.begin() + static_cast<std::ptrdiff_t>(i), c) !=
        columns_.begin() + static_cast<std::ptrdiff_t>(i))
      throw Error(fmt::format("table '{}': duplicate column name '{}'", out_.path().string(), c));
  }
  std::string header;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i) header += ',';
    header += columns_[i];
  }
  header += '\n';
  out_.write(header);
  out_.flush();  // a valid (empty) table from the start
}

void TableWriter::row(std::span<const double> values) {
  if (!out_.is_open())
    throw Error(fmt::format("table '{}': row() after close()", out_.path().string()));
  if (values.size() != columns_.size())
    throw Error(fmt::format("table '{}': row has {} values, the table has {} columns ({})",
                            out_.path().string(), values.size(), columns_.size(),
                            join_columns(columns_)));
  line_.clear();
  auto it = std::back_inserter(line_);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    fmt::format_to(it, "{:.{}g}", values[i], precision_);
  }
  line_ += '\n';
  out_.write(line_);
  ++rows_;
}

void TableWriter::flush() { out_.flush(); }

void TableWriter::close() { out_.close(); }

void TableWriter::rename_to(const std::filesystem::path& path) {
  if (has_gz_extension(path) != has_gz_extension(out_.path()))
    throw Error(fmt::format("table '{}': cannot rename it to '{}': one name ends in .gz, the other does not",
                            out_.path().string(), path.string()));
  out_.rename_to(path);
}

bool Table::has_column(std::string_view name) const {
  return std::find(columns.begin(), columns.end(), name) != columns.end();
}

const std::vector<double>& Table::column(std::string_view name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end())
    throw Error(fmt::format("table '{}' has no column '{}' (columns: {})", path.string(), name,
                            join_columns(columns)));
  return data[static_cast<std::size_t>(it - columns.begin())];
}

namespace {

// Splits one line at commas, trimming spaces and tabs around each field.
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string_view f =
        line.substr(start, comma == std::string_view::npos ? line.npos : comma - start);
    while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\t')) f.remove_suffix(1);
    fields.push_back(f);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

bool blank(std::string_view line) {
  return line.find_first_not_of(" \t") == std::string_view::npos;
}

}  // namespace

Table read_table(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  Table table;
  table.path = path;
  std::vector<std::string_view> fields;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  bool have_header = false;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (blank(line)) continue;
    split_fields(line, fields);
    if (!have_header) {
      for (std::string_view f : fields) {
        if (f.empty())
          throw Error(
              fmt::format("{}:{}: empty column name in the header", path.string(), line_no));
        table.columns.emplace_back(f);
      }
      table.data.resize(table.columns.size());
      have_header = true;
      continue;
    }
    if (fields.size() != table.columns.size())
      throw Error(fmt::format("{}:{}: {} fields, the header has {} columns{}", path.string(),
                              line_no, fields.size(), table.columns.size(),
                              pos >= text.size() ? " (truncated file?)" : ""));
    for (std::size_t c = 0; c < fields.size(); ++c) {
      double v = 0;
      if (!parse_double(fields[c], v))
        throw Error(fmt::format("{}:{}: column '{}': '{}' is not a number", path.string(), line_no,
                                table.columns[c], fields[c]));
      table.data[c].push_back(v);
    }
  }
  if (!have_header)
    throw Error(
        fmt::format("table '{}' is empty: expected a header line of column names", path.string()));
  return table;
}

}  // namespace dragdem::io
