#pragma once
#include <CLI/CLI.hpp>

// Adds `doe` with `doe screen` and `doe fit` (calibration/doe_report.hpp does the work).
void register_doe(CLI::App& app);
