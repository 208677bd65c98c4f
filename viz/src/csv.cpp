#include "mdem/viz/csv.hpp"

#include <charconv>
#include <fstream>
#include <set>
#include <stdexcept>

#include "mdem/format.hpp"

namespace mdem::viz {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> cells;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = line.find(sep, begin);
    cells.push_back(line.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return cells;
}

std::vector<CsvColumn> checked(std::vector<CsvColumn> columns, const fs::path& path) {
  if (columns.empty()) throw std::invalid_argument("CSV '" + path.string() + "': no columns");
  std::set<std::string> seen;
  for (const CsvColumn& c : columns) {
    if (c.name.empty()) throw std::invalid_argument("CSV '" + path.string() + "': a column has an empty name");
    if (c.name.find_first_of(",\"'# \t\r\n") != std::string::npos)
      throw std::invalid_argument("CSV '" + path.string() + "': column name '" + c.name +
                                  "' holds a comma, quote, '#' or whitespace");
    if (!seen.insert(c.name).second)
      throw std::invalid_argument("CSV '" + path.string() + "': column '" + c.name + "' appears twice");
    if (c.doc.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("CSV '" + path.string() + "': the doc of column '" + c.name +
                                  "' holds a line break");
  }
  return columns;
}

// Reads an existing file for Mode::resume: empty string if it is missing or empty, else its header
// line (after checking the file ends with a complete line).
std::string existing_header(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec) || fs::file_size(path, ec) == 0) return {};
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path.string() + "' to resume it");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.back() != '\n')
    throw std::runtime_error("cannot resume '" + path.string() +
                             "': its last line is incomplete (an interrupted write); repair or remove it");
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    std::string line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end + 1;
    if (!line.empty() && line.front() != '#') return line;
  }
  throw std::runtime_error("cannot resume '" + path.string() + "': it has no header line");
}

AppendFile open_table(const fs::path& path, const std::vector<CsvColumn>& columns,
                      const std::vector<std::string>& preamble, CsvWriter::Mode mode, bool fsync_each_row,
                      const std::string& header) {
  if (mode == CsvWriter::Mode::resume) {
    const std::string old = existing_header(path);
    if (!old.empty()) {
      if (old != header)
        throw std::runtime_error("cannot resume '" + path.string() + "': its columns are \"" + old +
                                 "\", expected \"" + header + "\"");
      return AppendFile(path, AppendFile::Mode::append, fsync_each_row);
    }
  }
  for (const std::string& line : preamble)
    if (line.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("CSV '" + path.string() + "': a preamble line holds a line break");
  AppendFile f(path, AppendFile::Mode::truncate, fsync_each_row);
  std::string block;
  for (const std::string& line : preamble) block += "# " + line + "\n";
  block += "# columns:\n";
  for (const CsvColumn& c : columns) block += "#   " + c.name + ": " + c.doc + "\n";
  block += header + "\n";
  f.write(block);
  return f;
}

std::string join_names(const std::vector<CsvColumn>& columns) {
  std::string s;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (k > 0) s += ',';
    s += columns[k].name;
  }
  return s;
}

}  // namespace

std::string format_csv_number(double v) { return shortest(v); }

std::string format_csv_number(std::int64_t v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

CsvWriter::CsvWriter(const fs::path& path, std::vector<CsvColumn> columns, std::vector<std::string> preamble,
                     Mode mode, bool fsync_each_row)
    : columns_(checked(std::move(columns), path)),
      file_(open_table(path, columns_, preamble, mode, fsync_each_row, join_names(columns_))) {}

std::string CsvWriter::header_line() const { return join_names(columns_); }

void CsvWriter::write_row(std::span<const CsvValue> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument("CSV '" + path().string() + "': a row of " + std::to_string(row.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  std::string line;
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (k > 0) line += ',';
    line += std::visit([](auto v) { return format_csv_number(v); }, row[k]);
  }
  file_.write_line(line);
}

void CsvWriter::write_row(std::span<const double> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument("CSV '" + path().string() + "': a row of " + std::to_string(row.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  std::string line;
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (k > 0) line += ',';
    line += format_csv_number(row[k]);
  }
  file_.write_line(line);
}

// ---- reading back ---------------------------------------------------------------------------

double CsvTable::number(std::size_t r, std::size_t c) const {
  const std::string& s = rows.at(r).at(c);
  double v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size())
    throw std::runtime_error("CSV cell (" + std::to_string(r) + ", " + std::to_string(c) + ") \"" + s +
                             "\" is not a number");
  return v;
}

std::int64_t CsvTable::integer(std::size_t r, std::size_t c) const {
  const std::string& s = rows.at(r).at(c);
  std::int64_t v = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size())
    throw std::runtime_error("CSV cell (" + std::to_string(r) + ", " + std::to_string(c) + ") \"" + s +
                             "\" is not an integer");
  return v;
}

CsvTable read_csv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open '" + path.string() + "' for reading");
  CsvTable t;
  std::string line;
  bool have_header = false;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line.front() == '#') {
      t.comments.push_back(line.substr(1));
      continue;
    }
    if (!have_header) {
      t.header = split(line, ',');
      have_header = true;
      continue;
    }
    auto cells = split(line, ',');
    if (cells.size() != t.header.size())
      throw std::runtime_error("CSV '" + path.string() + "' line " + std::to_string(line_no) + ": " +
                               std::to_string(cells.size()) + " cells for " + std::to_string(t.header.size()) +
                               " columns");
    t.rows.push_back(std::move(cells));
  }
  if (!have_header) throw std::runtime_error("CSV '" + path.string() + "': no header line");
  return t;
}

}  // namespace mdem::viz
