#include "calibration/csv.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace calibration;
using Catch::Contains;

TEST_CASE("csv: numbers, quotes, blank lines and CRLF", "[calibration][csv]") {
  const auto t = parse_numeric_csv("a, b ,\"c\"\r\n1,+2.5,-3e2\r\n\r\n4,5,6\n", "mem.csv");
  REQUIRE(t.rows() == 2);
  REQUIRE(t.cols() == 3);
  CHECK(t.header()[1] == "b");
  CHECK(t.header()[2] == "c");
  CHECK(t.numeric_column("b")(0) == 2.5);
  CHECK(t.numeric_column("c")(0) == -300.0);
  CHECK(t.line_of_row(1) == 4);
  const auto txt = parse_csv("name,unit\n\"a, quoted\",\"J/m^2 \"\"x\"\"\"\n", "m.csv");
  CHECK(txt.text(0, 0) == "a, quoted");
  CHECK(txt.text(0, 1) == "J/m^2 \"x\"");
}

TEST_CASE("csv: errors name file, line and column", "[calibration][csv]") {
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1,2\n3,abc\n", "d.csv"),
                    Contains("d.csv:3: column 'y' (2): 'abc' is not a number"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1,nan\n", "d.csv"),
                    Contains("d.csv:2: column 'y' (2): NaN is not allowed"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1,NaN\n", "d.csv"), Contains("NaN"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\ninf,1\n", "d.csv"),
                    Contains("d.csv:2: column 'x' (1): 'inf' is not finite"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1,\n", "d.csv"),
                    Contains("d.csv:2: column 'y' (2): empty cell"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1,2\n\n1,2,3\n", "d.csv"),
                    Contains("d.csv:4: expected 2 fields (as in the header), found 3"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1\n", "d.csv"), Contains("d.csv:2: expected 2 fields"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,x\n1,2\n", "d.csv"),
                    Contains("d.csv:1: header column 2 'x' repeats column 1"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,,z\n1,2,3\n", "d.csv"),
                    Contains("d.csv:1: header column 2 has no name"));
  CHECK_THROWS_WITH(parse_numeric_csv("", "d.csv"), Contains("d.csv: empty file"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n", "d.csv"), Contains("d.csv: header but no data rows"));
  CHECK_THROWS_WITH(parse_csv("x,y\n\"1,2\n", "d.csv"), Contains("d.csv:2: field 1: unterminated"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1,2 3\n", "d.csv"), Contains("'2 3' is not a number"));
  CHECK_THROWS_WITH(parse_numeric_csv("x,y\n1,1e999\n", "d.csv"), Contains("out of the range"));
  const auto t = parse_numeric_csv("x,y\n1,2\n", "d.csv");
  CHECK_THROWS_WITH(t.numeric_column("theta"),
                    Contains("d.csv: no column named 'theta' (columns: x, y)"));
  CHECK_THROWS_AS(t.column_index("X"), CsvError);  // names are case-sensitive
}

TEST_CASE("csv: files", "[calibration][csv]") {
  const auto missing = std::filesystem::temp_directory_path() / "calibration_no_such_file.csv";
  CHECK_THROWS_WITH(read_csv(missing), Contains("calibration_no_such_file.csv: cannot open"));
  const auto t = read_numeric_csv(std::filesystem::path(TRENCH_SOURCE_DIR) / "cases" / "paper" /
                                  "table3_pb_aor.csv");
  CHECK(t.rows() == 12);
  CHECK(t.cols() == 12);
  CHECK(t.header().back() == "theta_deg");
}
