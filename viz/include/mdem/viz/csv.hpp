// Small CSV tables (history.csv, bands.csv): a comment block of lines starting with '#' (what the
// file is, units and sign conventions, one line per column), one header line of column names, then
// one row per call, appended and flushed at once (AppendFile), so a crash loses no finished row.
//
// Numbers are written in the shortest form that reads back to the same double (std::to_chars), so
// a row round-trips exactly; non-finite values are written nan, inf, -inf. Read the file with e.g.
// pandas.read_csv(path, comment='#') or numpy.genfromtxt(path, delimiter=',', names=True).
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "mdem/viz/atomic_file.hpp"

namespace mdem::viz {

struct CsvColumn {
  std::string name;  // no comma, quote, '#' or whitespace
  std::string doc;   // unit and sign convention, one line
};

using CsvValue = std::variant<double, std::int64_t>;

/// The text of one number as written in a CSV row.
std::string format_csv_number(double v);
std::string format_csv_number(std::int64_t v);

class CsvWriter {
 public:
  enum class Mode {
    create,  // start a new file (replacing any old one) with the comment block and the header
    resume,  // keep the rows of an existing file whose header matches the columns (else throw);
             // a missing or empty file is created as with `create`
  };

  /// `preamble`: comment lines (without the leading '#') placed before the per-column docs.
  CsvWriter(const std::filesystem::path& path, std::vector<CsvColumn> columns,
            std::vector<std::string> preamble, Mode mode = Mode::create, bool fsync_each_row = false);

  /// One row; the number of values must equal the number of columns.
  void write_row(std::span<const CsvValue> row);
  void write_row(std::initializer_list<CsvValue> row) { write_row(std::span<const CsvValue>(row.begin(), row.size())); }
  void write_row(std::span<const double> row);

  [[nodiscard]] const std::vector<CsvColumn>& columns() const { return columns_; }
  [[nodiscard]] const std::filesystem::path& path() const { return file_.path(); }
  /// The header line: the column names joined by commas.
  [[nodiscard]] std::string header_line() const;

 private:
  std::vector<CsvColumn> columns_;
  AppendFile file_;
};

/// A CSV file read back (tests, tools): '#' lines, the header, and the rows as text cells.
struct CsvTable {
  std::vector<std::string> comments;  // without the leading '#'
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  /// rows[r][c] parsed as a double (exactly as written); throws if it is not a number.
  [[nodiscard]] double number(std::size_t r, std::size_t c) const;
  /// rows[r][c] parsed as an integer; throws if it is not one.
  [[nodiscard]] std::int64_t integer(std::size_t r, std::size_t c) const;
};

/// Reads a file written by CsvWriter; throws std::runtime_error naming the path on failure or if a
/// row has the wrong number of cells.
CsvTable read_csv(const std::filesystem::path& path);

}  // namespace mdem::viz
