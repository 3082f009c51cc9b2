#pragma once
// Small strict CSV reader: one header row, comma separated, optional double-quoted fields.
// Errors name the file, the line (1-based) and the column (name and 1-based index).
#include <Eigen/Core>

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace calibration {

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CsvTable {
 public:
  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t rows() const { return cells_.size(); }
  std::size_t cols() const { return header_.size(); }
  bool has_column(std::string_view name) const;
  // Throws CsvError naming the file and the columns that exist.
  std::size_t column_index(std::string_view name) const;
  const std::string& text(std::size_t row, std::size_t col) const { return cells_[row][col]; }
  std::size_t line_of_row(std::size_t row) const { return lines_[row]; }
  // A finite number, or CsvError "FILE:LINE: column 'NAME' (COL): ...".
  double number(std::size_t row, std::size_t col) const;
  Eigen::VectorXd numeric_column(std::string_view name) const;
  // Rows x names.size() matrix of the named columns.
  Eigen::MatrixXd numeric_columns(const std::vector<std::string>& names) const;

 private:
  friend CsvTable parse_csv(std::string_view, std::string);
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<std::size_t> lines_;
};

// Parses CSV text; `source` names it in error messages. Blank lines are skipped. Requires a
// header with unique, non-empty names, at least one data row and the same field count in every
// row. Cells may hold any text (use number()/numeric_column() to convert).
CsvTable parse_csv(std::string_view text, std::string source);
CsvTable read_csv(const std::filesystem::path& path);

// As read_csv/parse_csv, then every cell must be a finite number (NaN, inf and empty cells are
// errors with file, line and column).
CsvTable parse_numeric_csv(std::string_view text, std::string source);
CsvTable read_numeric_csv(const std::filesystem::path& path);

}  // namespace calibration
