#pragma once
// CSV tables: the time series and profiles a physicist reads in one line of
// Python (pandas.read_csv / numpy.genfromtxt, gzip included).
//
// Format: one header line of column names, then one line per row of numbers
// separated by commas, '\n' line ends, no quoting. Numbers are printed with
// %.17g by default, which reads back to the identical double; NaN and
// infinities are written as nan, inf, -inf (which pandas and numpy accept).
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "io/atomic_file.hpp"

namespace dragdem::io {

class TableWriter {
 public:
  // Creates (truncates) `path` and writes the header. Column names must be
  // non-empty, unique and free of commas, quotes and line breaks. `gzip`
  // must agree with the name: true exactly when it ends in ".gz"
  // (e.g. "forces.csv.gz"). `precision` is the number of significant digits
  // (1..17; 17 round-trips every double).
  TableWriter(std::filesystem::path path, std::vector<std::string> columns, bool gzip,
              int precision = 17);

  // One row; values.size() must equal the number of columns.
  void row(std::span<const double> values);
  void row(std::initializer_list<double> values) {
    row(std::span<const double>(values.begin(), values.size()));
  }
  // Hands everything written so far to the operating system (for gzip: a
  // sync flush, so the rows so far can be decompressed while running).
  void flush();
  // Flushes and closes; throws on any write error. Further row() throws.
  void close();
  // Flushes and renames the table to `path` (OutputFile::rename_to); the
  // rows that follow go there. `path` must end in .gz exactly when the
  // table is compressed.
  void rename_to(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return out_.path(); }
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows_written() const { return rows_; }

 private:
  OutputFile out_;
  std::vector<std::string> columns_;
  int precision_;
  std::size_t rows_ = 0;
  std::string line_;
};

// A CSV table read back into named columns.
struct Table {
  std::filesystem::path path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> data;  // data[c][r]: column c, row r

  std::size_t rows() const { return data.empty() ? 0 : data.front().size(); }
  bool has_column(std::string_view name) const;
  // The values of one column; throws Error naming the column and the file
  // (and the columns there are) when the table has no such column.
  const std::vector<double>& column(std::string_view name) const;
};

// Reads a CSV table with a header line, plain or gzip-compressed (detected
// from the content). Blank lines are skipped; a row with the wrong number of
// fields or a field that is not a number throws Error naming the file, the
// line and the column.
Table read_table(const std::filesystem::path& path);

}  // namespace dragdem::io
