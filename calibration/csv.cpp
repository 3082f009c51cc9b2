#include "calibration/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace calibration {

namespace {

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return std::string(s);
}

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  throw CsvError(source + ":" + std::to_string(line) + ": " + what);
}

// Splits one physical line into fields. Quoted fields may contain commas and "" for a quote;
// they may not span lines.
std::vector<std::string> split_line(std::string_view line, const std::string& source,
                                    std::size_t line_no) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        field += line[i++];
      }
      if (!closed)
        fail(source, line_no, "field " + std::to_string(fields.size() + 1) +
                                  ": unterminated quoted field");
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i < line.size() && line[i] != ',')
        fail(source, line_no, "field " + std::to_string(fields.size() + 1) +
                                  ": text after a closing quote");
    } else {
      const std::size_t start = i;
      while (i < line.size() && line[i] != ',') ++i;
      field = trim(line.substr(start, i - start));
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) break;
    ++i;  // skip the comma; a trailing comma yields an empty last field
    if (i == line.size()) {
      fields.emplace_back();
      break;
    }
  }
  return fields;
}

bool blank(std::string_view line) {
  for (char c : line)
    if (c != ' ' && c != '\t' && c != '\r') return false;
  return true;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(path.string() + ": cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw CsvError(path.string() + ": read error");
  return ss.str();
}

}  // namespace

CsvTable parse_csv(std::string_view text, std::string source) {
  CsvTable t;
  t.source_ = std::move(source);
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
    text.remove_prefix(3);  // UTF-8 byte-order mark
  std::size_t pos = 0, line_no = 0;
  bool have_header = false;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (blank(line)) continue;
    auto fields = split_line(line, t.source_, line_no);
    if (!have_header) {
      for (std::size_t c = 0; c < fields.size(); ++c) {
        if (fields[c].empty())
          fail(t.source_, line_no, "header column " + std::to_string(c + 1) + " has no name");
        for (std::size_t d = 0; d < c; ++d)
          if (fields[d] == fields[c])
            fail(t.source_, line_no, "header column " + std::to_string(c + 1) + " '" +
                                         fields[c] + "' repeats column " +
                                         std::to_string(d + 1));
      }
      t.header_ = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != t.header_.size())
      fail(t.source_, line_no, "expected " + std::to_string(t.header_.size()) +
                                   " fields (as in the header), found " +
                                   std::to_string(fields.size()));
    t.cells_.push_back(std::move(fields));
    t.lines_.push_back(line_no);
  }
  if (!have_header) throw CsvError(t.source_ + ": empty file (no header row)");
  if (t.cells_.empty()) throw CsvError(t.source_ + ": header but no data rows");
  return t;
}

CsvTable read_csv(const std::filesystem::path& path) { return parse_csv(slurp(path), path.string()); }

CsvTable parse_numeric_csv(std::string_view text, std::string source) {
  CsvTable t = parse_csv(text, std::move(source));
  for (std::size_t r = 0; r < t.rows(); ++r)
    for (std::size_t c = 0; c < t.cols(); ++c) (void)t.number(r, c);
  return t;
}

CsvTable read_numeric_csv(const std::filesystem::path& path) {
  return parse_numeric_csv(slurp(path), path.string());
}

bool CsvTable::has_column(std::string_view name) const {
  for (const auto& h : header_)
    if (h == name) return true;
  return false;
}

std::size_t CsvTable::column_index(std::string_view name) const {
  for (std::size_t c = 0; c < header_.size(); ++c)
    if (header_[c] == name) return c;
  std::string have;
  for (const auto& h : header_) have += (have.empty() ? "" : ", ") + h;
  throw CsvError(source_ + ": no column named '" + std::string(name) + "' (columns: " + have +
                 ")");
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string& s = cells_[row][col];
  auto where = [&] {
    return source_ + ":" + std::to_string(lines_[row]) + ": column '" + header_[col] + "' (" +
           std::to_string(col + 1) + "): ";
  };
  if (s.empty()) throw CsvError(where() + "empty cell, expected a number");
  std::string_view v = s;
  if (v.front() == '+') v.remove_prefix(1);
  double x = 0.0;
  auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec == std::errc::result_out_of_range)
    throw CsvError(where() + "'" + s + "' is out of the range of a double");
  if (ec != std::errc() || ptr != v.data() + v.size())
    throw CsvError(where() + "'" + s + "' is not a number");
  if (std::isnan(x)) throw CsvError(where() + "NaN is not allowed");
  if (!std::isfinite(x)) throw CsvError(where() + "'" + s + "' is not finite");
  return x;
}

Eigen::VectorXd CsvTable::numeric_column(std::string_view name) const {
  const std::size_t c = column_index(name);
  Eigen::VectorXd v(static_cast<Eigen::Index>(rows()));
  for (std::size_t r = 0; r < rows(); ++r) v(static_cast<Eigen::Index>(r)) = number(r, c);
  return v;
}

Eigen::MatrixXd CsvTable::numeric_columns(const std::vector<std::string>& names) const {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows()), static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j)
    m.col(static_cast<Eigen::Index>(j)) = numeric_column(names[j]);
  return m;
}

}  // namespace calibration
