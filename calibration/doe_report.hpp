#pragma once
// The logic behind `trench-simulation doe screen|fit`: select columns of a CSV table, run the
// analysis, turn the result into JSON and write it atomically. apps/cmd_doe.cpp only parses
// arguments and calls these.
#include "calibration/coding.hpp"
#include "calibration/csv.hpp"
#include "calibration/regression.hpp"
#include "calibration/screening.hpp"
#include "calibration/terms.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace calibration {

struct ScreenRequest {
  std::string response;
  std::vector<std::string> dummies;
  std::vector<std::string> factors;  // empty = every column but the response
  double alpha = 0.05;
};

struct FitRequest {
  std::string response;
  std::vector<FactorCoding> coding;  // columns in natural units; others are taken as coded
  ModelKind model = ModelKind::quadratic;
  std::vector<std::string> factors;  // empty = every column but the response
};

// Splits "A,B , C" into {"A","B","C"}; empty items are errors (std::invalid_argument).
std::vector<std::string> split_list(const std::string& list);

// Throw std::invalid_argument (or CsvError) with a message naming the column or option.
ScreeningResult run_screen(const CsvTable& table, const ScreenRequest& req);
FitResult run_fit(const CsvTable& table, const FitRequest& req);

nlohmann::ordered_json screen_to_json(const ScreeningResult& r, const ScreenRequest& req);
nlohmann::ordered_json fit_to_json(const FitResult& f, const FitRequest& req);

// Writes `j` (2-space indent) to dir/name through a temporary file in the same folder and a
// rename, creating dir if needed. Throws std::runtime_error on I/O failure.
void write_json_atomic(const std::filesystem::path& dir, const std::string& name,
                       const nlohmann::ordered_json& j);

}  // namespace calibration
