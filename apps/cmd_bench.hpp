#pragma once
#include <CLI/CLI.hpp>

namespace trench::apps {
void register_bench(CLI::App& app);
}
